"""History: block means (the study's training figure), summaries, CSV/JSON files and plots."""

import csv
import json

import numpy as np
import pytest

from qlearn import History, QLearnError, plots
from qlearn.history import EpisodeRecord


def history_of(returns, infos=None):
    h = History(meta={"mode": "train"})
    for k, r in enumerate(returns):
        info = infos[k] if infos else {}
        h.append(EpisodeRecord(k, r, k + 1, k % 2 == 0, k % 2 == 1, 0.5, 0.8, info))
    return h


def test_window_means_are_means_of_consecutive_blocks():
    ends, means = history_of([1, 2, 3, 4, 5, 6, 7]).window_means(3)
    assert ends.tolist() == [3, 6, 7]
    assert means.tolist() == [2.0, 5.0, 7.0]
    ends, means = history_of(list(range(200))).window_means(100)
    assert ends.tolist() == [100, 200] and means.tolist() == [49.5, 149.5]
    with pytest.raises(QLearnError):
        history_of([1]).window_means(0)


def test_summary():
    s = history_of([1.0, 3.0]).summary()
    assert s == {
        "episodes": 2,
        "mean_return": 2.0,
        "std_return": 1.0,
        "min_return": 1.0,
        "max_return": 3.0,
        "mean_length": 1.5,
    }


def test_csv_has_one_row_per_episode_with_scalar_info_fields(tmp_path):
    infos = [{"laps": np.int64(2), "pos": np.array([1.0, 2.0])}, {"laps": 3, "crashed": True}]
    path = history_of([1.5, -2.0], infos).to_csv(tmp_path / "h.csv")
    rows = list(csv.DictReader(path.open()))
    assert [r["returns"] for r in rows] == ["1.5", "-2.0"]
    assert [r["laps"] for r in rows] == ["2", "3"]
    assert rows[1]["crashed"] == "True" and rows[0]["crashed"] == ""
    assert "pos" not in rows[0]  # arrays go to JSON only
    assert list(rows[0])[:7] == [
        "episode", "returns", "lengths", "terminated", "truncated", "epsilons", "alphas",
    ]  # fmt: skip


def test_json_round_trip_keeps_columns_infos_and_meta(tmp_path):
    infos = [{"laps": np.int64(2), "pos": np.array([1.0, 2.0])}, {"laps": 3, "x": float("nan")}]
    h = history_of([1.5, -2.0], infos)
    h.to_json(tmp_path / "h.json")
    back = History.from_json(tmp_path / "h.json")
    assert back.returns == [1.5, -2.0] and back.lengths == [1, 2]
    assert back.terminated == [True, False] and back.meta == {"mode": "train"}
    assert back.infos == [{"laps": 2, "pos": [1.0, 2.0]}, {"laps": 3, "x": None}]
    json.loads((tmp_path / "h.json").read_text())  # strict JSON: NaN was written as null


def test_from_json_rejects_broken_files(tmp_path):
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(QLearnError, match="bad.json: not a History"):
        History.from_json(tmp_path / "bad.json")
    h = history_of([1.0, 2.0])
    h.to_json(tmp_path / "h.json")
    data = json.loads((tmp_path / "h.json").read_text())
    data["lengths"] = [1]
    (tmp_path / "h.json").write_text(json.dumps(data))
    with pytest.raises(QLearnError, match="different lengths"):
        History.from_json(tmp_path / "h.json")


@pytest.mark.slow
def test_plots_write_png_files(tmp_path):
    h = history_of(list(np.sin(np.arange(250) / 20)))
    drawn = (
        plots.plot_training(h, tmp_path / "train.png"),
        plots.plot_inference(h, tmp_path / "i.png"),
    )
    for path in drawn:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size > 5000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["i.png", "train.png"]


def test_to_row_is_the_record_flat_with_the_info_fields_asked_for():
    record = EpisodeRecord(4, -1.5, 9, False, True, 0.25, 0.5, {"laps": 1, "pos": [1.0, 2.0]})
    assert record.to_row(("laps", "crashed")) == {
        "episode": 4, "return": -1.5, "length": 9, "terminated": False, "truncated": True,
        "epsilon": 0.25, "alpha": 0.5, "laps": 1, "crashed": None,
    }  # fmt: skip
    assert list(record.to_row())[7:] == ["laps"]  # every scalar info field, none else


def test_records_and_from_rows_give_back_the_episodes_that_were_appended():
    infos = [{"laps": k, "crashed": k == 2, "pos": [k, k]} for k in range(3)]
    h = history_of([1.5, -2.0, 0.25], infos)
    rows = [record.to_row(("laps", "crashed")) for record in h.records()]
    back = History.from_rows(rows, ("laps", "crashed"))
    assert list(back.records()) == [
        EpisodeRecord(k, h.returns[k], k + 1, k % 2 == 0, k % 2 == 1, 0.5, 0.8,
                      {"laps": k, "crashed": k == 2})
        for k in range(3)
    ]  # fmt: skip
    assert h.record(-1).episode == 2
    with pytest.raises(IndexError):
        h.record(3)


def test_from_rows_of_a_later_part_of_a_run_keeps_its_episode_numbers():
    rows = [EpisodeRecord(k, 1.0, 2, True, False, 0.1, 0.2).to_row(()) for k in (7, 8)]
    back = History.from_rows(rows)
    assert back.first_episode == 7 and [r.episode for r in back.records()] == [7, 8]
    assert [row["episode"] for row in back.rows()] == [7, 8]


def test_from_rows_names_the_row_that_lacks_a_field_or_breaks_the_sequence():
    rows = [EpisodeRecord(k, 1.0, 2, True, False, 0.1, 0.2).to_row(("laps",)) for k in range(3)]
    lapless = {k: v for k, v in rows[1].items() if k != "laps"}
    with pytest.raises(QLearnError, match="row 1: no field 'laps'"):
        History.from_rows([rows[0], lapless], ("laps",))
    with pytest.raises(QLearnError, match="row 1: episode 2 does not follow"):
        History.from_rows([rows[0], rows[2]], ("laps",))


def test_append_refuses_an_episode_out_of_sequence():
    h = history_of([1.0, 2.0])
    with pytest.raises(QLearnError, match="episode 3 does not follow this History"):
        h.append(EpisodeRecord(3, 0.0, 1, True, False, None, None))


def test_json_round_trip_keeps_the_first_episode(tmp_path):
    h = History.from_rows([EpisodeRecord(5, 1.0, 2, True, False, 0.1, 0.2).to_row(())])
    back = History.from_json(h.to_json(tmp_path / "h.json"))
    assert back.first_episode == 5 and back.record(0).episode == 5


def test_extend_adds_the_next_episodes_as_append_does_and_refuses_a_gap_whole():
    def rec(e):
        return EpisodeRecord(e, float(e), e + 1, e % 2 == 0, False, 0.5, 0.1, {"laps": e})

    one_by_one, at_once = History(first_episode=5), History(first_episode=5)
    for e in range(5, 9):
        one_by_one.append(rec(e))
    at_once.extend([rec(e) for e in range(5, 9)])
    assert list(at_once.records()) == list(one_by_one.records())
    with pytest.raises(QLearnError, match="episode 11 does not follow .* next episode is 10"):
        at_once.extend([rec(9), rec(11)])
    assert len(at_once) == 4  # nothing of the refused batch was added
