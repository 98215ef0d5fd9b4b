"""The Q-learner's state: ``QConfig.discretizer()`` applied to the car's five radar readings."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from qlearn import QConfig

# the simulator's radar lengths are whole pixels (a uint16 table), so its readings are integers
radar_reading = st.one_of(st.sampled_from([0, 19, 20, 21, 199, 200, 219, 220, 221, 300]),
                          st.integers(0, 300))  # fmt: skip


@settings(max_examples=150, deadline=None)
@given(st.lists(radar_reading, min_size=5, max_size=5), st.sampled_from([np.float32, np.float64]))
def test_study_state_of_radar_readings_is_int_d_over_20_capped_at_10(readings, dtype):
    """The Q copies' ``min(int(d / 20), 10)``, for every reading the simulator can give."""
    obs = np.array(readings, dtype=dtype)
    assert QConfig().discretizer()(obs) == tuple(min(d // 20, 10) for d in readings)


@pytest.mark.parametrize(
    ("reading", "bucket"),
    [(0.0, 0), (19.99, 0), (20.0, 1), (199.99, 9), (200.0, 10), (219.99, 10), (220.0, 10),
     (300.0, 10)],
)  # fmt: skip
def test_study_buckets_are_int_d_over_20_capped_at_10(reading, bucket):
    """The Q copies' ``min(int(d / 20), 10)``, computed by hand."""
    obs = np.full(5, reading, dtype=np.float32)
    assert QConfig().discretizer()(obs) == (bucket,) * 5


@settings(max_examples=150, deadline=None, derandomize=True)
@given(
    low=st.integers(0, 50).map(float),
    span=st.floats(10.0, 300.0, allow_nan=False),
    buckets=st.integers(2, 15),
    data=st.data(),
)
def test_any_config_state_agrees_with_the_batch_transform(low, span, buckets, data):
    """The per-step path (plain Python) and the batch path (numpy floor) give one state."""
    discretizer = QConfig(radar_low=low, radar_high=low + span, buckets=buckets).discretizer()
    edges = [low + k * span / buckets for k in range(buckets + 1)]
    value = st.one_of(st.sampled_from(edges), st.floats(0.0, 400.0, allow_nan=False))
    obs = np.array(data.draw(st.lists(value, min_size=5, max_size=5)))
    assert discretizer(obs) == tuple(discretizer.transform(obs[None, :])[0].tolist())


def test_reading_on_an_edge_of_an_inexact_width():
    """0..10 px in 6 buckets: 5 px is exactly 3 widths, the first reading of bucket 3."""
    cfg = QConfig(radar_low=0.0, radar_high=10.0, buckets=6)
    obs = np.full(5, 5.0)
    assert cfg.discretizer()(obs) == (3,) * 5


def test_nan_reading_is_a_named_value_error():
    with pytest.raises(ValueError, match="NaN"):
        QConfig().discretizer()(np.array([1.0, np.nan, 3.0, 4.0, 5.0]))
