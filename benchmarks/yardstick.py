"""How far the wall follower falls short of a track's ceiling: the yardstick of a track set.

Usage:
    python benchmarks/yardstick.py [--set challenge] [--laps 3] [--poses 4] [--seed 0]

The ceiling is the centre line driven at top speed: ``lap_length / max_speed`` steps per lap,
progress ``max_speed`` px per step. The hand-written wall follower ``sim.baselines.follow_walls``
drives from the track's start pose and from ``--poses - 1`` jittered poses (up to 15 px and one
turn step off, each checked by ``sim.trackcheck.start_problems``) until it has driven ``--laps``
laps of centre line, crashes, or runs out of steps (enough for the laps at the minimum speed).
Its progress per step is the signed arc length gained along the centre line
(``sim.centreline.arc_length_map`` and ``wrapped_delta`` on the car's centre after each step),
summed and divided by the steps driven; the table gives it divided by ``max_speed`` (1.0 is
the ceiling's rate; cutting the inside of turns can beat it a little). A run that crashes early
can still have a high rate, so the table also gives the *score*: the progress divided by what
the ceiling makes in the same number of steps, or in the steps it needs for the laps if the run
ended sooner (a crash counts as standing still until then): the fraction of the task done at
the ceiling's pace. The laps of centre line covered and the crashed runs close the row.
"""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import math  # noqa: E402

import numpy as np  # noqa: E402

import sim  # noqa: E402
from sim.baselines import follow_walls  # noqa: E402
from sim.centreline import arc_length_map, centre_line, lap_length, wrapped_delta  # noqa: E402
from sim.trackcheck import start_problems  # noqa: E402


def jittered_poses(track, params, count: int, seed: int) -> list[tuple[float, float, int]]:
    """The start pose, then ``count - 1`` poses near it that pass the start-pose check."""
    s = track.start
    poses = [(s.x, s.y, s.angle)]
    rng = np.random.default_rng(seed)
    while len(poses) < count:
        x, y = s.x + rng.uniform(-15, 15), s.y + rng.uniform(-15, 15)
        angle = (s.angle + params.turn_step * int(rng.integers(-1, 2))) % 360
        moved = dataclasses.replace(track, start=sim.Pose(x, y, angle))
        if not start_problems(moved, params):
            poses.append((x, y, angle))
    return poses


def drive(env, arc, length: float, pose, laps: int) -> tuple[float, int, bool]:
    """(progress px, steps, crashed) of the wall follower from ``pose``."""
    obs, info = env.reset(options={"pose": pose})
    s_before = float(arc[math.floor(info["y"]), math.floor(info["x"])])
    progress, steps = 0.0, 0
    terminated = truncated = False
    while not (terminated or truncated) and progress < laps * length:
        obs, _, terminated, truncated, info = env.step(int(follow_walls(obs)[0]))
        steps += 1
        s_after = float(arc[math.floor(info["y"]), math.floor(info["x"])])
        if not (math.isnan(s_before) or math.isnan(s_after)):
            progress += float(wrapped_delta(s_before, s_after, length))
        s_before = s_after
    return progress, steps, bool(terminated)


def measure(name: str, laps: int, poses: int, seed: int) -> dict:
    """The wall follower's runs on one track, summarised."""
    track = sim.load_track(name)
    params = sim.CarParams()
    line = centre_line(track)
    length = lap_length(line)
    reach = float(track.aspects.get("track_width", 140)) / 2 + 60
    arc = arc_length_map(line, track.width, track.height, reach)
    budget = math.ceil(laps * length / params.min_speed) + 10
    env = sim.RaceEnv(track, max_steps=budget)
    runs = [drive(env, arc, length, p, laps) for p in jittered_poses(track, params, poses, seed)]
    rates = [p / s / params.max_speed for p, s, _ in runs]
    ceiling_steps = laps * length / params.max_speed
    scores = [p / (params.max_speed * max(s, ceiling_steps)) for p, s, _ in runs]
    return {
        "score": float(np.mean(scores)),
        "track": name,
        "lap": length,
        "ceiling": length / params.max_speed,
        "rate": float(np.mean(rates)),
        "rates": rates,
        "laps": float(np.mean([p / length for p, _, _ in runs])),
        "crashes": sum(c for _, _, c in runs),
        "runs": len(runs),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--set", default="challenge", choices=sim.TRACK_SETS)
    parser.add_argument("--laps", type=int, default=3)
    parser.add_argument("--poses", type=int, default=4)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    print(
        "| track | lap (px) | ceiling (steps/lap) | wall follower: progress per step / max speed"
        " (mean; per pose) | score (mean) | laps driven (mean) | crashed runs |"
    )
    print("|---|---|---|---|---|---|---|")
    rows = []
    for name in sim.list_tracks(args.set):
        row = measure(name, args.laps, args.poses, args.seed)
        rows.append(row)
        per_pose = ", ".join(f"{r:.2f}" for r in row["rates"])
        print(
            f"| `{name}` | {row['lap']:.0f} | {row['ceiling']:.0f} | {row['rate']:.2f}"
            f" ({per_pose}) | {row['score']:.2f} | {row['laps']:.2f} |"
            f" {row['crashes']} of {row['runs']} |"
        )
    rate, score = np.mean([r["rate"] for r in rows]), np.mean([r["score"] for r in rows])
    crashes, runs = sum(r["crashes"] for r in rows), sum(r["runs"] for r in rows)
    print(
        f"\nmean over the set: progress per step {rate:.2f} of the ceiling's, score {score:.2f};"
        f" {crashes} of {runs} runs crashed"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
