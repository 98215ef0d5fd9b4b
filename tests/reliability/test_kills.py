"""``study neat`` and ``study compare`` killed with SIGKILL at seeded random moments, then
resumed, end with the same files as a run never stopped: byte for byte, except the wall times
they record (fields naming seconds, ``wall_time.json``, the report) and ``run.json`` (which
records the resume) (issue 11, done-when 2). The runs draw no figures of their own (the
report draws its own): every other file is compared."""

import csv
import io
import json
import signal

import pytest

from tests.reliability.conftest import timed_straight_run
from tests.reliability.moments import stratified_fractions
from tests.wall_clock import without_seconds

pytestmark = pytest.mark.slow

NEAT_ARGS = ["--generations", 8, "--pop", 10, "--max-steps", 150, "--seed", 3, "--no-figures"]
COMPARE_ARGS = ["--maps", "map1_loop", "--seeds", 1, "--budget", 2000, "--test-episodes", 1,
                "--jobs", 1, "--no-run-figures"]  # fmt: skip


NEAT_MOMENTS = stratified_fractions(21)
COMPARE_MOMENTS = stratified_fractions(22)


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
def kill_and_resume(run_cli, stop_during):
    """``kill_and_resume(command, args, folder, fraction, span)``: ``study COMMAND ARGS``
    started into ``folder`` in a child process, killed with SIGKILL at ``fraction`` of its run
    after ``run.json`` appears there (``span`` s, the straight run's), then resumed to the
    end."""

    def run(command, args, folder, fraction, span):
        child = stop_during(command, args, folder, "run.json", fraction, span, signal.SIGKILL)
        assert child.returncode == -signal.SIGKILL
        assert run_cli([command, "--resume", folder]) == 0

    return run


@pytest.fixture(scope="module")
def straight_neat(tmp_path_factory, launcher):
    """The NEAT run never stopped, and how long it ran after ``run.json`` appeared."""
    out = tmp_path_factory.mktemp("neat") / "run"
    return out, timed_straight_run(launcher, "neat", NEAT_ARGS, out, "run.json")


@pytest.fixture(scope="module")
def straight_compare(tmp_path_factory, launcher):
    """The comparison never stopped, and how long it ran after ``run.json`` appeared."""
    out = tmp_path_factory.mktemp("compare") / "run"
    return out, timed_straight_run(launcher, "compare", COMPARE_ARGS, out, "run.json")


@pytest.mark.parametrize("fraction", NEAT_MOMENTS)
def test_neat_killed_at_a_random_moment_resumes_to_the_same_files(
    fraction, straight_neat, tmp_path, kill_and_resume
):
    straight, span = straight_neat
    kill_and_resume("neat", NEAT_ARGS, tmp_path / "run", fraction, span)
    assert_same_files(tmp_path / "run", straight)


@pytest.mark.parametrize("fraction", COMPARE_MOMENTS)
def test_compare_killed_at_a_random_moment_resumes_to_the_same_files(
    fraction, straight_compare, tmp_path, kill_and_resume
):
    straight, span = straight_compare
    kill_and_resume("compare", COMPARE_ARGS, tmp_path / "run", fraction, span)
    assert_same_files(tmp_path / "run", straight)
