"""Discretizer: bucket edges, clipping, the study's int(d / 20) reading, and bad input."""

import math

import numpy as np
import pytest

from qlearn import Discretizer, ObservationError


def test_edges_are_equally_spaced_and_inspectable():
    d = Discretizer(0.0, 10.0, 5)
    assert d.shape == (5,)
    np.testing.assert_allclose(d.edges[0], [0, 2, 4, 6, 8, 10])


def test_values_map_to_their_bucket_with_left_closed_intervals():
    d = Discretizer(0.0, 10.0, 5)
    cases = {0.0: 0, 1.999: 0, 2.0: 1, 5.0: 2, 7.99: 3, 8.0: 4, 10.0: 4}
    for x, bucket in cases.items():
        assert d([x]) == (bucket,), x


def test_out_of_range_values_are_clipped_including_infinities():
    d = Discretizer(0.0, 10.0, 5)
    for x, bucket in [(-0.5, 0), (-1e9, 0), (-math.inf, 0), (12.0, 4), (math.inf, 4)]:
        assert d([x]) == (bucket,), x


def test_study_reading_matches_int_d_over_20_clipped_to_10():
    d = Discretizer(low=0, high=220, buckets=11, dims=5)
    rng = np.random.default_rng(0)
    readings = rng.uniform(0, 300, size=(500, 5))
    readings[:5] = [[0, 20, 199.9, 200, 300]] * 5
    for x in readings:
        expected = tuple(min(int(v / 20), 10) for v in x)
        assert d(x) == expected
    np.testing.assert_array_equal(
        d.transform(readings), np.minimum((readings / 20).astype(int), 10)
    )


def test_per_dimension_bounds_and_bucket_counts():
    d = Discretizer([0, -1], [1, 1], [2, 4])
    assert d.shape == (2, 4)
    assert d([0.6, -0.6]) == (1, 0)
    assert d([0.4, 0.9]) == (0, 3)
    assert d((0.4, 0.0)) == (0, 2)


def test_call_and_transform_agree():
    d = Discretizer([0, -1, 5], [1, 1, 6], [3, 4, 7])
    xs = np.random.default_rng(1).uniform(-2, 7, size=(200, 3))
    batch = d.transform(xs)
    assert [tuple(row) for row in batch.tolist()] == [d(x) for x in xs]


def test_nan_and_wrong_length_are_named_errors():
    d = Discretizer(0, 1, 3, dims=2)
    with pytest.raises(ObservationError, match="NaN"):
        d([0.5, float("nan")])
    with pytest.raises(ObservationError, match="3 values.*expects 2"):
        d([0.1, 0.2, 0.3])
    with pytest.raises(ObservationError, match="not a sequence"):
        d(0.5)
    with pytest.raises(ObservationError, match="row 1 holds NaN"):
        d.transform(np.array([[0.1, 0.2], [np.nan, 0.0]]))


def test_bad_construction_is_rejected():
    with pytest.raises(ObservationError, match="low < high"):
        Discretizer(1.0, 1.0, 3)
    with pytest.raises(ObservationError, match="buckets must be >= 1"):
        Discretizer(0.0, 1.0, 0)
    with pytest.raises(ObservationError, match="disagree"):
        Discretizer([0, 0], [1, 1, 1], 3)
    with pytest.raises(ObservationError, match="integers"):
        Discretizer(0, 1, 2.5)
