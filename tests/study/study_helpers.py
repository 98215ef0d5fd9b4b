"""Helpers shared by the tests of ``study/``: the CLI entry point with an exit code, and small
readers."""

import csv
import json

from study.cli import main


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
