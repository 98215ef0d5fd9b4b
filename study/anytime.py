"""Anytime evaluation: the agent a run would hand in, tested at fixed points of its step budget.

Both learners choose their final agent the same way: on ``validation_episodes`` held-out start
poses per training track (jittered like test starts, drawn from ``seed +
VALIDATION_SEED_OFFSET``, a seed no test uses), the best-scoring candidate wins (NEAT: every
generation's champion; Q-learning: the greedy table at each budget point). Two readings of a
run's agent are tested:

* ``validated``: the best-validated candidate so far (the report's main reading);
* ``last``: the newest candidate (NEAT: the last generation's champion; Q: the current table).

At each point B of ``budget_points`` (log-spaced from ``first`` of the budget to all of it) the
run stops at its first boundary (a Q episode, a NEAT generation) at or after B environment
steps, and tests both readings on ``curve_episodes`` test starts per training track (the first
of ``study.evaluate.jittered_poses``: the first test episodes' poses). One row per episode goes
to ``curve.csv``. A point at B is the agent after B steps of a run whose schedules were set for
the full budget, not a separate run with budget B. Every drive is on the run's action set
(``CurvePlan.actions``). A run that ends before a point (an episode
or generation cap, a fitness threshold) is tested there with its final agents.

Implements: the statistics-and-report issue (final agents chosen alike for both learners, both
readings reported; learning curves at fixed budget points).
"""

from __future__ import annotations

import csv
import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sim import STUDY_ACTIONS, Action, Track
from sim.course import Course
from study.evaluate import TEST_JITTER, drive, jittered_poses
from study.presets import CURVE_EPISODES, DEFAULT_LAPS, VALIDATION_EPISODES
from study.runs import write_atomic, write_csv

VALIDATION_SEED_OFFSET = 1_000_003
"""Validation poses are drawn from ``seed + VALIDATION_SEED_OFFSET``: never a test seed."""
VALIDATION_JITTER = TEST_JITTER
"""Start-pose jitter of the validation episodes, px (as the test episodes')."""
READINGS = ("validated", "last")
"""The two readings of a run's final agent, the report's main one first."""
CURVE_FILE = "curve.csv"
CURVE_COLUMNS = ("budget", "env_steps", "reading", "agent_env_steps", "track", "episode",
                 "score", "success", "crashed", "laps", "progress_fraction", "steps")  # fmt: skip


def budget_points(step_budget: int, n: int, first: float = 0.01) -> list[int]:
    """``n`` environment-step counts, log-spaced from ``first`` of ``step_budget`` to all of it
    (rounded; repeats dropped, so a tiny budget may give fewer).

    Raises:
        ValueError: ``n`` < 1, ``first`` outside (0, 1], or a budget < 1.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"curve_points must be an integer >= 1, got {n!r}")
    if not 0.0 < first <= 1.0:
        raise ValueError(f"curve_first must be in (0, 1], got {first!r}")
    if step_budget < 1:
        raise ValueError(f"step_budget must be >= 1, got {step_budget!r}")
    if n == 1:
        return [int(step_budget)]
    points = np.geomspace(first * step_budget, step_budget, n)
    return sorted({max(1, round(float(p))) for p in points})


def validation_poses(track: Track, episodes: int, seed: int) -> list[tuple]:
    """The held-out start poses that choose a run's final agent on ``track``."""
    return jittered_poses(Course.build(track), episodes, VALIDATION_JITTER,
                          seed + VALIDATION_SEED_OFFSET)  # fmt: skip


def validation_score(act_batch, tracks: Sequence[Track], episodes: int, seed: int,
                     actions: tuple[Action, ...] = STUDY_ACTIONS) -> float:  # fmt: skip
    """Mean test score (``study.measures``) of a policy driving ``actions`` on
    ``validation_poses`` of every track, tracks weighted equally."""
    scores = []
    for t in tracks:
        results = drive(act_batch, t, validation_poses(t, episodes, seed), actions=actions)
        scores.append(np.mean([r.score for r in results]))
    return float(np.mean(scores))


@dataclass(frozen=True)
class CurvePlan:
    """Where and how a run is tested during training.

    Attributes:
        points: Environment-step counts, ascending (``budget_points``).
        tracks: The run's training tracks.
        episodes: Test episodes per track at each point (``curve_episodes``; 0: no curve).
        validation_episodes: Held-out poses per track that choose the final agent.
        jitter: Start-pose jitter of the test episodes, px.
        laps: Laps of a test episode.
        seed: The run's seed (test poses as the final test's; validation from its offset).
        actions: The car's action set, which the run's agents drive.
    """

    points: tuple[int, ...]
    tracks: tuple[Track, ...]
    episodes: int = CURVE_EPISODES
    validation_episodes: int = VALIDATION_EPISODES
    jitter: float = TEST_JITTER
    laps: int = DEFAULT_LAPS
    seed: int = 0
    actions: tuple[Action, ...] = STUDY_ACTIONS

    def due(self, done: int, env_steps: int) -> list[int]:
        """The points not yet tested (the first ``done`` are) that ``env_steps`` has reached."""
        return [p for p in self.points[done:] if p <= env_steps]

    def rows(self, budgets: Sequence[int], env_steps: int, agents: dict[str, tuple]) -> list:
        """Curve rows of ``agents`` (reading -> (act_batch, env steps after which that agent
        was taken)) at each of ``budgets`` (points reached together share one drive)."""
        rows: list[dict[str, Any]] = []
        if self.episodes <= 0 or not budgets:
            return rows
        for track in self.tracks:
            poses = jittered_poses(Course.build(track), self.episodes, self.jitter, self.seed)
            for reading, (act_batch, taken) in agents.items():
                results = drive(act_batch, track, poses, laps=self.laps, actions=self.actions)
                for budget in budgets:
                    rows += [
                        {
                            "budget": budget,
                            "env_steps": env_steps,
                            "reading": reading,
                            "agent_env_steps": taken,
                            "track": track.name,
                            "episode": i,
                            "score": r.score,
                            "success": r.success,
                            "crashed": r.crashed,
                            "laps": r.laps,
                            "progress_fraction": r.progress_fraction,
                            "steps": r.steps,
                        }  # fmt: skip
                        for i, r in enumerate(results)
                    ]
        return rows


def write_curve(out: Path, rows: list[dict]) -> Path:
    """``curve.csv`` with every row so far, atomically (the header alone with no rows)."""
    if rows:
        return write_csv(out / CURVE_FILE, rows)
    return write_atomic(out / CURVE_FILE, ",".join(CURVE_COLUMNS) + "\r\n")


def read_curve(path: Path) -> list[dict[str, Any]]:
    """The rows of a ``curve.csv``, numbers as numbers (none if the file is missing)."""
    if not Path(path).is_file():
        return []
    with open(path, newline="", encoding="utf-8") as fh:
        raw = list(csv.DictReader(fh))
    ints = ("budget", "env_steps", "agent_env_steps", "episode", "laps", "steps")
    floats = ("score", "progress_fraction")
    rows = []
    for r in raw:
        row: dict[str, Any] = dict(r)
        row.update({k: int(r[k]) for k in ints if r.get(k) not in (None, "")})
        row.update({k: float(r[k]) for k in floats if r.get(k) not in (None, "")})
        row.update({k: r[k] == "True" for k in ("success", "crashed") if k in r})
        rows.append(row)
    return rows


BEST_TABLE = "qtable_best.npz"
"""The best-validated Q-table of a run: Q-learning's final agent."""
STATE_KEY = "anytime"
"""The key of the anytime state in the learner's metadata (saved with the table)."""


def greedy_policy(q: np.ndarray, discretizer):
    """The greedy policy of the table ``q`` (lowest-index best action, as ``QLearner.greedy``),
    as ``act_batch(obs (n, 5)) -> actions (n,)``."""

    def act(obs: np.ndarray) -> np.ndarray:
        return np.argmax(q[tuple(discretizer.transform(obs).T)], axis=1)

    return act


class BestTable:
    """Q-learning's side of the anytime evaluation: at each budget point the greedy table is
    scored on the validation poses and the best-scoring one is kept (``qtable_best.npz``, ties
    to the earlier); both readings are tested on the curve episodes (``curve.csv``).

    The state (points done, best score and the env steps it was taken at) lives in the
    learner's metadata, so it is saved with the table. At each point: the curve rows are
    written, then the run's table and log are committed (``commit(agent)``), then an improved
    table is copied to ``qtable_best.npz``. A resumed run keeps the rows of the points its
    table has done, and takes the best table from ``qtable_best.npz`` or, when a kill came
    between the commit and that copy, from the committed table itself (it is the best).

    Raises:
        RunFolderError: on resume, no file holds the best table the saved state names.
    """

    def __init__(self, out: Path, plan: CurvePlan, discretizer, agent) -> None:
        from study.runs import RunFolderError

        self.out, self.plan, self.discretizer = Path(out), plan, discretizer
        self.seconds = 0.0  # wall time spent testing in this process (not training time)
        saved = agent.metadata.get(STATE_KEY) or {}
        self.done = int(saved.get("points_done", 0))
        self.best_score: float | None = saved.get("best_score")
        self.best_steps: int | None = saved.get("best_env_steps")
        kept = set(plan.points[: self.done])
        self.rows = [r for r in read_curve(self.out / CURVE_FILE) if r["budget"] in kept]
        self.best_q: np.ndarray | None = None
        if self.best_steps is not None:
            path = self.out / BEST_TABLE
            from qlearn import QLearner

            if path.is_file() and QLearner.load(path).updates == self.best_steps:
                self.best_q = QLearner.load(path).q.copy()
            elif agent.updates == self.best_steps:
                agent.save(path)
                self.best_q = agent.q.copy()
            else:
                raise RunFolderError(
                    f"{path}: the run's best-validated table (after {self.best_steps} env "
                    "steps) is missing; start the run again"
                )

    def state(self) -> dict[str, Any]:
        return {"points_done": self.done, "best_score": self.best_score,
                "best_env_steps": self.best_steps}  # fmt: skip

    def after(self, agent, commit, final: bool = False) -> None:
        """At an episode boundary: test the points ``agent``'s steps have reached (with
        ``final``, every point left: training has ended)."""
        left = list(self.plan.points[self.done :])
        due = left if final else self.plan.due(self.done, agent.updates)
        if not due:
            return
        started = time.perf_counter()
        self._test(agent, commit, due)
        self.seconds += time.perf_counter() - started

    def _test(self, agent, commit, due: list[int]) -> None:
        steps = int(agent.updates)
        tracks, n, seed = self.plan.tracks, self.plan.validation_episodes, self.plan.seed
        actions = self.plan.actions
        score = (
            validation_score(greedy_policy(agent.q, self.discretizer), tracks, n, seed, actions)
            if n > 0
            else 0.0
        )
        # without validation poses, the table chosen is the newest one
        improved = n <= 0 or self.best_score is None or score > self.best_score
        if improved:
            self.best_q, self.best_score, self.best_steps = agent.q.copy(), score, steps
        agents = {
            "validated": (greedy_policy(self.best_q, self.discretizer), self.best_steps),
            "last": (greedy_policy(agent.q, self.discretizer), steps),
        }
        self.rows += self.plan.rows(due, steps, agents)
        write_curve(self.out, self.rows)
        self.done += len(due)
        agent.metadata[STATE_KEY] = self.state()
        commit(agent)
        if improved:
            agent.save(self.out / BEST_TABLE)


def champion_scores(champions: list[dict], config, tracks, episodes: int, seed: int,
                    cache: dict[str, float] | None = None,
                    actions: tuple[Action, ...] = STUDY_ACTIONS) -> list[float]:  # fmt: skip
    """Each champion's mean test score on ``episodes`` validation poses per training track
    (``study.anytime.validation_poses``), driving ``actions``. The champions not in ``cache``
    (keyed by their sorted JSON; filled here) drive at once, one car per champion and pose, on
    a ``BatchRace``: an elite champion stays champion for many generations and drives once."""
    from neatlite.genome import Genome
    from neatlite.nn import BatchNetwork
    from study.neat_fitness import network_inputs

    cache = {} if cache is None else cache
    keys = [json.dumps(c, sort_keys=True) for c in champions]
    new = {k: c for k, c in zip(keys, champions) if k not in cache}
    if new:
        genomes = [Genome.from_dict(c, source="champions.jsonl") for c in new.values()]
        scores = np.zeros(len(genomes))
        for track in tracks:
            poses = validation_poses(track, episodes, seed)
            net = BatchNetwork.create([g for g in genomes for _ in poses], config)

            def act(obs, net=net):
                return np.argmax(net.activate(network_inputs(obs)), axis=1)

            results = drive(act, track, [p for _ in genomes for p in poses], actions=actions)
            per = np.array([r.score for r in results]).reshape(len(genomes), len(poses))
            scores += per.mean(axis=1) / len(tracks)
        cache.update(zip(new, scores.tolist()))
    return [cache[k] for k in keys]


class BestChampion:
    """NEAT's side of the anytime evaluation: at each budget point (the first generation
    boundary at or after it), every generation champion not yet scored is scored on the
    validation poses (``champion_scores``; ``scores`` keeps them for
    ``select_final``), and both readings, the best-scoring champion so far (ties to the earlier
    generation) and the last generation's, are tested into ``curve.csv``.

    On resume, the rows of points the restored generations had reached are kept (``spent``
    env steps); a point reached but not yet written is tested by the next ``after``.
    """

    def __init__(self, out: Path, plan: CurvePlan, config, spent: int = 0) -> None:
        self.out, self.plan, self.config = Path(out), plan, config
        self.rows = [r for r in read_curve(self.out / CURVE_FILE) if r["budget"] <= spent]
        self.done = len({r["budget"] for r in self.rows})
        self.scores: dict[str, float] = {}  # champion (as sorted JSON) -> validation score

    def after(self, champions: list[dict], ends: Sequence[int], final: bool = False) -> None:
        """After a generation: ``champions`` are every generation's champion so far,
        ``ends[g]`` the env steps spent when generation g ended (with ``final``, every point
        left is tested: evolution has ended)."""
        if not champions:
            return
        spent = int(ends[-1])
        due = list(self.plan.points[self.done :]) if final else self.plan.due(self.done, spent)
        if not due:
            return
        from neatlite.genome import Genome
        from study.neat_fitness import genome_batch_policy

        scores = champion_scores(champions, self.config, self.plan.tracks,
                                 self.plan.validation_episodes, self.plan.seed,
                                 self.scores, self.plan.actions)  # fmt: skip
        best = int(np.argmax(scores))

        def policy(g: int):
            genome = Genome.from_dict(champions[g], source="champions.jsonl")
            return genome_batch_policy(genome, self.config)

        agents = {"validated": (policy(best), int(ends[best])),
                  "last": (policy(len(champions) - 1), spent)}  # fmt: skip
        self.rows += self.plan.rows(due, spent, agents)
        write_curve(self.out, self.rows)
        self.done += len(due)
