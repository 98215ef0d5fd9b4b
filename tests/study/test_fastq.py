"""The fused trainer (``study.fastq``) against the reference: ``qlearn.train`` on ``RaceEnv``.

Every test trains the same learners both ways and asks for the same tables, counters, random
states and per-episode histories, bit for bit.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sim
from qlearn import QConfig, QLearner, train
from qlearn.rng import BLOCK, BufferedUniform
from sim.actions import STUDY_ACTIONS, THREE_ACTIONS
from sim.rewards import REWARDS
from sim.track import Checkpoint, Pose, Track
from study.fastq import FusedQTrainer
from study.fastq.stream import UniformFeed
from study.q_state import STUDY_STATE, RadarState

NAMES = [a.name for a in STUDY_ACTIONS]
INFO_KEYS = ("laps", "checkpoints", "progress", "distance", "crashed")


def ring_track(size: int = 440, inner: float = 85.0, outer: float = 195.0) -> Track:
    """A round road of width ``outer - inner`` (about 600 px of centre line a lap): short
    enough for a learner to finish laps within a few hundred short episodes."""
    yy, xx = np.mgrid[0:size, 0:size]
    c, mid = size / 2, (inner + outer) / 2
    r = np.hypot(xx + 0.5 - c, yy + 0.5 - c)
    angles = np.linspace(0, 2 * math.pi, 97)[:-1]
    return Track(
        name="ring",
        image_path=None,
        json_path=None,
        wall=~((r >= inner) & (r < outer)),
        start=Pose(c + mid, c, 90),
        checkpoints=tuple(
            Checkpoint(c + mid * math.cos(a), c - mid * math.sin(a), 60.0)
            for a in (math.pi / 2, math.pi, 1.5 * math.pi)
        ),
        finish_line=((c + inner - 5, c + 10.5), (c + outer + 5, c + 10.5)),
        wall_color=(255, 255, 255),
        aspects={},
        centre_line=tuple((c + mid * math.cos(t), c - mid * math.sin(t)) for t in angles),
    )


@pytest.fixture(scope="module")
def ring():
    return ring_track()


def learners(cfgs, seeds, actions=STUDY_ACTIONS):
    disc = STUDY_STATE.discretizer()
    names = [a.name for a in actions]
    return [
        cfg.make_learner(len(names), names, seed, discretizer=disc)
        for cfg, seed in zip(cfgs, seeds)
    ]


def reference(track, cfgs, seeds, reward, episodes, max_laps=None, actions=STUDY_ACTIONS):
    """What ``study.q_run.run_qlearning`` does per seed: QLearner(seed) + RaceEnv + train."""
    agents, histories = learners(cfgs, seeds, actions), []
    for agent, cfg, seed in zip(agents, cfgs, seeds):
        env = sim.RaceEnv(track, max_steps=cfg.max_steps, reward=reward, max_laps=max_laps,
                          actions=actions)  # fmt: skip
        histories.append(train(env, agent, episodes, state_of=STUDY_STATE.discretizer(), seed=seed))
    return agents, histories


def fused(track, cfgs, seeds, reward, episodes, **options):
    agents = learners(cfgs, seeds, options.get("actions", STUDY_ACTIONS))
    trainer = FusedQTrainer(
        track, agents, max_steps=[c.max_steps for c in cfgs], reward=reward, **options
    )
    return agents, trainer.train(episodes)


def assert_same_learner(a: QLearner, b: QLearner) -> None:
    assert np.array_equal(a.q, b.q)
    assert (a.episodes_trained, a.updates) == (b.episodes_trained, b.updates)
    assert (a.epsilon, a.alpha) == (b.epsilon, b.alpha)
    assert a.uniforms.state() == b.uniforms.state()
    assert a.header() == b.header()


def assert_same_history(h, g) -> None:
    assert h.first_episode == g.first_episode
    assert h.returns == g.returns
    assert h.lengths == g.lengths
    assert (h.terminated, h.truncated) == (g.terminated, g.truncated)
    assert (h.epsilons, h.alphas) == (g.epsilons, g.alphas)
    for key in INFO_KEYS:
        assert [i[key] for i in h.infos] == [i[key] for i in g.infos], key


def assert_same_runs(ref, got) -> None:
    for a, b in zip(ref[0], got[0], strict=True):
        assert_same_learner(a, b)
    for h, g in zip(ref[1], got[1], strict=True):
        assert_same_history(h, g)


# --- the bundled map ---------------------------------------------------------------------------


@pytest.mark.slow
def test_three_seeds_on_map1_loop_equal_the_reference_bit_for_bit():
    """80 episodes of up to 300 steps (8,000 to 13,000 steps a learner): crashes, time-outs,
    checkpoints and laps all happen, in three units of work, the last one short."""
    cfg = QConfig(train_episodes=80, max_steps=300)
    ref = reference("map1_loop", [cfg] * 3, [0, 1, 2], "study", 80)
    got = fused("map1_loop", [cfg] * 3, [0, 1, 2], "study", 80, unit=30)
    assert_same_runs(ref, got)
    histories = ref[1]
    assert sum(sum(i["checkpoints"] for i in h.infos) for h in histories) > 0, "no reward paid"
    assert all(any(h.terminated) and any(h.truncated) for h in histories), "no crash or time-out"
    assert max(i["laps"] for h in histories for i in h.infos) >= 1, "no lap"


@pytest.mark.slow
def test_learners_with_their_own_alpha_epsilon_and_gamma_equal_the_reference():
    cfgs = [
        QConfig(max_steps=300, alpha_start=0.5, alpha_end=0.1, epsilon_start=0.3, gamma=0.9),
        QConfig(max_steps=250, epsilon_start=1.0, epsilon_end=0.05, decay="linear"),
        QConfig(max_steps=300, alpha_start=1.0, alpha_end=1.0, decay_fraction=0.1),
    ]
    ref = reference("map1_loop", cfgs, [5, 5, 6], "progress", 80)
    got = fused("map1_loop", cfgs, [5, 5, 6], "progress", 80)
    assert_same_runs(ref, got)
    assert len({h.returns[-1] for h in got[1]}) == 3  # the settings made a difference


@pytest.mark.slow
def test_schedules_by_environment_steps_equal_the_reference(ring):
    """``QConfig.decay_steps``: epsilon and alpha set from the steps done when each episode
    starts; the fused trainer computes them episode by episode, bit for bit."""
    cfgs = [QConfig(max_steps=200, decay_steps=900), QConfig(max_steps=150, decay_steps=600,
                                                               decay="linear")]  # fmt: skip
    ref = reference(ring, cfgs, [0, 1], "progress", 80)
    got = fused(ring, cfgs, [0, 1], "progress", 80, unit=30)
    assert_same_runs(ref, got)
    for h, cfg in zip(got[1], cfgs):
        starts = [sum(h.lengths[:e]) for e in range(len(h.lengths))]
        assert h.epsilons == [cfg.epsilon_schedule()(t) for t in starts]
        assert sum(h.lengths[:-1]) >= cfg.decay_steps  # the premise: the last episode starts
        assert h.epsilons[-1] == cfg.epsilon_end  # past the stated step, at the floor


def test_stops_end_units_after_the_episode_that_reaches_each(ring):
    cfg = QConfig(max_steps=100)
    ref_agent = learners([cfg], [0])[0]
    lengths = train(sim.RaceEnv(ring, max_steps=100), ref_agent, 60,
                    state_of=STUDY_STATE.discretizer()).lengths  # fmt: skip
    stops = [sum(lengths[:10]) - 1, sum(lengths[:10]), sum(lengths[:30]) + 1]
    agents, seen = learners([cfg], [0]), []
    trainer = FusedQTrainer(ring, agents, max_steps=100, unit=100, stops=stops)
    history = trainer.train(60, callback=lambda k, records, agent: seen.append(agent.updates))
    ends = [sum(lengths[:e]) for e in range(61)]
    assert seen == [ends[10], ends[31], ends[60]]  # each stop, then the rest of the unit
    assert history[0].lengths == lengths  # the stops change nothing of the training


# --- every reward, with laps -------------------------------------------------------------------


@pytest.mark.parametrize("reward", sorted(REWARDS))
@pytest.mark.slow
def test_every_reward_equals_the_reference_on_a_track_with_laps(ring, reward):
    cfg = QConfig(train_episodes=150, max_steps=200, decay_fraction=0.3)
    ref = reference(ring, [cfg] * 2, [0, 1], reward, 150)
    got = fused(ring, [cfg] * 2, [0, 1], reward, 150, unit=40, buffer_blocks=2)
    assert_same_runs(ref, got)
    assert max(i["laps"] for h in ref[1] for i in h.infos) >= 1  # the premise: laps happened
    # and the kernel's two blocks of random numbers ran out: each step draws at least one
    assert min(sum(h.lengths) for h in ref[1]) > 2 * BLOCK


@pytest.mark.slow
def test_max_laps_ends_episodes_as_raceenv_does(ring):
    cfg = QConfig(train_episodes=120, max_steps=200, decay_fraction=0.3)
    ref = reference(ring, [cfg], [2], "progress", 120, max_laps=1)
    got = fused(ring, [cfg], [2], "progress", 120, max_laps=1)
    assert_same_runs(ref, got)
    history = ref[1][0]
    finished = [i for i, t in zip(history.infos, history.terminated) if t and not i["crashed"]]
    assert finished and all(i["laps"] == 1 for i in finished)  # episodes ended on their lap


@pytest.mark.slow
def test_the_three_action_set_equals_the_reference(ring):
    """``sim.THREE_ACTIONS`` (a study compare's ``actions = "three"``): tables of 3 actions."""
    cfg = QConfig(train_episodes=80, max_steps=200, decay_fraction=0.3)
    ref = reference(ring, [cfg] * 2, [0, 1], "progress", 80, actions=THREE_ACTIONS)
    got = fused(ring, [cfg] * 2, [0, 1], "progress", 80, unit=30, actions=THREE_ACTIONS)
    assert_same_runs(ref, got)
    assert got[0][0].q.shape[-1] == 3
    assert max(i["laps"] for h in ref[1] for i in h.infos) >= 1  # the premise: laps happened


@pytest.mark.parametrize("name", ["study_in_place", "three_in_place"])
@pytest.mark.slow
def test_turns_on_the_spot_equal_the_reference(ring, name):
    """The study's "a pure turn covers no distance" (``actions = "study_in_place"``)."""
    actions = sim.ACTION_SETS[name]
    cfg = QConfig(train_episodes=80, max_steps=200, decay_fraction=0.3)
    ref = reference(ring, [cfg] * 2, [0, 1], "study", 80, actions=actions)
    got = fused(ring, [cfg] * 2, [0, 1], "study", 80, unit=30, actions=actions)
    assert_same_runs(ref, got)
    moving = STUDY_ACTIONS if name == "study_in_place" else THREE_ACTIONS
    other = reference(ring, [cfg], [0], "study", 80, actions=moving)
    assert other[1][0].returns != ref[1][0].returns  # the premise: turning on the spot mattered


# --- resuming ----------------------------------------------------------------------------------


@pytest.mark.slow
def test_two_calls_and_a_saved_learner_continue_like_one_straight_run(ring, tmp_path):
    cfg = QConfig(train_episodes=100, max_steps=200, decay_fraction=0.5)
    straight = fused(ring, [cfg], [4], "progress", 100)
    agents = learners([cfg], [4])
    trainer = FusedQTrainer(ring, agents, max_steps=200, reward="progress")
    first = trainer.train(40)[0]
    agents[0].save(tmp_path / "q.npz")
    resumed = QLearner.load(tmp_path / "q.npz")
    env = sim.RaceEnv(ring, max_steps=200, reward="progress")
    rest = train(env, resumed, 60, state_of=STUDY_STATE.discretizer())  # the reference continues it
    assert_same_learner(resumed, straight[0][0])
    assert first.returns + rest.returns == straight[1][0].returns
    loaded = QLearner.load(tmp_path / "q.npz")  # and the fused trainer continues it too
    (continued,) = FusedQTrainer(ring, [loaded], max_steps=200, reward="progress").train(60)
    assert_same_learner(loaded, straight[0][0])
    assert_same_history(continued, rest)  # numbered from episode 40, as the reference's
    assert continued.first_episode == 40


def test_a_callback_sees_every_unit_and_can_stop_a_learner(ring):
    cfg = QConfig(max_steps=100)
    agents = learners([cfg, cfg], [0, 1])
    seen = []

    def callback(k, records, agent):
        seen.append((k, [r.episode for r in records], agent.episodes_trained))
        return k == 1  # learner 1 stops after its first unit

    FusedQTrainer(ring, agents, max_steps=100, unit=10).train(30, callback=callback)
    assert sorted(seen) == [
        (0, list(range(0, 10)), 10),
        (0, list(range(10, 20)), 20),
        (0, list(range(20, 30)), 30),
        (1, list(range(0, 10)), 10),
    ]


def test_step_budget_stops_after_the_episode_that_reaches_it(ring):
    cfg = QConfig(max_steps=100)
    ref_agent = learners([cfg], [0])[0]
    env = sim.RaceEnv(ring, max_steps=100)
    lengths = train(env, ref_agent, 60, state_of=STUDY_STATE.discretizer()).lengths
    budget = sum(lengths[:25]) - 1  # reached inside episode 25 (index 24)
    agents, (history,) = fused(ring, [cfg], [0], "study", 60, step_budget=budget)
    assert history.lengths == lengths[:25]
    assert agents[0].updates == sum(lengths[:25]) >= budget


# --- the random stream -------------------------------------------------------------------------


@pytest.mark.parametrize("pending", [0, 5, 4096])
@pytest.mark.parametrize("used", [0, 1, 4095, 4096, 4097, 9000, 20480])
def test_feed_state_is_the_buffered_uniform_state_after_as_many_numbers(pending, used):
    def stream():
        s = BufferedUniform(np.random.default_rng(7))
        s._stack = s.rng.random(pending).tolist()[::-1] if pending else []
        return s

    reference_stream, fed = stream(), stream()
    numbers = [reference_stream.next() for _ in range(used)]
    feed = UniformFeed(fed, capacity=3 * 4096)
    taken: list[float] = []
    while len(taken) < used:
        if feed.available() == 0:
            feed.refill()
        n = min(used - len(taken), feed.available(), 1000)
        taken += feed.buffer[feed.pos : feed.pos + n].tolist()
        feed.consumed(feed.pos + n)
    assert taken == numbers
    assert feed.state() == reference_stream.state()


# --- bad input, and the plain-Python fallback --------------------------------------------------


def test_a_reward_the_kernel_does_not_compute_is_refused_by_name(ring):
    agents = learners([QConfig()], [0])
    with pytest.raises(ValueError, match="progress"):
        FusedQTrainer(ring, agents, reward="checkpoints_only")
    with pytest.raises(ValueError, match="qlearn.train"):
        FusedQTrainer(ring, agents, reward=lambda *args: 0.0)


def test_a_learner_without_a_matching_discretizer_is_refused(ring):
    agent = QLearner((11,) * 5, 6, alpha=0.5, gamma=0.9, epsilon=0.1, seed=0)
    with pytest.raises(ValueError, match="learner 0 needs a Discretizer"):
        FusedQTrainer(ring, [agent])


FALLBACK = """
import sys
sys.modules["numba"] = None  # as if numba were not installed
sys.path.insert(0, {tests!r})
from test_fastq import QConfig, assert_same_runs, fused, reference, ring_track
import study.fastq
assert not study.fastq.HAVE_NUMBA
cfg = QConfig(max_steps=60, decay_fraction=0.3)
track = ring_track()
assert_same_runs(
    reference(track, [cfg] * 2, [0, 1], "progress", 12),
    fused(track, [cfg] * 2, [0, 1], "progress", 12),
)
print("fallback ok")
"""


@pytest.mark.slow
def test_without_numba_the_same_kernel_runs_as_plain_python():
    tests = str(Path(__file__).parent)
    done = subprocess.run(
        [sys.executable, "-c", FALLBACK.format(tests=tests)],
        capture_output=True, text=True, timeout=300, cwd=Path(__file__).parents[2],
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "fallback ok" in done.stdout


def test_a_learner_whose_state_is_not_the_car_s_radars_is_refused(ring):
    """The shape check: a table over three radars cannot learn from the car's five."""
    three = RadarState(n_radars=3).discretizer()
    agent = QConfig(max_steps=100).make_learner(len(NAMES), NAMES, 0, discretizer=three)
    with pytest.raises(ValueError, match=r"learner 0 needs a Discretizer of 5 radars.*RadarState"):
        FusedQTrainer(ring, [agent], max_steps=100)
