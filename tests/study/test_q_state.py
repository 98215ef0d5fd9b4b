"""The Q-learner's state: ``study.q_state.RadarState().discretizer()`` applied to the car's five
radar readings, and run folders written while those fields were ``QConfig``'s."""

import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from qlearn import QConfig, QLearner
from qlearn.config import FORMER_STATE_KEYS
from sim.actions import STUDY_ACTIONS
from study.agents import load_agent
from study.q_run import check_belongs, resumed_qconfig
from study.q_state import (
    STATE_FIELDS,
    STUDY_STATE,
    RadarState,
    RadarStateError,
    recorded_state,
    split_settings,
)
from study.runs import RunFolderError

OLD_RUN = Path(__file__).parent / "data" / "qlearn-run-before-radar-state"
"""A ``study qlearn --preset quick --episodes 3`` folder written while the radar fields were
QConfig's (its README says by which commit)."""
NAMES = [a.name for a in STUDY_ACTIONS]

# the simulator's radar lengths are whole pixels (a uint16 table), so its readings are integers
radar_reading = st.one_of(st.sampled_from([0, 19, 20, 21, 199, 200, 219, 220, 221, 300]),
                          st.integers(0, 300))  # fmt: skip


@settings(max_examples=150, deadline=None)
@given(st.lists(radar_reading, min_size=5, max_size=5), st.sampled_from([np.float32, np.float64]))
@pytest.mark.slow
def test_study_state_of_radar_readings_is_int_d_over_20_capped_at_10(readings, dtype):
    """The Q copies' ``min(int(d / 20), 10)``, for every reading the simulator can give."""
    obs = np.array(readings, dtype=dtype)
    assert STUDY_STATE.discretizer()(obs) == tuple(min(d // 20, 10) for d in readings)


@pytest.mark.parametrize(
    ("reading", "bucket"),
    [(0.0, 0), (19.99, 0), (20.0, 1), (199.99, 9), (200.0, 10), (219.99, 10), (220.0, 10),
     (300.0, 10)],
)  # fmt: skip
def test_study_buckets_are_int_d_over_20_capped_at_10(reading, bucket):
    """The Q copies' ``min(int(d / 20), 10)``, computed by hand."""
    obs = np.full(5, reading, dtype=np.float32)
    assert STUDY_STATE.discretizer()(obs) == (bucket,) * 5


@settings(max_examples=150, deadline=None, derandomize=True)
@given(
    low=st.integers(0, 50).map(float),
    span=st.floats(10.0, 300.0, allow_nan=False),
    buckets=st.integers(2, 15),
    data=st.data(),
)
@pytest.mark.slow
def test_any_config_state_agrees_with_the_batch_transform(low, span, buckets, data):
    """The per-step path (plain Python) and the batch path (numpy floor) give one state."""
    discretizer = RadarState(radar_low=low, radar_high=low + span, buckets=buckets).discretizer()
    edges = [low + k * span / buckets for k in range(buckets + 1)]
    value = st.one_of(st.sampled_from(edges), st.floats(0.0, 400.0, allow_nan=False))
    obs = np.array(data.draw(st.lists(value, min_size=5, max_size=5)))
    assert discretizer(obs) == tuple(discretizer.transform(obs[None, :])[0].tolist())


def test_reading_on_an_edge_of_an_inexact_width():
    """0..10 px in 6 buckets: 5 px is exactly 3 widths, the first reading of bucket 3."""
    state = RadarState(radar_low=0.0, radar_high=10.0, buckets=6)
    obs = np.full(5, 5.0)
    assert state.discretizer()(obs) == (3,) * 5


def test_nan_reading_is_a_named_value_error():
    with pytest.raises(ValueError, match="NaN"):
        STUDY_STATE.discretizer()(np.array([1.0, np.nan, 3.0, 4.0, 5.0]))


def test_the_study_state_is_five_radars_of_eleven_buckets():
    assert STUDY_STATE == RadarState() and STUDY_STATE.state_shape == (11,) * 5
    assert RadarState.from_dict(STUDY_STATE.to_dict()) == STUDY_STATE


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"buckets": 0}, "RadarState.buckets must be >= 1"),
        ({"n_radars": 2.0}, "RadarState.n_radars must be int"),
        ({"radar_high": 0.0}, "radar_high must be greater than radar_low"),
        ({"radar_hi": 9.0}, r"unknown key\(s\) \['radar_hi'\].*radar_high"),
    ],
)
def test_a_bad_radar_state_is_named(data, message):
    with pytest.raises(RadarStateError, match=rf"table\.npz: .*{message}"):
        RadarState.from_dict(data, "table.npz")


def test_old_settings_split_into_the_qconfig_and_the_radar_state():
    old = {**QConfig(seed=4).to_dict(), "n_radars": 5, "buckets": 6, "radar_low": 0.0,
           "radar_high": 60.0}  # fmt: skip
    rest, state = split_settings(old)
    assert QConfig.from_dict(rest) == QConfig(seed=4) == QConfig.from_dict(old)
    assert state == RadarState(buckets=6, radar_high=60.0)
    assert split_settings(QConfig().to_dict()) == (QConfig().to_dict(), None)


def test_a_table_records_its_state_in_either_form():
    assert recorded_state({"radar_state": {"buckets": 7}}) == RadarState(buckets=7)
    old = {"qconfig": {**QConfig().to_dict(), "buckets": 9, "n_radars": 5}}
    assert recorded_state(old) == RadarState(buckets=9)
    assert recorded_state({"qconfig": QConfig().to_dict()}) == STUDY_STATE
    assert recorded_state(None) == STUDY_STATE


def test_the_study_reads_every_key_qconfig_now_skips():
    """``QConfig.from_dict`` skips the former radar keys because the study reads them."""
    assert set(FORMER_STATE_KEYS) == set(STATE_FIELDS)


def _old_copy(tmp_path) -> Path:
    folder = tmp_path / "old"
    shutil.copytree(OLD_RUN, folder)
    return folder


def test_the_old_folder_holds_the_radar_keys_in_its_qconfig():
    """The premise of the tests below: the fixture is of the old format."""
    import json

    saved = json.loads((OLD_RUN / "qconfig.json").read_text())
    assert {"n_radars", "buckets", "radar_low", "radar_high"} <= set(saved)
    meta = QLearner.load(OLD_RUN / "qtable.npz").metadata
    assert "radar_state" not in meta and "buckets" in meta["qconfig"]


def test_an_old_table_plays(recwarn):
    agent = load_agent(OLD_RUN)
    assert not [w for w in recwarn if issubclass(w.category, DeprecationWarning)]
    learner = QLearner.load(OLD_RUN / "qtable.npz")
    obs = np.array([[0, 25, 60, 199, 300], [219, 20, 19, 40, 100]], dtype=np.float32)
    expected = [int(np.argmax(learner.q[learner.discretizer(o)])) for o in obs]
    assert agent.act_batch(obs).tolist() == expected


@pytest.mark.slow
def test_an_old_run_folder_resumes(tmp_path, recwarn, run_cli):
    folder = _old_copy(tmp_path)
    assert run_cli(["qlearn", "--episodes", "5", "--resume", folder]) == 0
    assert QLearner.load(folder / "qtable.npz").episodes_trained == 5
    cfg = resumed_qconfig(folder / "qconfig.json")  # rewritten in the new form
    assert cfg.train_episodes == 5 and "buckets" not in cfg.to_dict()
    assert not [w for w in recwarn if issubclass(w.category, DeprecationWarning)]


@pytest.mark.slow
def test_resuming_an_old_table_with_another_discretisation_is_refused(
    tmp_path, capsys, folder_state, run_cli
):
    """The old recorded qconfig's radar fields are checked: a foreign discretisation is
    refused naming the field, and nothing is written."""
    folder = _old_copy(tmp_path)
    table = QLearner.load(folder / "qtable.npz")
    table.metadata["qconfig"]["radar_high"] = 200.0  # 11 buckets of 200/11 px: not ours
    table.save(folder / "qtable.npz")
    before = folder_state(folder)
    assert run_cli(["qlearn", "--episodes", "5", "--resume", folder]) == 2
    err = capsys.readouterr().err
    assert "radar_high is 200.0" in err and str(folder / "qtable.npz") in err, err
    assert folder_state(folder) == before


@pytest.mark.parametrize(
    ("ours", "named"),
    [(RadarState(buckets=10), "state_shape"), (RadarState(radar_low=5.0), "radar_low"),
     (RadarState(radar_high=110.0), "radar_high")],
)  # fmt: skip
def test_a_new_table_of_another_state_is_refused_naming_the_field(ours, named):
    cfg = QConfig.quick()
    agent = cfg.make_learner(len(NAMES), NAMES, discretizer=ours.discretizer())
    agent.metadata["radar_state"] = ours.to_dict()
    check_belongs(agent, cfg, Path("own.npz"), ours)  # its own run: accepted
    with pytest.raises(RunFolderError, match=rf"own\.npz: not a table of this run: its {named} is"):
        check_belongs(agent, cfg, Path("own.npz"))  # the study's state: refused
