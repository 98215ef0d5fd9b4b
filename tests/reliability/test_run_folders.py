"""One run per folder: runs started together into one ``--out`` never both run, and a folder
being resumed cannot be resumed a second time (issue 11, item 3)."""

import json
import signal

import pytest

from tests.study.budgets import Q_ARGS


@pytest.mark.slow
def test_two_runs_started_into_one_folder_never_both_run(tmp_path, start_study):
    out = tmp_path / "shared"
    children = [start_study(["qlearn", *Q_ARGS, "--seed", s, "--out", out]) for s in (1, 2)]
    ends = [(c.wait(timeout=300), c.stderr.read()) for c in children]
    codes = sorted(code for code, _ in ends)
    assert codes == [0, 2], ends
    refused = next(err for code, err in ends if code == 2)
    assert str(out) in refused
    winner = json.loads((out / "run.json").read_text())["args"]["seed"]
    assert json.loads((out / "qconfig.json").read_text())["seed"] == winner


@pytest.mark.slow
def test_resume_of_a_folder_in_use_is_refused_naming_the_lock(
    q_run, tmp_path, capsys, run_cli, hold_lock
):
    import shutil

    folder = tmp_path / "run"
    shutil.copytree(q_run, folder)
    holder = hold_lock(folder)
    assert run_cli(["qlearn", "--resume", folder]) == 2
    err = capsys.readouterr().err
    assert str(folder / "run.lock") in err and f"process {holder.pid}" in err
    holder.send_signal(signal.SIGKILL)  # the holder dies, as a killed run would
    holder.wait()
    # the kernel released the killed holder's lock: the folder resumes (nothing left to train)
    assert run_cli(["qlearn", "--resume", folder]) == 0
    assert not (folder / "run.lock").exists()


def test_new_run_into_a_folder_in_use_is_refused(tmp_path, capsys, run_cli, hold_lock):
    folder = tmp_path / "new"
    folder.mkdir()
    hold_lock(folder)
    assert run_cli(["qlearn", *Q_ARGS, "--out", folder]) == 2
    assert "run.lock" in capsys.readouterr().err
    assert [p.name for p in folder.iterdir()] == ["run.lock"]
