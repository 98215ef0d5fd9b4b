"""Resume checks every file it continues from against the run's own settings, and names the
file that does not belong (issue 11, item 4)."""

import re
import shutil

import pytest

from qlearn import QLearner
from sim.actions import STUDY_ACTIONS
from study.presets import preset_qconfig
from study.q_state import STUDY_STATE, RadarState

NAMES = [a.name for a in STUDY_ACTIONS]
MORE_Q = ["--episodes", "40", "--max-steps", "200", "--test-episodes", "2"]


def _copy(run, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(run, folder)
    return folder


@pytest.fixture
def refused(capsys, folder_state, run_cli):
    """``refused(argv, folder, *needles)``: ``study ARGV`` exits 2 with every needle in its
    error, and leaves ``folder`` as it was."""

    def check(argv, folder, *needles) -> None:
        before = folder_state(folder)
        assert run_cli(argv) == 2
        err = capsys.readouterr().err
        assert all(n in err for n in needles), err
        assert folder_state(folder) == before  # nothing trained, nothing rewritten

    return check


def test_a_foreign_q_table_with_other_actions_is_refused(q_run, tmp_path, refused):
    folder = _copy(q_run, tmp_path)
    alien = QLearner((11,) * 5, 3, alpha=0.9, gamma=0.5, epsilon=0.7, seed=1)
    alien.save(folder / "qtable.npz")
    refused(["qlearn", "--resume", folder, *MORE_Q], folder,
            str(folder / "qtable.npz"), "n_actions")  # fmt: skip


def test_a_q_table_of_another_seed_is_refused(q_run, tmp_path, refused):
    folder = _copy(q_run, tmp_path)  # q_run is seed 3
    cfg = preset_qconfig("quick", train_episodes=30, test_episodes=2, max_steps=200, seed=4)
    disc = STUDY_STATE.discretizer()
    cfg.make_learner(len(NAMES), NAMES, seed=4, discretizer=disc).save(folder / "qtable.npz")
    refused(["qlearn", "--resume", folder, *MORE_Q], folder,
            str(folder / "qtable.npz"), "seed is 4")  # fmt: skip


def test_a_q_table_of_another_discretisation_is_refused(q_run, tmp_path, refused):
    """Same shape, other bucket edges: 11 buckets of 10 px are not the study's of 20 px."""
    folder = _copy(q_run, tmp_path)  # q_run is seed 3
    cfg = preset_qconfig("quick", train_episodes=30, test_episodes=2, max_steps=200, seed=3)
    other = RadarState(radar_high=110.0)
    agent = cfg.make_learner(len(NAMES), NAMES, seed=3, discretizer=other.discretizer())
    agent.metadata["radar_state"] = other.to_dict()
    agent.save(folder / "qtable.npz")
    refused(["qlearn", "--resume", folder, *MORE_Q], folder,
            str(folder / "qtable.npz"), "radar_high is 110.0",
            "radar state says 220.0")  # fmt: skip


def test_a_q_table_that_records_no_settings_is_refused(q_run, tmp_path, refused):
    folder = _copy(q_run, tmp_path)
    QLearner((11,) * 5, 6, alpha=0.8, gamma=0.99, epsilon=0.8, seed=3, action_names=NAMES).save(
        folder / "qtable.npz"
    )
    refused(["qlearn", "--resume", folder, *MORE_Q], folder,
            str(folder / "qtable.npz"), "recorded qconfig is 'absent'")  # fmt: skip


@pytest.mark.slow
def test_the_run_s_own_table_resumes(q_run, tmp_path, run_cli):
    folder = _copy(q_run, tmp_path)
    assert run_cli(["qlearn", "--resume", folder, *MORE_Q]) == 0
    assert QLearner.load(folder / "qtable.npz").episodes_trained == 40


def test_a_checkpoint_of_another_config_is_refused(neat_run, tmp_path, refused):
    folder = _copy(neat_run, tmp_path)  # 2 generations: checkpoint-2 is the newest
    ini = folder / "config.ini"
    text = ini.read_text()
    ini.write_text(re.sub(r"(conn_add_prob\s*=\s*)\S+", r"\g<1>0.123", text))
    assert ini.read_text() != text
    checkpoint = sorted(folder.glob("checkpoint-*"))[-1]
    refused(["neat", "--resume", folder, "--generations", "3"], folder,
            str(checkpoint), "[DefaultGenome] conn_add_prob", "(config.ini: 0.123)")  # fmt: skip
