"""``study qlearn`` stopped for real (SIGINT mid-episode, SIGTERM, SIGKILL at seeded random
moments) and resumed ends with the same files, byte for byte, as a run never stopped
(issue 11, item 2). The runs draw no figures (``--no-figures``): they are not compared."""

import json
import signal

import pytest

from qlearn import QLearner
from tests.reliability.conftest import timed_straight_run
from tests.reliability.moments import stratified_fractions

pytestmark = pytest.mark.slow

ARGS = ["--episodes", "150", "--max-steps", "200", "--test-episodes", "2", "--seed", "4",
        "--save-every", "10", "--no-figures"]  # fmt: skip
SAME_BYTES = ("qtable.npz", "train.csv", "test.csv")


@pytest.fixture(scope="module")
def straight(tmp_path_factory, launcher):
    """The run never stopped, and how long it trained after its first periodic save."""
    out = tmp_path_factory.mktemp("straight") / "run"
    return out, timed_straight_run(launcher, "qlearn", ARGS, out, "qtable.npz")


def assert_same_run(folder, straight) -> None:
    for name in SAME_BYTES:
        assert (folder / name).read_bytes() == (straight / name).read_bytes(), name
    ours, theirs = (json.loads((f / "summary.json").read_text()) for f in (folder, straight))
    timed = {k for k in ours if "seconds" in k}
    assert {k: v for k, v in ours.items() if k not in timed} == {
        k: v for k, v in theirs.items() if k not in timed
    }


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_mid_episode_ends_the_episode_saves_and_resumes_bit_for_bit(
    signum, straight, tmp_path, run_cli, stop_during
):
    folder, (straight, span) = tmp_path / "run", straight
    child = stop_during("qlearn", ARGS, folder, "qtable.npz", 0.3, span, signum)
    assert child.returncode == 130, child.stderr.read()
    err = child.stderr.read()
    assert "stopping after this episode" in err and f"--resume {folder}" in err
    stopped_at = QLearner.load(folder / "qtable.npz").episodes_trained
    assert 10 <= stopped_at < 150  # it stopped while training, at an episode's end
    rows = (folder / "train.csv").read_text().splitlines()
    assert len(rows) == 1 + stopped_at  # the log holds exactly the saved table's episodes
    assert run_cli(["qlearn", "--resume", folder]) == 0
    assert_same_run(folder, straight)


KILL_MOMENTS = stratified_fractions(11)
"""An early, a middle and a late SIGKILL in the training after the first periodic save."""


@pytest.mark.parametrize("fraction", KILL_MOMENTS)
def test_sigkill_at_a_random_moment_resumes_bit_for_bit(
    fraction, straight, tmp_path, run_cli, stop_during
):
    folder, (straight, span) = tmp_path / "run", straight
    child = stop_during("qlearn", ARGS, folder, "qtable.npz", fraction, span, signal.SIGKILL)
    assert child.returncode == -signal.SIGKILL
    saved = QLearner.load(folder / "qtable.npz").episodes_trained
    rows = json.loads((folder / "train.json").read_text())
    assert len(rows) >= saved  # the history was written with (before) the table
    assert run_cli(["qlearn", "--resume", folder]) == 0
    assert_same_run(folder, straight)
