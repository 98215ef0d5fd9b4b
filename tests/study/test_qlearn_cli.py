"""``study qlearn`` through the real entry point: the run folder, reproducibility, resume."""

import os
import signal
from pathlib import Path

import numpy as np
import pytest

import study.q_run
from qlearn import QLearner
from tests.study.budgets import Q_ARGS

Q_FILES = {
    "run.json", "qconfig.json", "qtable.npz", "train.csv", "test.csv",
    "train_reward.png", "test_reward.png", "summary.json",
}  # fmt: skip


def test_run_folder_holds_every_result_file(q_run):
    names = {p.name for p in q_run.iterdir()}
    assert Q_FILES <= names
    for png in ("train_reward.png", "test_reward.png"):
        assert (q_run / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_run_json_records_seed_args_and_versions(q_run, read_json):
    info = read_json(q_run / "run.json")
    assert info["command"] == "qlearn"
    assert info["args"]["seed"] == 3
    assert info["args"]["episodes"] == 30
    assert info["args"]["max_steps"] == 200
    assert info["args"]["map"] == "map1_loop"
    assert {"python", "numpy", "matplotlib", "pygame", "study"} <= set(info["versions"])


def test_qconfig_and_table_describe_the_run(q_run, read_json):
    cfg = read_json(q_run / "qconfig.json")
    assert (cfg["train_episodes"], cfg["test_episodes"], cfg["max_steps"]) == (30, 2, 200)
    assert cfg["seed"] == 3
    agent = QLearner.load(q_run / "qtable.npz")
    assert agent.q.shape == (11, 11, 11, 11, 11, 6)
    assert agent.episodes_trained == 30


def test_csvs_have_one_row_per_episode_and_summary_matches_them(q_run, read_csv, read_json):
    train = read_csv(q_run / "train.csv")
    test = read_csv(q_run / "test.csv")
    assert [int(r["episode"]) for r in train] == list(range(30))
    assert len(test) == 2
    assert all(1 <= int(r["length"]) <= 200 for r in train + test)
    summary = read_json(q_run / "summary.json")
    assert summary["episodes"] == 30
    assert summary["env_steps"] == sum(int(r["length"]) for r in train)
    mean_test = sum(float(r["return"]) for r in test) / 2
    assert summary["test_mean_return"] == pytest.approx(mean_test)


@pytest.mark.slow
def test_same_seed_gives_identical_train_csv(q_run, tmp_path, run_cli):
    assert run_cli(["qlearn", *Q_ARGS, "--seed", "3", "--out", tmp_path / "again"]) == 0
    assert (tmp_path / "again" / "train.csv").read_bytes() == (q_run / "train.csv").read_bytes()


@pytest.mark.slow
def test_another_seed_gives_another_training(q_run, tmp_path, run_cli):
    assert run_cli(["qlearn", *Q_ARGS, "--seed", "4", "--out", tmp_path / "other"]) == 0
    assert (tmp_path / "other" / "train.csv").read_bytes() != (q_run / "train.csv").read_bytes()


@pytest.fixture
def finished_copy(q_run, tmp_path):
    """A copy of ``q_run`` (a finished 30-episode run, seed 3) of the test's own, to resume."""
    import shutil

    return Path(shutil.copytree(q_run, tmp_path / "run"))


@pytest.mark.slow
def test_resume_of_finished_run_with_its_arguments_trains_nothing(finished_copy, run_cli):
    before = (finished_copy / "train.csv").read_bytes()
    table = QLearner.load(finished_copy / "qtable.npz").q.copy()
    assert run_cli(["qlearn", *Q_ARGS, "--seed", "3", "--resume", finished_copy]) == 0
    assert (finished_copy / "train.csv").read_bytes() == before
    again = QLearner.load(finished_copy / "qtable.npz")
    assert again.episodes_trained == 30
    assert np.array_equal(again.q, table)


@pytest.mark.slow
def test_bare_resume_of_finished_run_trains_nothing(finished_copy, folder_state, run_cli):
    before = folder_state(finished_copy)["train.csv"]
    assert run_cli(["qlearn", "--resume", finished_copy]) == 0
    assert QLearner.load(finished_copy / "qtable.npz").episodes_trained == 30
    assert folder_state(finished_copy)["train.csv"] == before


def _interrupt_after(monkeypatch, episodes: int) -> None:
    """Send this process a real SIGINT (a Ctrl-C) while episode ``episodes`` ends, before its
    row is logged: the run must stop after exactly that many episodes."""
    original = study.q_run.TrainingLog.__call__

    def call(self, record, agent):
        if self.done + 1 >= episodes:
            os.kill(os.getpid(), signal.SIGINT)
        return original(self, record, agent)

    monkeypatch.setattr(study.q_run.TrainingLog, "__call__", call)


def _count_episodes(monkeypatch) -> list:
    """Record every training episode's number from now on."""
    seen = []
    original = study.q_run.TrainingLog.__call__

    def call(self, record, agent):
        seen.append(record.episode)
        return original(self, record, agent)

    monkeypatch.setattr(study.q_run.TrainingLog, "__call__", call)
    return seen


@pytest.fixture
def interrupted(tmp_path, monkeypatch, capsys, run_cli):
    """A 30-episode run stopped by Ctrl-C after 12 episodes: (folder, exit code, stderr)."""
    out = tmp_path / "cut"
    _interrupt_after(monkeypatch, 12)
    # pytest run as a background job inherits SIGINT ignored, and the Ctrl-C would never
    # arrive: this process gets Python's own handler while the run lasts
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        code = run_cli(["qlearn", *Q_ARGS, "--seed", "3", "--out", out])
    finally:
        signal.signal(signal.SIGINT, before)
    monkeypatch.undo()
    return out, code, capsys.readouterr().err


@pytest.mark.slow
def test_ctrl_c_exits_130_and_keeps_the_trained_table(interrupted):
    out, code, err = interrupted
    assert code == 130
    assert f"continue with: study qlearn --resume {out.resolve()}" in err
    assert QLearner.load(out / "qtable.npz").episodes_trained == 12


@pytest.mark.slow
def test_ctrl_c_keeps_the_training_log(interrupted, read_csv):
    out, _, _ = interrupted
    assert [int(r["episode"]) for r in read_csv(out / "train.csv")] == list(range(12))


@pytest.mark.slow
def test_resume_after_ctrl_c_ends_like_a_straight_run(q_run, interrupted, run_cli):
    out, _, _ = interrupted
    assert run_cli(["qlearn", *Q_ARGS, "--seed", "3", "--resume", out]) == 0
    assert (out / "train.csv").read_bytes() == (q_run / "train.csv").read_bytes()
    straight = QLearner.load(q_run / "qtable.npz").q
    assert np.array_equal(QLearner.load(out / "qtable.npz").q, straight)


@pytest.mark.slow
def test_resume_after_ctrl_c_trains_only_the_rest(interrupted, monkeypatch, run_cli):
    out, _, _ = interrupted
    seen = _count_episodes(monkeypatch)
    assert run_cli(["qlearn", *Q_ARGS, "--seed", "3", "--resume", out]) == 0
    assert seen == list(range(12, 30))


@pytest.mark.slow
def test_resume_with_more_episodes_appends_them(finished_copy, read_csv, read_json, run_cli):
    first = read_csv(finished_copy / "train.csv")
    args = ["--episodes", "45", "--max-steps", "200", "--test-episodes", "2"]
    assert run_cli(["qlearn", *args, "--seed", "3", "--resume", finished_copy]) == 0
    rows = read_csv(finished_copy / "train.csv")
    assert [int(r["episode"]) for r in rows] == list(range(45))
    assert rows[:30] == first
    assert QLearner.load(finished_copy / "qtable.npz").episodes_trained == 45
    assert read_json(finished_copy / "summary.json")["episodes"] == 45


@pytest.mark.slow
def test_resume_with_more_episodes_updates_qconfig(finished_copy, read_json, run_cli):
    args = ["--episodes", "45", "--max-steps", "200", "--test-episodes", "2"]
    assert run_cli(["qlearn", *args, "--seed", "3", "--resume", finished_copy]) == 0
    assert read_json(finished_copy / "qconfig.json")["train_episodes"] == 45


@pytest.mark.slow
def test_extended_run_follows_the_schedules_its_qconfig_describes(
    tmp_path, read_csv, read_json, run_cli
):
    from qlearn import QConfig

    out = tmp_path / "ext"
    small = ["--max-steps", "100", "--test-episodes", "1", "--seed", "1"]
    assert run_cli(["qlearn", "--episodes", "10", *small, "--out", out]) == 0
    assert run_cli(["qlearn", "--episodes", "40", "--resume", out]) == 0
    cfg = QConfig.from_dict(read_json(out / "qconfig.json"))
    epsilon, alpha = cfg.epsilon_schedule(), cfg.alpha_schedule()
    rows = read_csv(out / "train.csv")
    assert len(rows) == cfg.train_episodes == 40
    for r in rows:
        k = int(r["episode"])
        assert float(r["epsilon"]) == pytest.approx(epsilon(k)), k
        assert float(r["alpha"]) == pytest.approx(alpha(k)), k


@pytest.mark.slow
def test_resumed_summary_keeps_the_first_lap_and_the_training_time(tmp_path, read_json, run_cli):
    out = tmp_path / "lapped"
    assert run_cli(["qlearn", "--episodes", "100", "--test-episodes", "1", "--out", out]) == 0
    first = read_json(out / "summary.json")
    assert first["first_lap_env_steps"] is not None  # the premise: it lapped before the resume
    assert run_cli(["qlearn", "--episodes", "110", "--resume", out]) == 0
    again = read_json(out / "summary.json")
    assert again["first_lap_env_steps"] == first["first_lap_env_steps"]
    assert again["first_lap_seconds"] == first["first_lap_seconds"]
    assert again["train_seconds"] >= first["train_seconds"]


@pytest.mark.slow
def test_resume_with_fewer_episodes_says_what_is_wrong(finished_copy, capsys, run_cli):
    before = (finished_copy / "train.csv").read_bytes()
    code = run_cli(["qlearn", "--episodes", "5", "--resume", finished_copy])
    err = capsys.readouterr().err
    assert code in (0, 2)
    if code == 2:
        assert "30" in err and "--episodes" in err and "decay_fraction" not in err
    assert (finished_copy / "train.csv").read_bytes() == before
