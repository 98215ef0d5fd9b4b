"""Car-steps per second: ``sim.BatchRace`` (radar lookup table; its numpy step and, with numba
installed, its compiled step) against a straightforward per-pixel ``Surface.get_at`` simulator
(``tutorial_sim.py``), side by side in one run.

Usage:
    python benchmarks/bench_sim.py [--map map1_loop] [--cars 200] [--steps 2000]

Both simulators drive the same cars with the same policy (the wall follower plus 5 % random
actions from one seeded generator) and only their ``step`` calls are timed, in wall time and in
the CPU time of the timing thread (on a machine shared with other jobs, wall time grows with the
load and CPU time much less). A car-step is one step of one car that was still on the road.
numpy is pinned to one thread: the figure is for one core. ``BatchRace.step`` builds its
``info`` arrays only when they are read (``sim.batch_info``); the "+ info read" rows read every
one of them after every step, as a caller that wants them all would. The radar table is built
before timing (without the disk cache); its build time is reported separately.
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


def time_batch(track, n_cars, steps, table, seed=0, compiled=False, read_info=False):
    """Car-steps driven, and the wall and CPU seconds their ``step`` calls took."""
    rng = np.random.default_rng(seed)
    env = sim.BatchRace(track, n_cars, radar_table=table, compiled=compiled)
    obs, _ = env.reset(seed=seed)
    car_steps, wall, cpu = 0, 0.0, 0.0
    for _ in range(steps):
        actions = policy(obs, rng)
        alive = int(env.alive.sum())
        if alive == 0:
            obs, _ = env.reset()
            continue
        t, c = time.perf_counter(), time.thread_time()
        obs, _, _, _, info = env.step(actions)
        if read_info:
            info = dict(info)
        wall += time.perf_counter() - t
        cpu += time.thread_time() - c
        car_steps += alive
    return car_steps, wall, cpu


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
        for read_info in (False, True):
            name = "compiled" if compiled else "numpy"
            name = f"BatchRace, {name}" + (" + info read" if read_info else "")
            options = {"compiled": compiled, "read_info": read_info}
            rates[name] = time_batch(track, args.cars, args.steps, table, **options)
    slow_steps, slow_time = time_tutorial(track, args.cars, args.baseline_steps)
    slow = slow_steps / slow_time
    load = os.getloadavg()[0]
    print(f"map {track.name}, {args.cars} cars, numpy threads pinned to 1, load average {load:.1f}")
    print(f"radar table build: {build:.2f} s ({table.lengths.nbytes / 1e6:.0f} MB)")
    print(f"{'':30s} {'car-steps/s wall':>17s} {'car-steps/s CPU':>16s} {'x get_at':>9s}")
    for name, (steps, wall, cpu) in rates.items():
        line = f"{name:30s} {steps / wall:17,.0f} {steps / cpu:16,.0f} {steps / wall / slow:9,.0f}"
        print(line + f"  ({steps:,} car-steps)")
    line = f"{'get_at per pixel (wall)':30s} {slow:17,.0f}"
    print(line + f"  ({slow_steps:,} car-steps)")


if __name__ == "__main__":
    main()
