"""The disk cache of the tracks' tables: a cold build of every bundled map, and its size on disk.

For each map, in a fresh, empty cache folder (``NEATQ_CACHE_DIR``, so nothing is read from the
user's cache), ``sim.Course.build`` builds the radar table (``sim.radar``) and the crash and
progress tables (``sim.course.course_tables``) and writes them to the cache; the script then
times a second, warm build from the disk cache in a new process-level state, and prints the
wall and CPU time of each, and the bytes each map's files take on disk. With numba installed
the builds run the compiled loops of ``sim.table_kernels`` (the first map's cold build also
loads them from numba's cache); ``NEATQ_NUMBA=0`` times the numpy builds.

Targets (issue 10): at most about 25 MB per 1920 x 1080 map on disk, and a cold build of the
six bundled maps in at most 15 s.

Usage:  python benchmarks/bench_cache.py [--maps all|NAME,...] [--set bundled|challenge]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def folder_bytes(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.iterdir() if p.is_file())


def build(name: str) -> tuple[float, float]:
    """Build one map's course with the in-process caches cleared: wall and CPU seconds."""
    import sim
    from sim import course as course_module
    from sim import radar as radar_module

    course_module._CACHE.clear()
    radar_module._MEMORY.clear()
    wall0, cpu0 = time.perf_counter(), time.process_time()
    sim.Course.build(sim.load_track(name))
    return time.perf_counter() - wall0, time.process_time() - cpu0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", default="bundled", help="a track set of sim.list_tracks")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bench-cache-") as name:
        folder = Path(name)
        os.environ["NEATQ_CACHE_DIR"] = name  # read when a table is cached: set before any
        import sim

        names = sim.list_tracks(args.set)
        rows = []
        for track_name in names:
            before = folder_bytes(folder)
            wall, cpu = build(track_name)  # cold: nothing of this map is cached
            size = folder_bytes(folder) - before
            warm_wall, _ = build(track_name)  # warm: read back from the disk cache
            track = sim.load_track(track_name)
            rows.append((track_name, f"{track.width}x{track.height}", size, wall, cpu, warm_wall))
        head = ("map", "pixels", "MB on disk", "cold wall s", "cold cpu s", "warm wall s")
        print("{:<14} {:>10} {:>11} {:>12} {:>11} {:>12}".format(*head))
        line = "{:<14} {:>10} {:>11.1f} {:>12.2f} {:>11.2f} {:>12.2f}"
        for track_name, pixels, size, wall, cpu, warm in rows:
            print(line.format(track_name, pixels, size / 2**20, wall, cpu, warm))
        total = [sum(r[k] for r in rows) for k in (2, 3, 4, 5)]
        print(line.format("all", "", total[0] / 2**20, *total[1:]))
        print(f"(empty cache folder; load average {os.getloadavg()[0]:.1f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
