"""Testing a trained agent: "drive L laps as fast as you can", from the start or jittered starts.

A trained agent is deterministic (NEAT's argmax; Q's greedy table lookup) and so is the
simulator, so test episodes from one start pose repeat one another. To make a success rate mean
something, ``jitter`` moves each test episode's start (after the first) by up to ``jitter`` px in
x and y and turns it by -15, 0 or +15 degrees, drawn from a seeded generator; a pose where the car
would touch a wall is drawn again (``sim.Course.is_clear``).

All episodes of one agent on one track drive at once, one car each, on a ``BatchRace`` (which
follows ``RaceEnv`` car for car, tested), so testing costs a few numpy calls per step. The
measures of each episode are those of ``study.measures`` (``EpisodeResult``, and
``summarize`` for their means). The car drives the agent's action set (``Agent.actions``): an
agent trained on three actions is tested driving three.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from sim import STUDY_ACTIONS, Action, BatchRace, Track
from sim.course import Course
from study.measures import EpisodeResult, episode_result, time_limit
from study.presets import DEFAULT_LAPS

__all__ = ["TEST_JITTER", "as_rows", "drive", "jittered_poses", "run_episodes"]

TEST_JITTER = 10.0
"""Start-pose jitter of a run's test episodes when none is given, px (``jittered_poses``)."""


def jittered_poses(course: Course, episodes: int, jitter: float, seed: int) -> list[tuple]:
    """Start poses: the track's own first, then jittered ones where the car is clear of walls."""
    if episodes <= 0:
        return []
    s = course.track.start
    poses = [(s.x, s.y, s.angle)]
    if jitter <= 0:
        return poses * episodes
    rng = np.random.default_rng(seed)
    step = course.params.turn_step
    while len(poses) < episodes:
        x = s.x + rng.uniform(-jitter, jitter)
        y = s.y + rng.uniform(-jitter, jitter)
        angle = (s.angle + step * int(rng.integers(-1, 2))) % 360
        if course.is_clear(x, y, angle):
            poses.append((x, y, angle))
    return poses


def drive(act_batch, track: Track, poses: list[tuple], *, laps: int = DEFAULT_LAPS,
          limit: int | None = None, reward="study",
          actions: tuple[Action, ...] = STUDY_ACTIONS) -> list[EpisodeResult]:  # fmt: skip
    """Drive one car per pose with ``act_batch(obs (n, 5)) -> actions (n,)`` (indices of
    ``actions``) until each has finished ``laps`` laps, crashed or reached ``limit`` steps
    (default ``time_limit``)."""
    if not poses:
        return []
    limit = limit or time_limit(Course.build(track), laps)
    env = BatchRace(track, len(poses), actions=actions, max_laps=laps, max_steps=limit,
                    reward=reward)  # fmt: skip
    obs, info = env.reset(options={"poses": np.array(poses, dtype=float)})
    lap_times: list[list[int]] = [[] for _ in poses]
    totals = np.zeros(len(poses))
    laps_before = info["laps"]
    for _ in range(limit):
        running = env.running & (env.steps < limit)
        if not running.any():
            break
        obs, reward_, _, _, info = env.step(np.asarray(act_batch(obs), dtype=np.int64))
        totals += reward_
        for i in np.flatnonzero(info["laps"] > laps_before):
            lap_times[i].append(int(info["lap_time"][i]))
        laps_before = info["laps"]
    results = []
    for i, pose in enumerate(poses):
        one = {k: v[i] for k, v in info.items()}
        one["lap_times"] = lap_times[i]
        results.append(
            episode_result(one, env.course, laps, limit, total_reward=float(totals[i]),
                           pose=tuple(float(v) for v in pose))
        )  # fmt: skip
    return results


def run_episodes(
    agent, track: Track, episodes: int, *, laps: int = DEFAULT_LAPS, jitter: float = 0.0,
    seed: int = 0, limit: int | None = None, reward="study",
) -> list[EpisodeResult]:  # fmt: skip
    """Drive ``episodes`` test episodes with ``agent.act_batch`` on the agent's action set
    (``agent.actions``); no learning."""
    poses = jittered_poses(Course.build(track), episodes, jitter, seed)
    return drive(agent.act_batch, track, poses, laps=laps, limit=limit, reward=reward,
                 actions=agent.actions)  # fmt: skip


def as_rows(results: list[EpisodeResult]) -> list[dict]:
    """One flat row per episode (lap times joined with spaces), for CSV files."""
    rows = []
    for i, r in enumerate(results):
        row = {"episode": i, **asdict(r)}
        row["lap_times"] = " ".join(str(t) for t in r.lap_times)
        row["lap_time"] = r.lap_time
        row["pose"] = "" if r.pose is None else " ".join(f"{v:g}" for v in r.pose)
        rows.append(row)
    return rows
