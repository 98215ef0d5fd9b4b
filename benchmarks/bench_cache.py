"""The disk cache of the tracks' tables: a cold build of every bundled map, and its size on disk.

For each map, in a fresh, empty cache folder (``NEATQ_CACHE_DIR``, so nothing is read from the
user's cache), ``sim.Course.build`` loads the track and builds the radar table (``sim.radar``)
and the crash and progress tables (``sim.course.course_tables``), writing to the cache what it
keeps (with numba the radar table is not kept: ``sim.radar.disk_cached``); the script then
times a second, warm build from the disk cache in a new process-level state, and prints the
wall and CPU time of each, and the bytes each map's files take on disk. With numba installed
the builds run the compiled loops of ``sim.table_kernels`` (the first map's cold build also
loads them from numba's cache); ``NEATQ_NUMBA=0`` times the numpy builds.

``--jobs N`` (N > 1) times instead what a comparison does before its runs
(``sim.course.warm_tables``): the disk-cached tables of all the maps, N maps at a time in
spawned worker processes; the line "all" then gives that wall time and the CPU time of this
process and its workers together (per-map cold times are not measured in that mode).

Targets (issue 10): at most about 25 MB per 1920 x 1080 map on disk, and a cold build of the
six bundled maps in at most 15 s.

Usage:  python benchmarks/bench_cache.py [--set bundled|challenge] [--jobs N]
"""

from __future__ import annotations

import argparse
import os
import resource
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


def cpu_with_children() -> float:
    """CPU seconds of this process and of its finished child processes."""
    return sum(
        u.ru_utime + u.ru_stime
        for u in (
            resource.getrusage(resource.RUSAGE_SELF),
            resource.getrusage(resource.RUSAGE_CHILDREN),
        )
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", default="bundled", help="a track set of sim.list_tracks")
    parser.add_argument("--jobs", type=int, default=1, help="maps built at a time (processes)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bench-cache-") as name:
        folder = Path(name)
        os.environ["NEATQ_CACHE_DIR"] = name  # read when a table is cached: set before any
        import sim
        from sim.course import warm_tables

        names = sim.list_tracks(args.set)
        rows = []
        parallel = None
        if args.jobs > 1:
            wall0, cpu0 = time.perf_counter(), cpu_with_children()
            warm_tables(names, jobs=args.jobs)
            parallel = (time.perf_counter() - wall0, cpu_with_children() - cpu0)
        for track_name in names:
            before = folder_bytes(folder)
            wall, cpu = build(track_name) if parallel is None else (float("nan"),) * 2
            size = folder_bytes(folder) - before
            warm_wall, _ = build(track_name)  # warm: read back from the disk cache
            track = sim.load_track(track_name)
            rows.append((track_name, f"{track.width}x{track.height}", size, wall, cpu, warm_wall))
        if parallel is not None:  # all files were written before the loop: no size per map
            rows = [(r[0], r[1], float("nan"), *r[3:]) for r in rows]
        head = ("map", "pixels", "MB on disk", "cold wall s", "cold cpu s", "warm wall s")
        print("{:<14} {:>10} {:>11} {:>12} {:>11} {:>12}".format(*head))
        line = "{:<14} {:>10} {:>11.1f} {:>12.2f} {:>11.2f} {:>12.2f}"
        for track_name, pixels, size, wall, cpu, warm in rows:
            print(line.format(track_name, pixels, size / 2**20, wall, cpu, warm))
        total = [sum(r[k] for r in rows) for k in (2, 3, 4, 5)]
        if parallel is not None:
            total = [folder_bytes(folder), *parallel, total[3]]
        print(line.format("all", "", total[0] / 2**20, *total[1:]))
        mode = (
            f"{args.jobs} maps at a time, wall and CPU of all processes"
            if parallel
            else "one process"
        )
        print(f"(empty cache folder, cold build in {mode}; load average {os.getloadavg()[0]:.1f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
