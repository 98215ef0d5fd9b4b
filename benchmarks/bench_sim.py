"""Car-steps per second: ``sim.BatchRace`` (radar lookup table; its numpy step and, with numba
installed, its compiled step) against a straightforward per-pixel ``Surface.get_at`` simulator
(``tutorial_sim.py``), side by side in one run.

Usage:
    python benchmarks/bench_sim.py [--map map1_loop] [--cars 200] [--steps 2000]

Both simulators drive the same cars with the same policy (the wall follower plus 5 % random
actions from one seeded generator) and only their ``step`` calls are timed. A car-step is one
step of one car that was still on the road. numpy is pinned to one thread: the figure is for one
core. The radar table is built before timing (without the disk cache); its build time is
reported separately.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from tutorial_sim import TutorialStyleCars  # noqa: E402

import sim  # noqa: E402
from sim import batch_kernel  # noqa: E402
from sim.baselines import follow_walls  # noqa: E402
from sim.radar import RadarTable  # noqa: E402


def policy(obs, rng, noise=0.05):
    a = follow_walls(np.asarray(obs))
    return np.where(rng.random(len(a)) < noise, rng.integers(0, 6, len(a)), a)


def time_batch(track, n_cars, steps, table, seed=0, compiled=False):
    rng = np.random.default_rng(seed)
    env = sim.BatchRace(track, n_cars, radar_table=table, compiled=compiled)
    obs, _ = env.reset(seed=seed)
    car_steps, elapsed = 0, 0.0
    for _ in range(steps):
        actions = policy(obs, rng)
        alive = int(env.alive.sum())
        if alive == 0:
            obs, _ = env.reset()
            continue
        t = time.perf_counter()
        obs, *_ = env.step(actions)
        elapsed += time.perf_counter() - t
        car_steps += alive
    return car_steps, elapsed


def time_tutorial(track, n_cars, steps, seed=0):
    rng = np.random.default_rng(seed)
    env = TutorialStyleCars(track, n_cars)
    obs = env.reset()
    car_steps, elapsed = 0, 0.0
    for _ in range(steps):
        actions = policy(obs, rng)
        alive = sum(c.alive for c in env.cars)
        if alive == 0:
            obs = env.reset()
            continue
        t = time.perf_counter()
        obs = env.step(actions)
        elapsed += time.perf_counter() - t
        car_steps += alive
    return car_steps, elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--map", default=None)
    parser.add_argument("--cars", type=int, default=200)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--baseline-steps", type=int, default=40)
    args = parser.parse_args()
    track = sim.load_track(args.map or sim.list_tracks()[0])
    t = time.perf_counter()
    table = RadarTable.for_track(track.wall, cache=False)
    build = time.perf_counter() - t
    rates = {}
    for compiled in (False, True) if batch_kernel.AVAILABLE else (False,):
        if compiled:  # compile (or load the compiled code) before timing
            time_batch(track, args.cars, 2, table, compiled=True)
        steps, seconds = time_batch(track, args.cars, args.steps, table, compiled=compiled)
        rates["BatchRace, " + ("compiled" if compiled else "numpy")] = (steps, steps / seconds)
    slow_steps, slow_time = time_tutorial(track, args.cars, args.baseline_steps)
    slow = slow_steps / slow_time
    print(f"map {track.name}, {args.cars} cars, numpy threads pinned to 1")
    print(f"radar table build: {build:.2f} s ({table.lengths.nbytes / 1e6:.0f} MB)")
    for name, (steps, rate) in rates.items():
        print(f"{name:20s}: {rate:12,.0f} car-steps/s ({steps:,} car-steps), "
              f"{rate / slow:,.1f} x get_at")  # fmt: skip
    print(f"{'get_at per pixel':20s}: {slow:12,.0f} car-steps/s ({slow_steps:,} car-steps)")


if __name__ == "__main__":
    main()
