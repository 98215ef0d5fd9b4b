"""``study neat`` and ``study compare`` killed with SIGKILL at seeded random moments, then
resumed, end with the same files as a run never stopped: byte for byte, except the wall times
they record (fields naming seconds, ``wall_time.json``, the report) and ``run.json`` (which
records the resume) (issue 11, done-when 2). The runs draw no figures of their own (the
report draws its own): every other file is compared."""

import csv
import io
import json
import signal
import time

import pytest

from tests.reliability.moments import stratified_delays
from tests.wall_clock import without_seconds

pytestmark = pytest.mark.slow

NEAT_ARGS = ["--generations", 8, "--pop", 10, "--max-steps", 150, "--seed", 3, "--no-figures"]
COMPARE_ARGS = ["--maps", "map1_loop", "--seeds", 1, "--budget", 2000, "--test-episodes", 1,
                "--jobs", 1, "--no-run-figures"]  # fmt: skip


NEAT_DELAYS = stratified_delays(21, 4.0)
COMPARE_DELAYS = stratified_delays(22, 8.0)


def untimed(path):
    """A file's content with its wall-time fields dropped (JSON keys or CSV columns that
    name seconds), ``compare.toml`` without the command line it records (it names the run's
    own --out); other files as bytes."""
    if path.suffix == ".json":
        return without_seconds(json.loads(path.read_text()))
    if path.name == "compare.toml":  # the settings, and the command, which names its --out
        return [line for line in path.read_text().splitlines() if not line.startswith("# made")]
    if path.suffix == ".csv":
        rows = list(csv.DictReader(io.StringIO(path.read_text())))
        return [{k: v for k, v in r.items() if "seconds" not in k} for r in rows]
    return path.read_bytes()


def assert_same_files(folder, straight):
    names = sorted(p.relative_to(straight) for p in straight.rglob("*") if p.is_file())
    ours = sorted(p.relative_to(folder) for p in folder.rglob("*") if p.is_file())
    assert [n for n in ours if n.name != "run.lock"] == [n for n in names if n.name != "run.lock"]
    for name in names:
        if name.name in ("run.json", "run.lock", "wall_time.json") or name.suffix == ".md":
            continue  # run.json records the resume; wall_time.json and the report wall times
        assert untimed(folder / name) == untimed(straight / name), name


@pytest.fixture
def kill_and_resume(run_cli, start_study, wait_for):
    """``kill_and_resume(command, args, folder, first_file, delay)``: ``study COMMAND ARGS``
    started into ``folder`` in a child process, killed with SIGKILL ``delay`` s after
    ``first_file`` appears there, then resumed to the end."""

    def run(command, args, folder, first_file, delay):
        child = start_study([command, *args, "--out", folder])
        wait_for(folder / first_file, child)
        time.sleep(delay)
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=60)
        assert child.returncode in (-signal.SIGKILL, 0)  # 0: it finished before the kill
        assert run_cli([command, "--resume", folder]) == 0

    return run


@pytest.fixture(scope="module")
def straight_neat(tmp_path_factory, run_cli):
    out = tmp_path_factory.mktemp("neat") / "run"
    assert run_cli(["neat", *NEAT_ARGS, "--out", out]) == 0
    return out


@pytest.fixture(scope="module")
def straight_compare(tmp_path_factory, run_cli):
    out = tmp_path_factory.mktemp("compare") / "run"
    assert run_cli(["compare", *COMPARE_ARGS, "--out", out]) == 0
    return out


@pytest.mark.parametrize("delay", NEAT_DELAYS)
def test_neat_killed_at_a_random_moment_resumes_to_the_same_files(
    delay, straight_neat, tmp_path, kill_and_resume
):
    folder = tmp_path / "run"
    kill_and_resume("neat", NEAT_ARGS, folder, "run.json", delay)
    assert_same_files(folder, straight_neat)


@pytest.mark.parametrize("delay", COMPARE_DELAYS)
def test_compare_killed_at_a_random_moment_resumes_to_the_same_files(
    delay, straight_compare, tmp_path, kill_and_resume
):
    folder = tmp_path / "run"
    kill_and_resume("compare", COMPARE_ARGS, folder, "run.json", delay)
    assert_same_files(folder, straight_compare)
