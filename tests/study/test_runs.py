"""``study.runs``: atomic files, CSV rows, run folders and their errors."""

import os
import stat

import pytest

from study.runs import (
    Progress,
    RunFolderError,
    prepare_run_dir,
    read_run_info,
    write_atomic,
    write_csv,
    write_json,
)
from tests.study.budgets import Q_ARGS


def test_write_atomic_replaces_and_leaves_no_temp_file(tmp_path):
    path = tmp_path / "sub" / "a.txt"
    write_atomic(path, "one")
    write_atomic(path, b"two")
    assert path.read_bytes() == b"two"
    assert [p.name for p in path.parent.iterdir()] == ["a.txt"]


def test_write_atomic_keeps_the_old_file_when_writing_fails(tmp_path):
    path = tmp_path / "a.json"
    write_json(path, {"kept": 1})
    with pytest.raises(TypeError):
        write_atomic(path, 12345)  # neither str nor bytes
    assert path.read_text() == '{\n  "kept": 1\n}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


def test_written_files_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        path = write_atomic(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_write_csv_takes_the_union_of_the_rows_keys(tmp_path, read_csv):
    write_csv(tmp_path / "r.csv", [{"a": 1, "b": 2}, {"b": 3, "c": 4}])
    assert (tmp_path / "r.csv").read_text().splitlines()[0] == "a,b,c"
    assert read_csv(tmp_path / "r.csv") == [
        {"a": "1", "b": "2", "c": ""},
        {"a": "", "b": "3", "c": "4"},
    ]


def test_prepare_run_dir_creates_accepts_empty_and_refuses_non_empty(tmp_path):
    fresh = prepare_run_dir(tmp_path / "a" / "b")
    assert fresh.is_dir()
    assert prepare_run_dir(fresh) == fresh  # still empty: fine
    (fresh / "x").write_text("x")
    with pytest.raises(RunFolderError, match="already exists"):
        prepare_run_dir(fresh)
    with pytest.raises(RunFolderError, match="run.json"):
        prepare_run_dir(fresh, resume=True)


def test_corrupt_run_json_is_a_named_error(tmp_path, capsys, run_cli):
    (tmp_path / "run.json").write_text("{half")
    with pytest.raises(RunFolderError, match="run.json"):
        read_run_info(tmp_path)
    assert run_cli(["qlearn", *Q_ARGS, "--resume", tmp_path]) == 2
    assert "run.json" in capsys.readouterr().err


def test_progress_prints_every_n_and_the_last():
    import io

    buf = io.StringIO()
    progress = Progress(10, "job", every=4, file=buf)
    for done in range(1, 11):
        progress.update(done, "m")
    lines = buf.getvalue().splitlines()
    assert [line.split()[1] for line in lines] == ["4/10", "8/10", "10/10"]
    assert all("eta" in line for line in lines)


def test_eta_after_a_resume_counts_only_the_work_done_since():
    import io
    import time

    buf = io.StringIO()
    progress = Progress(100, "job", file=buf)
    progress.resumed_at(90)  # 90 units were done by an earlier process
    progress.start = time.perf_counter() - 10.0  # 5 units took 10 s here: 2 s a unit
    progress.update(95)
    eta = float(buf.getvalue().split("eta ")[1].rstrip("s\n"))
    assert 9.5 <= eta <= 11  # 5 units left at 2 s each (not 10 / 95 * 5 = 0.5 s)


def test_eta_counts_only_units_done_here_when_done_ones_come_mixed_in():
    """A study's copied runs are reported as they come, among the ones it trains: they take
    no time and leave the rate alone. Until a unit is done here, the ETA is unknown (not
    ``nan``)."""
    import io
    import time

    buf = io.StringIO()
    progress = Progress(10, "compare", file=buf)
    progress.expect_done(4)  # 4 of the 10 runs are complete already
    progress.update(1, "copied", done=True)
    assert buf.getvalue().rstrip().endswith("eta unknown")
    progress.start = time.perf_counter() - 6.0
    progress.update(2, "trained")  # 1 run trained here in 6 s
    progress.update(3, "copied", done=True)
    eta = float(buf.getvalue().splitlines()[-1].split("eta ")[1].rstrip("s"))
    assert 29 <= eta <= 32  # 5 runs left to train at 6 s each; the 2 copied ones left cost 0


def test_a_resumed_q_run_tells_its_progress_how_much_was_done_before(tmp_path):
    from qlearn import EpisodeRecord
    from study.q_run import TrainingLog, episode_row

    before = [
        {**episode_row(EpisodeRecord(k, -1.0, 7, True, False, 0.5, 0.1, {})), "seconds": 1.0 + k}
        for k in range(30)
    ]
    log = TrainingLog(tmp_path, 100, 10, None, show=True, previous=before)
    assert log.progress.done_before == 30 and log.done == 30 and log.budget.spent == 210
    assert log.seconds_before == 30.0 and log.history.first_episode == 0
    assert log.rows() == before  # the restored log writes back the rows it was given


def test_out_naming_a_file_is_a_named_error(tmp_path, capsys, run_cli):
    taken = tmp_path / "notes.txt"
    taken.write_text("keep me")
    assert run_cli(["qlearn", *Q_ARGS, "--out", taken]) == 2
    err = capsys.readouterr().err
    assert str(taken) in err and "is a file" in err
    assert taken.read_text() == "keep me"


@pytest.mark.parametrize("content", ["[]", '"text"', "3"])
def test_run_json_that_is_not_an_object_is_a_named_error(content, tmp_path, capsys, run_cli):
    (tmp_path / "run.json").write_text(content)
    assert run_cli(["qlearn", "--resume", tmp_path]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path / "run.json") in err and "JSON object" in err


@pytest.mark.slow
def test_the_run_lock_is_released_when_the_command_ends(tmp_path, run_cli):
    from study import runlock

    out = tmp_path / "run"
    assert run_cli(["qlearn", *Q_ARGS, "--out", out]) == 0
    assert not runlock.holds(out) and not (out / "run.lock").exists()


def test_resume_removes_the_temporary_files_a_kill_left(tmp_path):
    """A SIGKILL between an atomic writer's temp file and its rename leaves ``.NAME.xxxxxxxx
    .tmp`` behind; the resumed run deletes such files and nothing else."""
    from study.runs import prepare_run_dir, write_run_info

    out = prepare_run_dir(tmp_path / "run")
    write_run_info(out, "qlearn", {})
    (out / "sub").mkdir()
    stale = [out / ".qtable.npz.j4ssxezq.tmp", out / "sub" / ".fig.png.a1b2c3d4.png"]
    kept = [out / "qtable.npz", out / ".hidden", out / "sub" / "notes.tmp"]
    for path in stale + kept:
        path.write_bytes(b"x")
    from study import runlock

    runlock.release(out)
    prepare_run_dir(out, resume=True, command="qlearn")
    assert [p.exists() for p in stale] == [False, False]
    assert all(p.exists() for p in kept)


def test_every_command_opens_its_folder_through_open_run_folder():
    """One route into a run folder: ``prepare_run_dir`` is called by ``open_run_folder``
    alone, so every command checks, locks and records its folder the same way."""
    import re
    from pathlib import Path

    study = Path(__file__).resolve().parents[2] / "study"
    calls = [
        f"{path.name}:{n}"
        for path in sorted(study.rglob("*.py"))
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if re.search(r"\bprepare_run_dir\(", line) and not line.lstrip().startswith("def ")
    ]
    source = (study / "runs.py").read_text(encoding="utf-8")
    body = source.split("def open_run_folder(", 1)[1].split("\ndef ", 1)[0]
    assert len(calls) == body.count("prepare_run_dir(") == 2, calls
