"""Testing a trained agent: episodes on a track, from the start pose or from jittered ones.

A trained agent is deterministic (NEAT's argmax; Q's greedy table lookup, with random ties) and so
is the simulator, so test episodes from one start pose repeat one another. To make a crash rate
mean something, ``jitter`` moves each test episode's start (after the first) by up to ``jitter``
px in x and y and turns it by -15, 0 or +15 degrees, drawn from a seeded generator; a pose that
would start the car on a wall (or off the map) is drawn again.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from sim import RaceEnv, Track


@dataclass
class EpisodeResult:
    laps: int
    checkpoints: int
    crashed: bool
    distance: float
    steps: int
    total_reward: float


def jittered_poses(env: RaceEnv, episodes: int, jitter: float, seed: int) -> list[tuple]:
    """Start poses: the track's own first, then jittered ones that do not start on a wall."""
    if episodes <= 0:
        return []
    s = env.track.start
    poses = [(s.x, s.y, s.angle)]
    if jitter <= 0:
        return poses * episodes
    rng = np.random.default_rng(seed)
    step = env.params.turn_step
    while len(poses) < episodes:
        x = s.x + rng.uniform(-jitter, jitter)
        y = s.y + rng.uniform(-jitter, jitter)
        angle = (s.angle + step * int(rng.integers(-1, 2))) % 360
        k, ix, iy = angle // step, math.floor(x), math.floor(y)
        on_map = 0 <= ix < env.track.width and 0 <= iy < env.track.height
        if on_map and not env.crash_table[k, iy, ix]:
            poses.append((x, y, angle))
    return poses


def run_episodes(
    agent, track: Track, episodes: int, *, max_steps: int = 2000, jitter: float = 0.0, seed=0
) -> list[EpisodeResult]:
    """Drive ``episodes`` test episodes with ``agent.act``; no learning."""
    env = RaceEnv(track, max_steps=max_steps)
    results = []
    for pose in jittered_poses(env, episodes, jitter, seed):
        obs, info = env.reset(options={"pose": pose})
        total, terminated, truncated = 0.0, False, False
        while not (terminated or truncated):
            obs, reward, terminated, truncated, info = env.step(agent.act(obs))
            total += reward
        results.append(
            EpisodeResult(
                info["laps"],
                info["checkpoints"],
                bool(terminated),
                info["distance"],
                info["steps"],
                total,
            )  # fmt: skip
        )
    return results


def summarize(results: list[EpisodeResult]) -> dict[str, float]:
    """Mean laps, crash rate, mean distance and mean return over test episodes."""
    n = max(1, len(results))
    return {
        "episodes": len(results),
        "mean_laps": sum(r.laps for r in results) / n,
        "crash_rate": sum(r.crashed for r in results) / n,
        "mean_distance": sum(r.distance for r in results) / n,
        "mean_return": sum(r.total_reward for r in results) / n,
    }


def as_rows(results: list[EpisodeResult]) -> list[dict]:
    return [{"episode": i, **asdict(r)} for i, r in enumerate(results)]
