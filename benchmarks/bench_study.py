"""Wall and CPU time of the study's ``paper`` presets on one map, through the real command line,
today's code against a recorded earlier commit, side by side in one run.

Usage:
    python benchmarks/bench_study.py [--map map1_loop] [--only neat|qlearn]
        [--fitness study|progress] [--generations N] [--repeats R]
        [--baseline COMMIT | --no-baseline]

Each command runs as its own process (the ``study`` command's entry point): today's from this
checkout, the baseline's from a copy of ``COMMIT`` extracted with ``git archive`` into a
temporary folder (by default the commit before issue 10's faster NEAT drive). Old and new runs
alternate, ``R``
times each, so that both see the same load; the table reports each run's wall time and the CPU
time of its process, and the ratio of the medians. Both versions drive the same cars with the
same seed, so their summaries must agree (the script says whether they do). The disk cache is
warmed for both versions before timing starts.

Targets: the NEAT paper preset (Table II: 200 genomes x 100 generations x up to 2000 steps) in
at most half of the baseline's time (issue 10); the Q-learning paper preset (Table I) in at most
10 minutes (issue 5).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASELINE = "af01621"
"""The last commit before issue 10's faster NEAT drive and lighter caches."""
STUDY = "import sys; from study.cli import main; sys.exit(main(sys.argv[1:]))"
"""The ``study`` console script's entry point, run from a given checkout."""
COMPARED = ("env_steps", "best_fitness", "generations", "final_generation", "nodes")
"""Summary fields that two versions driving the same seed must agree on."""


def extract(commit: str, folder: Path) -> Path:
    """A copy of the repository at ``commit`` in ``folder`` (no git metadata touched)."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit], check=True,
                             capture_output=True).stdout  # fmt: skip
    folder.mkdir(parents=True)
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive, check=True)
    return folder


def run(code: Path, argv: list[str]) -> tuple[float, float]:
    """Run the ``study`` command with ``argv`` from ``code``; returns (wall s, CPU s of the
    process)."""
    env = dict(os.environ, PYTHONPATH=str(code))
    command = [sys.executable, "-c", STUDY, *argv]
    before = os.times()
    start = time.perf_counter()
    done = subprocess.run(command, cwd=code, env=env, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)  # fmt: skip
    wall = time.perf_counter() - start
    after = os.times()
    if done.returncode != 0:
        raise SystemExit(f"study {' '.join(argv)} failed in {code}:\n{done.stderr[-2000:]}")
    cpu = (after.children_user - before.children_user) + (
        after.children_system - before.children_system
    )
    return wall, cpu


def warm(code: Path, track: str) -> None:
    """Build (or load) the map's tables once with this version, so timing excludes it."""
    script = f"import sim; sim.BatchRace({track!r}, 1)"
    env = dict(os.environ, PYTHONPATH=str(code))
    subprocess.run([sys.executable, "-c", script], cwd=code, env=env, check=True,
                   capture_output=True)  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--map", default="map1_loop")
    parser.add_argument("--only", choices=["neat", "qlearn"], default="neat")
    parser.add_argument("--fitness", choices=["study", "progress"], default=None,
                        help="NEAT fitness (default: the preset's, study)")  # fmt: skip
    parser.add_argument("--generations", type=int, default=None,
                        help="fewer generations than the preset's 100 (a quick look)")  # fmt: skip
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--baseline", default=BASELINE)
    parser.add_argument("--no-baseline", action="store_true", help="time today's code only")
    args = parser.parse_args()
    extra = ["--fitness", args.fitness] if args.fitness else []
    if args.generations and args.only == "neat":
        extra += ["--generations", str(args.generations)]
    with tempfile.TemporaryDirectory() as tmp:
        versions = {"new": ROOT}
        if not args.no_baseline:
            versions["old"] = extract(args.baseline, Path(tmp) / "baseline")
        for code in versions.values():
            warm(code, args.map)
        times: dict[str, list[tuple[float, float]]] = {name: [] for name in versions}
        summaries: dict[str, dict] = {}
        for r in range(args.repeats):
            for name, code in reversed(list(versions.items())):  # old first, then new
                out = Path(tmp) / f"{name}-{r}"
                argv = [args.only, "--map", args.map, "--preset", "paper", "--out", str(out)]
                wall, cpu = run(code, argv + extra)
                times[name].append((wall, cpu))
                summaries[name] = json.loads((out / "summary.json").read_text())
                print(f"{name} run {r + 1}: wall {wall:7.1f} s  cpu {cpu:7.1f} s", flush=True)
    label = f"{args.only} --preset paper on {args.map}" + (" " + " ".join(extra) if extra else "")
    print(f"\n{label}, {args.repeats} run(s) each, load average {os.getloadavg()[0]:.1f}")
    print(f"{'version':8s} {'median wall s':>14s} {'median cpu s':>13s} {'env steps':>12s}")
    medians = {}
    for name in reversed(list(versions)):
        wall = statistics.median(t[0] for t in times[name])
        cpu = statistics.median(t[1] for t in times[name])
        medians[name] = (wall, cpu)
        steps = summaries[name].get("env_steps", 0)
        print(f"{name:8s} {wall:14.1f} {cpu:13.1f} {steps:12,d}")
    if "old" in medians:
        (ow, oc), (nw, nc) = medians["old"], medians["new"]
        print(f"old / new: wall {ow / nw:.2f}x, cpu {oc / nc:.2f}x (baseline {args.baseline})")
        same = all(summaries["old"].get(k) == summaries["new"].get(k) for k in COMPARED)
        print(f"same results ({', '.join(COMPARED)}): {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
