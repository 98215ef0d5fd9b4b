"""Aggregation functions: how a node combines its weighted inputs.

Each takes an array of shape ``(..., k)`` and reduces the last axis, so the same function
serves a single network (``k`` inputs of one node) and a batch of networks. An empty input
(``k == 0``) aggregates to 0, as in neat-python.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def _reduce(fn, values, empty: float = 0.0):
    values = np.asarray(values, dtype=float)
    if values.shape[-1] == 0:
        return np.full(values.shape[:-1], empty) if values.ndim > 1 else empty
    return fn(values, axis=-1)


def sum_(values):
    return _reduce(np.sum, values)


def product(values):
    return _reduce(np.prod, values, empty=1.0)


def max_(values):
    return _reduce(np.max, values)


def min_(values):
    return _reduce(np.min, values)


def maxabs(values):
    """The input with the largest magnitude, sign kept."""
    values = np.asarray(values, dtype=float)
    if values.shape[-1] == 0:
        return _reduce(np.max, values)
    idx = np.argmax(np.abs(values), axis=-1)
    return np.take_along_axis(values, np.expand_dims(idx, -1), axis=-1)[..., 0]


def median(values):
    return _reduce(np.median, values)


def mean(values):
    return _reduce(np.mean, values)


AGGREGATIONS: dict[str, Callable] = {
    "sum": sum_,
    "product": product,
    "max": max_,
    "min": min_,
    "maxabs": maxabs,
    "median": median,
    "mean": mean,
}


def get_aggregation(name: str) -> Callable:
    """Look up an aggregation by name; unknown names raise ``KeyError`` listing the known ones."""
    try:
        return AGGREGATIONS[name]
    except KeyError:
        raise KeyError(
            f"unknown aggregation {name!r}; known: {', '.join(sorted(AGGREGATIONS))}"
        ) from None
