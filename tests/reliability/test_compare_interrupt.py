"""Ctrl-C to ``study compare`` stops it at once: queued runs are cancelled and running ones
ended, instead of the parent waiting for every worker to finish its jobs (issue 11, item 11);
``--resume`` then runs the unfinished runs again."""

import os
import signal
import time
from pathlib import Path

import pytest


def children_of(pid: int) -> set[int]:
    """The child processes of ``pid`` (Linux /proc)."""
    found = set()
    for task in Path(f"/proc/{pid}/task").glob("*"):
        text = (task / "children").read_text() if (task / "children").exists() else ""
        found |= {int(p) for p in text.split()}
    return found


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return stat.exists() and stat.read_text().split()[2] != "Z"  # a zombie has ended


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_ctrl_c_stops_a_comparison_and_its_workers_at_once(tmp_path, start_study):
    out = tmp_path / "cmp"
    # four runs of 300 M steps each, their episode and generation caps lifted: minutes of work
    # per worker on any machine, so none can finish in time (with 3 M steps and the preset's
    # caps, a Q-learning run ended in about 2 s on a fast machine)
    long = tmp_path / "long.toml"
    long.write_text("q_episodes = 1_000_000\nneat_max_generations = 100_000\n", encoding="utf-8")
    child = start_study(["compare", "--config", long, "--maps", "map1_loop", "--seeds", 2,
                         "--budget", 300_000_000, "--test-episodes", 2, "--jobs", 2,
                         "--out", out])  # fmt: skip
    workers: set[int] = set()
    end = time.monotonic() + 120
    while len(workers) < 2 and time.monotonic() < end and child.poll() is None:
        workers = children_of(child.pid)
        time.sleep(0.2)
    assert len(workers) >= 2, "the workers did not start"
    time.sleep(2)  # the workers are inside their first runs
    child.send_signal(signal.SIGINT)  # to the parent only, as `kill -INT` does
    started = time.monotonic()
    code = child.wait(timeout=60)
    waited = time.monotonic() - started
    err = child.stderr.read()
    assert code == 130, err
    assert f"--resume {out}" in err
    assert waited < 30, f"the parent took {waited:.0f} s to stop"  # a run takes minutes
    time.sleep(0.5)
    assert not [p for p in workers if alive(p)], "workers outlived the comparison"
    assert not list((out / "runs").glob("*/result.json"))  # nothing finished, nothing faked
