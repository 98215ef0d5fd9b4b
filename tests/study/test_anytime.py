"""``study.anytime``: the budget points, Q-learning's best-validated table (kept, resumed, equal
on both trainers) and NEAT's best-validated champion at each point, against oracles that
recompute them from the training itself."""

import numpy as np
import pytest

import sim
from qlearn import QConfig, QLearner, train
from sim.actions import STUDY_ACTIONS
from study.anytime import (
    BEST_TABLE,
    CURVE_FILE,
    CurvePlan,
    budget_points,
    champion_scores,
    greedy_policy,
    read_curve,
    validation_score,
)
from study.q_run import run_qlearning
from study.q_state import STUDY_STATE

NAMES = [a.name for a in STUDY_ACTIONS]
BUDGET = 3000
SEED = 3
QUIET = {"progress": False, "draw_figures": False}
"""The runs' options here: no progress lines, and no figures (the PNGs cost more than a small
run's training; every other file of a run is the same without them, and the tests read those)."""


def test_budget_points_are_log_spaced_from_the_first_fraction_to_the_whole_budget():
    points = budget_points(300_000, 9)
    assert points[0] == 3000 and points[-1] == 300_000 and len(points) == 9
    ratios = np.diff(np.log(points))
    assert np.allclose(ratios, ratios[0], rtol=1e-3)  # equal steps on a log scale
    assert budget_points(10, 9) == sorted(set(budget_points(10, 9)))  # repeats dropped
    assert budget_points(5000, 1) == [5000]
    for bad in [dict(n=0), dict(n=3, first=0.0), dict(n=3, first=1.5)]:
        with pytest.raises(ValueError, match="curve_points|curve_first"):
            budget_points(1000, **{"first": 0.01, **bad})


@pytest.fixture(scope="module")
def track():
    return sim.load_track("map1_loop")


def q_setup(track):
    cfg = QConfig(train_episodes=2000, test_episodes=1, max_steps=200, decay_steps=1500, seed=SEED)
    plan = CurvePlan(points=tuple(budget_points(BUDGET, 5, 0.05)), tracks=(track,), episodes=2,
                     validation_episodes=3, seed=SEED)  # fmt: skip
    return cfg, plan


def oracle_tables(track, cfg, points):
    """The same training by ``qlearn.train``, the table copied at the first episode boundary at
    or after each point: [(env steps, table)] per point."""
    agent = cfg.make_learner(len(NAMES), NAMES, SEED, discretizer=STUDY_STATE.discretizer())
    snaps = []

    def callback(record, agent):
        while len(snaps) < len(points) and agent.updates >= points[len(snaps)]:
            snaps.append((agent.updates, agent.q.copy()))
        return True if agent.updates >= BUDGET else None

    env = sim.RaceEnv(track, max_steps=cfg.max_steps, reward="progress")
    train(
        env,
        agent,
        cfg.train_episodes,
        state_of=STUDY_STATE.discretizer(),
        callback=callback,
        seed=SEED,
    )
    return snaps


@pytest.fixture(scope="module")
def q_straight(track, tmp_path_factory):
    cfg, plan = q_setup(track)
    out = tmp_path_factory.mktemp("q") / "run"
    out.mkdir()
    summary = run_qlearning(track, out, cfg=cfg, step_budget=BUDGET, **QUIET,
                            reward="progress", curve=plan)  # fmt: skip
    return out, summary


@pytest.mark.slow
def test_q_keeps_the_table_with_the_best_validation_score_at_the_points(track, q_straight):
    out, summary = q_straight
    cfg, plan = q_setup(track)
    snaps = oracle_tables(track, cfg, plan.points)
    scores = [validation_score(greedy_policy(q, STUDY_STATE.discretizer()), [track], 3, SEED)
              for _, q in snaps]  # fmt: skip
    assert len(set(scores)) > 1  # the premise: the tables differ on validation
    best = int(np.argmax(scores))  # ties: the earlier
    kept = QLearner.load(out / BEST_TABLE)
    assert np.array_equal(kept.q, snaps[best][1])
    assert summary["final_env_steps"] == kept.updates == snaps[best][0]
    assert summary["final_validation_score"] == scores[best]
    rows = read_curve(out / CURVE_FILE)
    for i, point in enumerate(plan.points):
        at = [r for r in rows if r["budget"] == point]
        assert {r["reading"] for r in at} == {"validated", "last"}
        assert len(at) == 2 * plan.episodes
        so_far = int(np.argmax(scores[: i + 1]))
        assert {r["agent_env_steps"] for r in at if r["reading"] == "validated"} == {
            snaps[so_far][0]
        }
        assert {r["env_steps"] for r in at} == {snaps[i][0]} and snaps[i][0] >= point


@pytest.mark.slow
def test_q_curve_rows_are_the_test_drives_of_both_readings(track, q_straight):
    from study.agents import q_agent
    from study.evaluate import run_episodes

    out, _ = q_straight
    _, plan = q_setup(track)
    last = [r for r in read_curve(out / CURVE_FILE) if r["budget"] == BUDGET]
    final = QLearner.load(out / "qtable.npz")
    for reading, agent in (("last", final), ("validated", QLearner.load(out / BEST_TABLE))):
        drives = run_episodes(q_agent(agent), track, plan.episodes, jitter=plan.jitter,
                              seed=SEED)  # fmt: skip
        assert [r["score"] for r in last if r["reading"] == reading] == [d.score for d in drives]


@pytest.mark.slow
def test_the_curve_does_not_change_the_training(track, q_straight, tmp_path):
    out, _ = q_straight
    cfg, _ = q_setup(track)
    run_qlearning(track, tmp_path, cfg=cfg, step_budget=BUDGET, **QUIET,
                  reward="progress")  # fmt: skip
    assert (tmp_path / "train.csv").read_bytes() == (out / "train.csv").read_bytes()
    assert np.array_equal(QLearner.load(tmp_path / "qtable.npz").q,
                          QLearner.load(out / "qtable.npz").q)  # fmt: skip


@pytest.mark.slow
def test_the_fused_trainer_keeps_the_same_best_table_and_curve(track, q_straight, tmp_path):
    from study.fastq.runs import train_q_batch

    out, summary = q_straight
    cfg, plan = q_setup(track)
    (fused,) = train_q_batch(track, [tmp_path], [cfg], reward="progress",
                             step_budget=BUDGET, **QUIET, threads=1,
                             curves=[plan])  # fmt: skip
    for name in (BEST_TABLE, "qtable.npz", CURVE_FILE, "train.csv"):
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name
    assert fused["final_env_steps"] == summary["final_env_steps"]


class Killed(Exception):
    """Stands for a kill right after a commit of the run's table."""


def improving_moments(out) -> list[int]:
    """1-based indices of the straight run's evaluations (one commit each) whose table became
    the best: the validated agent there is the table of that moment."""
    rows = read_curve(out / CURVE_FILE)
    moments = list(dict.fromkeys(r["env_steps"] for r in rows))
    best = {r["env_steps"]: r["agent_env_steps"] for r in rows if r["reading"] == "validated"}
    return [i + 1 for i, steps in enumerate(moments) if best[steps] == steps]


@pytest.mark.parametrize("which", ["first", "last"])
@pytest.mark.slow
def test_a_run_killed_after_a_points_commit_resumes_to_the_same_files(
    track, q_straight, tmp_path, monkeypatch, which
):
    """Killed after the table (with the point's state) is committed and before the improved
    table is copied: the resumed run takes the best table from the committed one."""
    import study.q_run

    out, _ = q_straight
    cfg, plan = q_setup(track)
    moments = improving_moments(out)
    kill_at = moments[0] if which == "first" else moments[-1]
    assert which == "first" or kill_at > 1  # the premise: a later table became the best
    original, calls = study.q_run.TrainingLog.commit, []

    def commit_then_die(self, agent):
        original(self, agent)
        calls.append(1)
        if len(calls) == kill_at:
            raise Killed

    monkeypatch.setattr(study.q_run.TrainingLog, "commit", commit_then_die)
    with pytest.raises(Killed):
        run_qlearning(track, tmp_path, cfg=cfg, step_budget=BUDGET, **QUIET,
                      reward="progress", curve=plan)  # fmt: skip
    monkeypatch.setattr(study.q_run.TrainingLog, "commit", original)
    run_qlearning(track, tmp_path, cfg=cfg, step_budget=BUDGET, **QUIET,
                  reward="progress", curve=plan, resume=True)  # fmt: skip
    for name in (BEST_TABLE, "qtable.npz", CURVE_FILE, "train.csv", "test.csv"):
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name


def test_a_resume_without_the_best_table_it_needs_is_refused(track, q_straight, tmp_path):
    import shutil

    from study.runs import RunFolderError

    out, _ = q_straight
    cfg, plan = q_setup(track)
    run = tmp_path / "run"
    shutil.copytree(out, run)
    (run / BEST_TABLE).unlink()
    table = QLearner.load(run / "qtable.npz")  # its state names a best table of another moment
    table.metadata["anytime"] = {**table.metadata["anytime"], "best_env_steps": table.updates - 1}
    table.save(run / "qtable.npz")
    with pytest.raises(RunFolderError, match=BEST_TABLE):
        run_qlearning(track, tmp_path / "run", cfg=cfg, step_budget=BUDGET,
                      **QUIET, reward="progress", curve=plan, resume=True)  # fmt: skip


@pytest.mark.slow
def test_neat_tests_its_best_validated_champion_so_far_at_each_point(track, tmp_path):
    import json

    from neatlite.genome import Genome
    from study.neat_run import run_neat
    from study.presets import preset_neat_config

    config = preset_neat_config("paper", neat={"pop_size": 12})
    plan = CurvePlan(points=tuple(budget_points(6000, 6, 0.05)), tracks=(track,), episodes=2,
                     validation_episodes=3, seed=SEED)  # fmt: skip
    summary = run_neat(track, tmp_path, config=config, generations=50, seed=SEED,
                       max_steps=200, **QUIET, step_budget=6000, fitness="progress",
                       validation_episodes=3, curve=plan)  # fmt: skip
    records = json.loads((tmp_path / "generations.json").read_text())
    champions = [
        json.loads(line) for line in (tmp_path / "champions.jsonl").read_text().splitlines()
    ]
    ends = np.cumsum([r["env_steps"] for r in records])
    scores = champion_scores(champions, config, [track], 3, SEED)  # the oracle: scored afresh
    assert len(records) >= 3 and len(set(scores)) > 1  # the premise: several, differing
    rows = read_curve(tmp_path / CURVE_FILE)
    for point in plan.points:
        g = int(np.searchsorted(ends, point))  # the first generation ending at or after it
        at = [r for r in rows if r["budget"] == point]
        best = int(np.argmax(scores[: g + 1]))
        assert {r["agent_env_steps"] for r in at if r["reading"] == "validated"} == {ends[best]}
        assert {r["agent_env_steps"] for r in at if r["reading"] == "last"} == {ends[g]}
    assert Genome.load(tmp_path / "last_genome.json").to_dict() == champions[-1]
    assert summary["final_env_steps"] == ends[int(np.argmax(scores))]
