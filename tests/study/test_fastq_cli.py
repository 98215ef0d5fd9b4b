"""``study qlearn --seeds N`` and ``train_q_batch``: one run folder per seed, each the folder a
single ``study qlearn --seed k`` writes, and interrupted batches that resume bit for bit."""

import json

import numpy as np
import pytest

import study.fastq.runs
from qlearn import QLearner
from sim import load_track
from study.fastq.runs import train_q_batch
from study.presets import preset_qconfig
from study.q_run import PARTIAL_ROWS
from tests.study.budgets import Q_RUN_ARGS

SAME_BYTES = ("train.csv", "test.csv", "qconfig.json", "train_reward.png", "test_reward.png")
WALL_TIMES = ("train_seconds", "first_lap_seconds")


@pytest.fixture(scope="module")
def two_seed_batch(tmp_path_factory, run_cli):
    """``study qlearn --seeds 2 --seed 2`` with the budget of the ``q_run`` fixture (seed 3),
    figures included (they are compared too)."""
    out = tmp_path_factory.mktemp("batch") / "run"
    assert run_cli(["qlearn", *Q_RUN_ARGS, "--seed", "2", "--seeds", "2", "--out", out]) == 0
    return out


def without(row: dict, keys) -> dict:
    return {k: v for k, v in row.items() if k not in keys}


@pytest.fixture(scope="session")
def assert_same_run_folder(read_json):
    """``assert_same_run_folder(a, b)``: two run folders with the same results (wall times and
    run.json aside)."""

    def check(a, b) -> None:
        names = {p.name for p in a.iterdir()} - {"run.json"}
        assert names == {p.name for p in b.iterdir()} - {"run.json"}
        for name in SAME_BYTES:
            assert (a / name).read_bytes() == (b / name).read_bytes(), name
        rows_a, rows_b = read_json(a / "train.json"), read_json(b / "train.json")
        assert [without(r, {"seconds"}) for r in rows_a] == [
            without(r, {"seconds"}) for r in rows_b
        ]
        summary_a, summary_b = read_json(a / "summary.json"), read_json(b / "summary.json")
        assert without(summary_a, WALL_TIMES) == without(summary_b, WALL_TIMES)
        qa, qb = QLearner.load(a / "qtable.npz"), QLearner.load(b / "qtable.npz")
        assert np.array_equal(qa.q, qb.q)
        assert qa.header() == qb.header()

    return check


@pytest.mark.slow
def test_each_seed_gets_a_complete_run_folder(two_seed_batch, read_json):
    assert sorted(p.name for p in two_seed_batch.iterdir()) == ["run.json", "s2", "s3"]
    for seed in (2, 3):
        info = read_json(two_seed_batch / f"s{seed}" / "run.json")
        assert (info["command"], info["args"]["seed"], info["args"]["seeds"]) == (
            "qlearn",
            seed,
            None,
        )
    assert read_json(two_seed_batch / "run.json")["args"]["seeds"] == 2


@pytest.mark.slow
def test_a_seed_folder_equals_the_single_run_of_that_seed(
    two_seed_batch, q_run, assert_same_run_folder
):
    assert_same_run_folder(two_seed_batch / "s3", q_run)


@pytest.mark.slow
def test_the_seeds_train_differently(two_seed_batch, read_csv):
    s2, s3 = (read_csv(two_seed_batch / s / "train.csv") for s in ("s2", "s3"))
    assert s2 != s3


@pytest.mark.slow
def test_a_seed_folder_resumes_alone_with_the_reference_loop(
    two_seed_batch, tmp_path, read_csv, run_cli
):
    import shutil

    folder = tmp_path / "s3"
    shutil.copytree(two_seed_batch / "s3", folder)
    assert run_cli(["qlearn", "--resume", folder, "--episodes", "35"]) == 0
    rows = read_csv(folder / "train.csv")
    assert [int(r["episode"]) for r in rows] == list(range(35))
    assert rows[:30] == read_csv(two_seed_batch / "s3" / "train.csv")


@pytest.mark.slow
def test_resuming_a_finished_batch_trains_nothing(two_seed_batch, tmp_path, run_cli):
    import shutil

    copy = tmp_path / "batch"
    shutil.copytree(two_seed_batch, copy)
    before = (copy / "s2" / "train.csv").read_bytes()
    assert run_cli(["qlearn", "--resume", copy]) == 0
    assert (copy / "s2" / "train.csv").read_bytes() == before
    assert QLearner.load(copy / "s2" / "qtable.npz").episodes_trained == 30


@pytest.mark.slow
def test_seeds_on_a_single_run_folder_is_refused(q_run, capsys, run_cli):
    assert run_cli(["qlearn", "--resume", q_run, "--seeds", "2"]) == 2
    assert "without --seeds" in capsys.readouterr().err


# --- interrupted batches -----------------------------------------------------------------------


def batch_args(tmp_path, name):
    seeds = [2, 3]
    cfgs = [
        preset_qconfig("quick", train_episodes=30, test_episodes=2, max_steps=200, seed=s)
        for s in seeds
    ]
    outs = [tmp_path / name / f"s{s}" for s in seeds]
    for out in outs:
        out.mkdir(parents=True)
    return load_track("map1_loop"), outs, cfgs, seeds


def interrupt_after(monkeypatch, units: int) -> None:
    """Ctrl-C (KeyboardInterrupt) in the batch's callback after ``units`` units of work."""
    original, calls = study.fastq.runs.BatchLog.__call__, []

    def call(self, k, records, agent):
        original(self, k, records, agent)
        calls.append(k)
        if len(calls) >= units:
            raise KeyboardInterrupt

    monkeypatch.setattr(study.fastq.runs.BatchLog, "__call__", call)


@pytest.mark.slow
def test_ctrl_c_keeps_every_run_consistent_and_resume_ends_like_a_straight_run(
    two_seed_batch, tmp_path, monkeypatch, read_json, assert_same_run_folder
):
    track, outs, cfgs, seeds = batch_args(tmp_path, "cut")
    interrupt_after(monkeypatch, 3)
    with pytest.raises(KeyboardInterrupt):
        train_q_batch(track, outs, cfgs, reward="progress", save_every=5, progress=False)
    monkeypatch.undo()
    trained = [QLearner.load(out / "qtable.npz").episodes_trained for out in outs]
    assert max(trained) <= 20  # 3 units done and one more running at most, for either seed
    for out, n in zip(outs, trained):
        assert len(read_json(out / "train.json")) == n
        assert not (out / PARTIAL_ROWS).exists()
    train_q_batch(track, outs, cfgs, reward="progress", resume=True, progress=False)
    for out, seed in zip(outs, seeds):
        assert_same_run_folder(out, two_seed_batch / f"s{seed}")


@pytest.mark.slow
def test_a_killed_batch_resumes_from_its_periodic_saves(
    two_seed_batch, tmp_path, monkeypatch, assert_same_run_folder
):
    track, outs, cfgs, seeds = batch_args(tmp_path, "killed")
    interrupt_after(monkeypatch, 3)
    monkeypatch.setattr(study.fastq.runs, "save_training", lambda *a: None)  # no final save
    with pytest.raises(KeyboardInterrupt):
        train_q_batch(
            track, outs, cfgs, reward="progress", save_every=10, save_seconds=0,
            progress=False,
        )  # fmt: skip
    monkeypatch.undo()
    saved = [out for out in outs if (out / "qtable.npz").is_file()]
    assert saved  # a unit ended with a periodic save
    for out in saved:
        rows = [json.loads(line) for line in (out / PARTIAL_ROWS).read_text().splitlines()]
        assert len(rows) == QLearner.load(out / "qtable.npz").episodes_trained
        assert not (out / "train.json").exists()
    train_q_batch(track, outs, cfgs, reward="progress", resume=True, progress=False)
    for out, seed in zip(outs, seeds):
        assert_same_run_folder(out, two_seed_batch / f"s{seed}")
        assert not (out / PARTIAL_ROWS).exists()


def test_outs_and_cfgs_must_pair_up(tmp_path):
    track, outs, cfgs, _ = batch_args(tmp_path, "bad")
    with pytest.raises(ValueError, match="2 outs and 1 cfgs"):
        train_q_batch(track, outs, cfgs[:1])


@pytest.mark.parametrize(
    ("json_rows", "partial_rows", "kept"),
    [(5, None, 4), (2, 4, 4), (6, 4, 4), (0, 3, 3), (1, 2, 2)],
)
def test_a_resume_takes_its_rows_from_whichever_log_holds_them(
    tmp_path, json_rows, partial_rows, kept
):
    """A stop between writing the log and the table leaves the two logs of different lengths:
    the table's episode count (4 here) says how many rows count."""
    from study.q_run import _read_rows

    rows = [{"episode": e, "length": 10 + e} for e in range(8)]
    if json_rows:
        (tmp_path / "train.json").write_text(json.dumps(rows[:json_rows]))
    if partial_rows is not None:
        lines = "".join(json.dumps(r) + "\n" for r in rows[:partial_rows])
        (tmp_path / PARTIAL_ROWS).write_text(lines + '{"episode": 9, "len')  # a cut line
    assert _read_rows(tmp_path, 4) == rows[:kept]


def test_a_seed_folder_in_use_stops_the_batch_from_resuming(
    two_seed_batch, tmp_path, capsys, run_cli, hold_lock
):
    """Each ``s<seed>/`` is locked by the batch that trains it: while another process holds
    one (say, ``study qlearn --resume <out>/s3`` running alone), the batch refuses to resume,
    naming that folder's lock, and writes nothing."""
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(two_seed_batch, copy)
    holder = hold_lock(copy / "s3")
    before = {p: p.read_bytes() for p in copy.rglob("*") if p.is_file() and "lock" not in p.name}
    assert run_cli(["qlearn", "--resume", copy]) == 2
    err = capsys.readouterr().err
    assert str(copy / "s3" / "run.lock") in err and f"process {holder.pid}" in err
    assert {p: p.read_bytes() for p in before} == before
