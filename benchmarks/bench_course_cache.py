"""The in-process course cache on a comparison's access pattern: every run tests on every
track in turn, so a process builds the courses of all tracks, round after round.

For a track set (the 11 ``aspects`` tracks by default), the script builds each track's course
(``sim.Course.build``: from the warm disk cache, plus the radar table, which is rebuilt in
memory when numba is present) ``--rounds`` times in a fixed cyclic order, once with the cache
limited to ``--small-mb`` (room for fewer courses than tracks: each course is evicted just
before it is needed again, as with the former first-in-first-out cache of 8 courses) and once
with the default limit (``sim.course.DEFAULT_CACHE_MB``), alternating, each in a fresh child
process, and prints the wall and CPU time of each and their ratio.

Usage:  python benchmarks/bench_course_cache.py [--set aspects] [--rounds 3] [--small-mb 2400]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def child(track_set: str, rounds: int) -> None:
    """Build every course of the set ``rounds`` times; print wall and CPU seconds."""
    sys.path.insert(0, str(ROOT))
    import sim
    from sim.course import Course

    names = sim.list_tracks(track_set)
    tracks = [sim.load_track(n) for n in names]
    wall, cpu = time.perf_counter(), time.process_time()
    for _ in range(rounds):
        for track in tracks:
            Course.build(track)
    print(f"{time.perf_counter() - wall:.2f} {time.process_time() - cpu:.2f} {len(names)}")


def run(limit_mb: int | None, track_set: str, rounds: int) -> tuple[float, float, int]:
    env = dict(os.environ)
    env.pop("NEATQ_COURSE_CACHE_MB", None)
    if limit_mb is not None:
        env["NEATQ_COURSE_CACHE_MB"] = str(limit_mb)
    out = subprocess.run(
        [sys.executable, __file__, "--child", track_set, str(rounds)],
        env=env, capture_output=True, text=True, check=True,
    ).stdout.split()  # fmt: skip
    return float(out[0]), float(out[1]), int(out[2])


def main() -> None:
    if sys.argv[1:2] == ["--child"]:
        child(sys.argv[2], int(sys.argv[3]))
        return
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--set", default="aspects", help="track set (sim.list_tracks)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--small-mb", type=int, default=2400, help="the too-small limit, MB")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f}")
    small = run(args.small_mb, args.set, args.rounds)
    default = run(None, args.set, args.rounds)
    print(f"{small[2]} tracks x {args.rounds} rounds, cyclic")
    print(f"limit {args.small_mb} MB: {small[0]:.1f} s wall, {small[1]:.1f} s CPU")
    print(f"default limit:      {default[0]:.1f} s wall, {default[1]:.1f} s CPU")
    print(f"ratio: {small[0] / default[0]:.1f}x wall, {small[1] / default[1]:.1f}x CPU")


if __name__ == "__main__":
    main()
