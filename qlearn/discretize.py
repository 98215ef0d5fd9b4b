"""Discretizer: continuous vectors to tuples of bucket indices (the Q-table's state).

Dimension ``j`` with ``n_j`` buckets over ``[low_j, high_j]`` has the ``n_j + 1`` equally spaced
edges ``low_j + k * (high_j - low_j) / n_j`` for ``k = 0..n_j``. A value ``x`` falls in bucket
``k`` when ``edge_k <= x < edge_{k+1}``; values below ``low_j`` go to bucket 0 and values at or
above the last inner edge (including ``high_j`` and beyond, and +inf) go to bucket ``n_j - 1``.

The study's state is 11 levels for each of 5 radars. The pygame Q-learning copies the study
descends from compute ``min(int(d / 20), 10)`` for a radar distance ``d`` in pixels; that is
``Discretizer(low=0, high=220, buckets=11)`` (width 20, everything from 200 px on in the last
bucket), exactly for the whole-pixel readings the simulator gives. The Discretizer multiplies
by ``buckets / (high - low)`` rather than dividing by the width, so a fractional reading one
rounding step below a multiple of 20 (e.g. 59.99999999999999) can land one bucket higher than
``int(d / 20)`` puts it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from qlearn.errors import ObservationError


class Discretizer:
    """Maps a vector of ``len(shape)`` floats to a tuple of bucket indices.

    Args:
        low: Lower bound of every dimension (a scalar applies to all dimensions).
        high: Upper bound of every dimension; must be greater than ``low``.
        buckets: Number of buckets per dimension (a scalar applies to all dimensions).
        dims: Number of dimensions when ``low``, ``high`` and ``buckets`` are all scalars.

    Raises:
        ObservationError: Bounds not finite, ``high <= low``, a bucket count below 1, or
            lengths that disagree.

    Implements: the study, Q-Learning "States" (each radar reading bucketed into 11 levels).
    """

    def __init__(
        self,
        low: float | Sequence[float],
        high: float | Sequence[float],
        buckets: int | Sequence[int],
        dims: int | None = None,
    ) -> None:
        low_a, high_a, buckets_a = _broadcast(low, high, buckets, dims)
        for j, (lo, hi, n) in enumerate(zip(low_a, high_a, buckets_a, strict=True)):
            if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
                raise ObservationError(
                    f"Discretizer dimension {j}: need finite low < high, got [{lo}, {hi}]"
                )
            if n < 1:
                raise ObservationError(f"Discretizer dimension {j}: buckets must be >= 1, got {n}")
        self.low: tuple[float, ...] = tuple(low_a)
        self.high: tuple[float, ...] = tuple(high_a)
        self.shape: tuple[int, ...] = tuple(buckets_a)
        bounds = zip(self.low, self.high, self.shape, strict=True)
        self.scale: tuple[float, ...] = tuple(n / (hi - lo) for lo, hi, n in bounds)
        """Buckets per unit of each dimension: ``n_j / (high_j - low_j)``."""
        self._plan = tuple(zip(self.low, self.scale, (n - 1 for n in self.shape), strict=True))
        # the same numbers as arrays, for ``transform`` (built once: it runs at every step)
        self._low_array, self._scale_array = np.array(self.low), np.array(self.scale)
        self._top_array = np.array(self.shape) - 1

    @property
    def edges(self) -> tuple[np.ndarray, ...]:
        """The ``n_j + 1`` bucket edges of each dimension ``j`` (inspectable, not used inside)."""
        bounds = zip(self.low, self.high, self.shape, strict=True)
        return tuple(np.linspace(lo, hi, n + 1) for lo, hi, n in bounds)

    def __call__(self, x: Sequence[float] | np.ndarray) -> tuple[int, ...]:
        """Bucket indices of one vector ``x``; out-of-range values are clipped.

        Raises:
            ObservationError: ``x`` has the wrong length, or holds NaN or a non-number.
        """
        values = x.tolist() if isinstance(x, np.ndarray) else x
        out = []
        try:
            for v, (lo, scale, top) in zip(values, self._plan, strict=True):
                z = (v - lo) * scale
                # z < 1 also catches -inf and values just below low (int() truncates toward 0)
                out.append(0 if z < 1.0 else top if z >= top else int(z))
        except ValueError as exc:  # int(NaN) or a length mismatch (zip strict)
            raise ObservationError(self._why(values)) from exc
        except TypeError as exc:
            raise ObservationError(
                f"observation {x!r} is not a sequence of {len(self._plan)} numbers"
            ) from exc
        return tuple(out)

    def _why(self, values: Sequence[float]) -> str:
        n = len(self._plan)
        if len(values) != n:
            return f"observation has {len(values)} values, the Discretizer expects {n}"
        return f"observation {list(values)} holds NaN; a state needs finite readings"

    def transform(self, xs: np.ndarray) -> np.ndarray:
        """Bucket indices of a batch ``xs`` of shape (N, dims), as an int array (N, dims).

        Raises:
            ObservationError: Wrong shape, or any NaN in ``xs``.
        """
        xs = np.asarray(xs, dtype=float)
        if xs.ndim != 2 or xs.shape[1] != len(self.shape):
            raise ObservationError(
                f"batch has shape {xs.shape}, the Discretizer expects (N, {len(self.shape)})"
            )
        if np.isnan(xs).any():
            row = int(np.argwhere(np.isnan(xs))[0, 0])
            raise ObservationError(f"batch row {row} holds NaN")
        idx = np.floor((np.clip(xs, -1e300, 1e300) - self._low_array) * self._scale_array)
        return np.clip(idx, 0, self._top_array).astype(np.int64)

    def to_dict(self) -> dict:
        """The parameters as plain JSON-ready lists (saved next to a Q-table)."""
        return {"low": list(self.low), "high": list(self.high), "buckets": list(self.shape)}

    def __repr__(self) -> str:
        return f"Discretizer(low={self.low}, high={self.high}, buckets={self.shape})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Discretizer) and self.to_dict() == other.to_dict()


def _broadcast(
    low: float | Sequence[float],
    high: float | Sequence[float],
    buckets: int | Sequence[int],
    dims: int | None,
) -> tuple[list[float], list[float], list[int]]:
    """Expands scalar arguments to per-dimension lists of one common length."""
    lists = [np.atleast_1d(np.asarray(a, dtype=float)).tolist() for a in (low, high)]
    counts = np.atleast_1d(np.asarray(buckets)).tolist()
    if any(isinstance(n, float) and not n.is_integer() for n in counts):
        raise ObservationError(f"Discretizer buckets must be integers, got {buckets!r}")
    lengths = {len(a) for a in (*lists, counts) if len(a) != 1}
    if dims is not None:
        lengths.add(dims)
    if len(lengths) > 1:
        raise ObservationError(
            f"Discretizer low/high/buckets/dims disagree on the number of dimensions: {lengths}"
        )
    n_dims = lengths.pop() if lengths else 1
    low_a, high_a = ([a[0]] * n_dims if len(a) == 1 else a for a in lists)
    counts = [int(n) for n in (counts * n_dims if len(counts) == 1 else counts)]
    return low_a, high_a, counts
