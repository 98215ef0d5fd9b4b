"""``FusedQTrainer``: K Q-learners trained on one track by the compiled kernel.

Each learner is an ordinary ``qlearn.QLearner`` (its own table, gamma, discretizer, epsilon and
alpha schedules and random stream); the kernel (``study.fastq.kernel``) writes into its table
in place and, at every hand-back, the trainer brings the learner's counters, current epsilon
and alpha and random state up to date, so a learner can be saved, loaded and continued by
``qlearn.train`` (or by this trainer) at any episode boundary, bit for bit.

Learners are independent, so the trainer runs them on a thread pool (the kernel releases the
GIL): work is handed out in units of ``unit`` episodes per learner, one after another, so both
cores stay busy until the last unit. Callbacks run in the calling thread.

Implements: the study, Q-Learning training (Table I) for K seeds or settings at once; the
semantics are ``qlearn.train``'s on ``sim.RaceEnv``, which stays the tested reference.
"""

from __future__ import annotations

import functools
import os
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait

import numpy as np

from qlearn import EpisodeRecord, History, QLearner
from qlearn.checks import unit_interval
from qlearn.errors import QLearnError, RewardError
from qlearn.rng import BufferedUniform, generator_from_state
from qlearn.schedules import Schedule, resolve_schedule, schedule_at
from sim import RaceEnv, Track
from sim.actions import STUDY_ACTIONS, Action
from sim.batch_kernel import REWARD_IDS, reward_of
from sim.car import MAX_STEPS, CarParams
from sim.rewards import CHECKPOINT_REWARD, CRASH_PENALTY, FINISH_REWARD, REWARDS
from study.budget import StepBudget
from study.fastq import kernel
from study.fastq.jit import HAVE_NUMBA
from study.fastq.stream import UniformFeed
from study.fastq.tables import KernelCourse, kernel_course

UnitCallback = Callable[[int, list[EpisodeRecord], QLearner], "bool | None"]
"""``callback(k, records, agent)`` after each unit of learner k; True stops learner k."""

REWARD_VALUES = np.array([CHECKPOINT_REWARD, FINISH_REWARD, CRASH_PENALTY])


def reward_id(reward: str) -> int:
    """The kernel's id of a reward of ``sim.rewards.REWARDS``, checked against it.

    Raises:
        ValueError: ``reward`` is not a name the kernel computes, or the kernel's formula no
            longer gives what ``sim.rewards`` gives.
    """
    if not isinstance(reward, str) or reward not in REWARD_IDS:
        raise ValueError(
            f"the fused trainer computes the rewards {', '.join(REWARD_IDS)}; "
            f"got {reward!r} (use qlearn.train with RaceEnv for any other)"
        )
    rid, fn = REWARD_IDS[reward], REWARDS[reward]
    for cp, lap, crashed, distance, progress in _REWARD_PROBES:
        want = float(fn(cp, lap, crashed, distance, progress))
        got = reward_of(rid, REWARD_VALUES, cp, lap, crashed, distance, progress)
        if want != got:
            raise ValueError(
                f"the fused kernel's {reward!r} reward gives {got} where sim.rewards gives "
                f"{want} (checkpoint {cp}, lap {lap}, crashed {crashed}, distance {distance}, "
                f"progress {progress}): update sim/batch_kernel.py:reward_of"
            )
    return rid


_REWARD_PROBES = [
    (cp, lap, crashed, distance, progress)
    for cp in (0, 1)
    for lap in (0, 1)
    for crashed in (False, True)
    for distance, progress in ((0.0, 0.0), (123.0, -7.25), (15000.0, 18.5))
]


def kernel_budget(lp: kernel.LearnerParams, spent: int) -> StepBudget:
    """The kernel's ``lp.step_budget`` (-1: none) as a ``study.budget.StepBudget`` with
    ``spent`` steps: the rule the compiled loop keeps in its own terms."""
    return StepBudget(None if lp.step_budget < 0 else int(lp.step_budget), spent=int(spent))


class _Learner:
    """One learner's side of the trainer: its agent, parameters, stream feed and schedules."""

    def __init__(
        self, agent: QLearner, lp: kernel.LearnerParams, capacity: int, stops: Sequence[int] = ()
    ) -> None:
        self.agent, self.lp, self.stops = agent, lp, sorted(stops)
        self.flat = agent.q.reshape(-1)
        if not np.shares_memory(self.flat, agent.q):
            raise QLearnError("the learner's table must be one contiguous array")
        self.feed = UniformFeed(agent.uniforms, capacity)
        self.epsilon_s: Schedule = resolve_schedule(None, agent.epsilon_schedule, agent.epsilon)
        self.alpha_s: Schedule = resolve_schedule(None, agent.alpha_schedule, agent.alpha)
        agent.epsilon_schedule, agent.alpha_schedule = self.epsilon_s, self.alpha_s
        # a schedule that runs by environment steps has its value only when its episode starts
        self.by_steps = any(
            getattr(s, "clock", "episodes") == "env_steps" for s in (self.epsilon_s, self.alpha_s)
        )
        self.stopped = False

    def budget_reached(self) -> bool:
        """Has the learner spent its step budget?"""
        return kernel_budget(self.lp, self.agent.updates).reached

    def unit_params(self) -> kernel.LearnerParams:
        """The kernel's parameters for the next unit: its step budget is the next stop past the
        learner's steps, when that comes before the budget (the unit ends there)."""
        steps, budget = self.agent.updates, self.lp.step_budget
        ahead = [s for s in self.stops if s > steps]
        if not ahead or 0 <= budget <= ahead[0]:
            return self.lp
        return self.lp._replace(step_budget=int(ahead[0]))

    def run_unit(self, c: KernelCourse, episodes: int, stop: threading.Event):
        """Runs up to ``episodes`` episodes in the kernel (in a worker thread)."""
        first = self.agent.episodes_trained
        if self.by_steps:  # filled episode by episode, from the steps done when each starts
            epsilons, alphas = np.zeros(episodes), np.zeros(episodes)
        else:
            epsilons = schedule_values("epsilon", self.epsilon_s, first, episodes)
            alphas = schedule_values("alpha", self.alpha_s, first, episodes)
        out_f = np.zeros((episodes, kernel.N_FLOAT))
        out_i = np.zeros((episodes, kernel.N_INT), dtype=np.int64)
        done, steps, status = 0, self.agent.updates, kernel.OK
        lp = self.unit_params()
        while done < episodes and status == kernel.OK and not stop.is_set():
            if kernel_budget(lp, steps).reached:  # the budget, or the unit's next stop
                break
            if self.feed.available() < 2 * lp.max_steps:
                self.feed.refill()
            feed, upto = self.feed, episodes
            if self.by_steps:
                epsilons[done] = unit_interval(
                    "epsilon", schedule_at(self.epsilon_s, first + done, int(steps))
                )
                alphas[done] = unit_interval(
                    "alpha", schedule_at(self.alpha_s, first + done, int(steps))
                )
                upto = done + 1
            done, pos, steps, status = kernel.train_learner(
                c, lp, self.flat, feed.buffer, feed.pos, feed.end, epsilons[:upto],
                alphas[:upto], done, steps, out_f, out_i,
            )  # fmt: skip
            feed.consumed(pos)
        return done, steps, status, epsilons, alphas, out_f, out_i

    def finish_unit(self, result) -> list[EpisodeRecord]:
        """Brings the agent up to date after a unit (in the calling thread)."""
        done, steps, status, epsilons, alphas, out_f, out_i = result
        agent, first = self.agent, self.agent.episodes_trained
        records = [
            _record(first + j, *values)
            for j, values in enumerate(
                zip(epsilons[:done].tolist(), alphas[:done].tolist(), out_f[:done].tolist(),
                    out_i[:done].tolist())
            )
        ]  # fmt: skip
        agent.episodes_trained += done
        agent.updates = int(steps)
        if done:
            agent.epsilon, agent.alpha = float(epsilons[done - 1]), float(alphas[done - 1])
        state = self.feed.state()
        agent.uniforms = BufferedUniform(
            generator_from_state(state), state["block"], state["pending"]
        )
        if status == kernel.NON_FINITE:
            raise RewardError(
                f"episode {agent.episodes_trained}: an update would make the Q-table non-finite"
            )
        return records


def schedule_values(name: str, schedule: Schedule, first: int, n: int) -> np.ndarray:
    """``schedule(e)`` for episodes ``first .. first + n - 1``, each checked as the learner's
    ``epsilon`` / ``alpha`` setter checks it; shared by learners with equal schedules."""
    try:
        return _cached_values(name, schedule, first, n)
    except TypeError:  # an unhashable schedule: computed for this learner alone
        return _schedule_values(name, schedule, first, n)


def _schedule_values(name: str, schedule: Schedule, first: int, n: int) -> np.ndarray:
    values = np.array([unit_interval(name, schedule(e)) for e in range(first, first + n)])
    return values


_cached_values = functools.lru_cache(maxsize=64)(_schedule_values)


def _record(episode: int, epsilon: float, alpha: float, f: list, i: list) -> EpisodeRecord:
    """The ``EpisodeRecord`` ``qlearn.train`` makes of the same episode (with the info keys
    the study records), from one row of the kernel's results as Python numbers."""
    info = {
        "distance": f[kernel.DISTANCE],
        "laps": i[kernel.LAPS],
        "checkpoints": i[kernel.CHECKPOINTS],
        "progress": f[kernel.PROGRESS],
        "crashed": i[kernel.CRASHED] == 1,
        "steps": i[kernel.LENGTH],
    }
    return EpisodeRecord(
        episode, f[kernel.RETURN], i[kernel.LENGTH], i[kernel.TERMINATED] == 1,
        i[kernel.TRUNCATED] == 1, epsilon, alpha, info,
    )  # fmt: skip


class FusedQTrainer:
    """K ``QLearner``s trained on one track by the fused kernel.

    Learner k trains as ``qlearn.train(RaceEnv(track, max_steps=..., reward=...), agents[k],
    episodes)`` would train it, with the schedules it carries (``epsilon_schedule``,
    ``alpha_schedule``; none: its current values held): the same table, counters, random state
    and per-episode results, bit for bit.

    Args:
        track: A Track or a bundled map's name.
        agents: The learners (tables of one shape; a Discretizer each, with one bucket
            dimension per radar). The trainer owns them while it trains.
        max_steps: Truncation per episode, for all learners or one per learner.
        reward: A reward name the kernel computes (``sim.batch_kernel.REWARD_IDS``).
        params, actions: The car (``CarParams``) and its action set.
        max_laps: End an episode when the car has finished this many laps (``RaceEnv``'s).
        step_budget: Stop a learner after the episode in which its env steps (its
            ``updates`` count) reach this many (None: no budget).
        stops: Env-step counts at which a unit of work also ends (after the episode that
            reaches each), so the callback sees every learner there (``study.anytime``).
        threads: Worker threads (None: one per core; 1 without numba).
        unit: Episodes per unit of work (and between callbacks).
        buffer_blocks: Random-number blocks handed to the kernel at a time.

    Raises:
        ValueError: An unknown reward, or agents that do not fit the car or each other.
    """

    def __init__(
        self,
        track: Track | str,
        agents: Sequence[QLearner],
        *,
        max_steps: int | Sequence[int] = MAX_STEPS,
        reward: str = "study",
        params: CarParams | None = None,
        actions: Sequence[Action] = STUDY_ACTIONS,
        max_laps: int | None = None,
        step_budget: int | None = None,
        stops: Sequence[int] = (),
        threads: int | None = None,
        unit: int = 1000,
        buffer_blocks: int = 64,
    ) -> None:
        agents = list(agents)
        if not agents:
            raise ValueError("FusedQTrainer needs at least one learner")
        steps = [max_steps] * len(agents) if isinstance(max_steps, int) else list(max_steps)
        if len(steps) != len(agents):
            raise ValueError(f"{len(steps)} max_steps given for {len(agents)} learners")
        self.env = RaceEnv(
            track, actions=actions, params=params, max_steps=max(steps), max_laps=max_laps,
            reward=reward,
        )  # fmt: skip
        self.course = kernel_course(self.env)
        rid = reward_id(reward)
        self.unit = int(unit)
        self.threads = (threads or os.cpu_count() or 1) if HAVE_NUMBA else 1
        self.learners = []
        self.histories: list[History] = []
        self.records: list[list[EpisodeRecord]] = [[] for _ in agents]
        for k, (agent, cap) in enumerate(zip(agents, steps)):
            lp = self._params(k, agent, cap, rid, step_budget)
            capacity = max(
                buffer_blocks * agent.uniforms.block, 2 * lp.max_steps + agent.uniforms.block
            )
            self.learners.append(_Learner(agent, lp, capacity, stops))

    def _params(
        self, k: int, agent: QLearner, max_steps: int, rid: int, budget
    ) -> kernel.LearnerParams:
        n_radars = len(self.env.params.radar_angles)
        disc = agent.discretizer
        if agent.n_actions != len(self.env.actions):
            raise ValueError(
                f"learner {k} has {agent.n_actions} actions, the car {len(self.env.actions)}"
            )
        if disc is None or len(disc.shape) != n_radars or disc.shape != agent.state_shape:
            raise ValueError(
                f"learner {k} needs a Discretizer of {n_radars} radars matching its table "
                f"{agent.state_shape}, has {disc} (the study's: "
                "study.q_state.RadarState().discretizer())"
            )
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"learner {k}: max_steps must be a positive int, got {max_steps!r}")
        strides = np.array(agent.q.strides[:-1], dtype=np.int64) // agent.q.itemsize
        return kernel.LearnerParams(
            low=np.array(disc.low, dtype=np.float64),
            scale=np.array(disc.scale, dtype=np.float64),
            top=np.array([n - 1 for n in disc.shape], dtype=np.int64),
            strides=strides,
            gamma=float(agent.gamma),
            max_steps=int(max_steps),
            step_budget=-1 if budget is None else int(budget),
            reward_id=rid,
            reward_values=REWARD_VALUES,
        )

    @property
    def agents(self) -> list[QLearner]:
        return [s.agent for s in self.learners]

    def train(
        self, episodes: int | Sequence[int], callback: UnitCallback | None = None
    ) -> list[History]:
        """Trains learner k for ``episodes`` (or ``episodes[k]``) more episodes, or until its
        step budget is spent or ``callback`` returns True for it; returns each one's History.

        ``self.histories`` holds the same (and ``self.records`` each learner's
        ``EpisodeRecord`` s), and stays right when an exception stops training
        (Ctrl-C, a callback's error): the units running then finish their current kernel call,
        every learner is brought up to date at its last episode boundary, their episodes are
        added to ``self.histories``, and the exception propagates.
        """
        todo = [episodes] * len(self.learners) if isinstance(episodes, int) else list(episodes)
        self.histories = [History(first_episode=s.agent.episodes_trained) for s in self.learners]
        self.records = [[] for _ in self.learners]
        stop = threading.Event()
        running: dict[Future, int] = {}

        def collect(k: int, future: Future) -> list[EpisodeRecord]:
            records = self.learners[k].finish_unit(future.result())
            todo[k] -= len(records)
            self.records[k] += records
            self.histories[k].extend(records)
            return records

        with ThreadPoolExecutor(max_workers=self.threads) as pool:

            def submit(k: int) -> None:
                s = self.learners[k]
                if todo[k] > 0 and not s.stopped and not s.budget_reached():
                    n = min(self.unit, todo[k])
                    running[pool.submit(s.run_unit, self.course, n, stop)] = k

            try:
                for k in range(len(self.learners)):
                    submit(k)
                while running:
                    finished, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in finished:
                        k = running.pop(future)
                        records = collect(k, future)
                        if callback is not None and callback(k, records, self.agents[k]) is True:
                            self.learners[k].stopped = True
                        submit(k)
            except BaseException:
                stop.set()
                for future, k in list(running.items()):
                    if not future.cancel():
                        try:
                            collect(k, future)
                        except Exception:  # noqa: S110 - the first error is the one to report
                            pass
                raise
        return self.histories
