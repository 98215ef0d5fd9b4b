"""Helpers shared by the tests of ``study/``: the CLI entry point with an exit code, small
readers, and the tiny budgets every test uses."""

import csv
import json

from study.cli import main

Q_ARGS = ["--episodes", "30", "--max-steps", "200", "--test-episodes", "2"]
NEAT_RUN_ARGS = ["--pop", "10", "--max-steps", "200"]
"""The budget of the ``neat_run`` fixture, which draws its figures."""
NEAT_ARGS = [*NEAT_RUN_ARGS, "--no-figures"]
"""The budget of the tests' other NEAT runs: without figures (they cost about a third of a
short run; ``neat_run``'s are checked)."""
TINY_COMPARE = """\
maps = ["map1_loop"]
seeds = 1
step_budget = 2000
test_episodes = 2
cross_episodes = 1
neat_pop = 10
max_steps = 300
run_figures = false
"""
"""A ``study compare`` config file small enough for an end-to-end test (one map, one seed),
without the runs' own figures (the report draws its own)."""


def run_cli(argv: list) -> int:
    """``study.cli.main(argv)`` as an exit code (argparse's own exits included)."""
    try:
        return main([str(a) for a in argv])
    except SystemExit as exc:  # argparse rejects bad arguments by exiting
        return int(exc.code)


def read_csv(path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def read_json(path):
    return json.loads(path.read_text(encoding="utf-8"))


def folder_state(folder) -> dict[str, tuple[int, int]]:
    """Every file under ``folder`` with its (size, mtime_ns): a fingerprint of its contents."""
    return {
        str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }
