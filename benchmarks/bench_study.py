"""Wall time of the study's ``paper`` presets on one map, through the real command line.

Usage:
    python benchmarks/bench_study.py [--map map1_loop] [--only neat|qlearn]

Targets (issue 5): the NEAT paper preset (Table II: 200 genomes x 100 generations x up to 2000
steps) in at most 2 minutes, and the Q-learning paper preset (Table I: 30,000 episodes of up to
2000 steps, then 100 test episodes) in at most 10 minutes, on a 2-core machine. Radar tables
are built (or loaded from the cache) before timing starts.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import sim
from sim.radar import RadarTable
from study.cli import main as study


def timed(argv: list[str]) -> float:
    start = time.perf_counter()
    code = study(argv)
    if code != 0:
        raise SystemExit(f"study {' '.join(argv)} failed with exit code {code}")
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--map", default="map1_loop")
    parser.add_argument("--only", choices=["neat", "qlearn"], default=None)
    args = parser.parse_args()
    track = sim.load_track(args.map)
    RadarTable.for_track(track.wall)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for learner, target in (("neat", 120.0), ("qlearn", 600.0)):
            if args.only not in (None, learner):
                continue
            out = Path(tmp) / learner
            seconds = timed([learner, "--map", args.map, "--preset", "paper", "--out", str(out)])
            summary = json.loads((out / "summary.json").read_text())
            rows.append((learner, seconds, target, summary["env_steps"]))
    print(f"\nmap {args.map}, paper presets")
    print(f"{'learner':8s} {'seconds':>9s} {'target':>8s} {'env steps':>12s} {'steps/s':>10s}")
    for learner, seconds, target, steps in rows:
        print(f"{learner:8s} {seconds:9.1f} {target:8.0f} {steps:12,d} {steps / seconds:10,.0f}")


if __name__ == "__main__":
    main()
