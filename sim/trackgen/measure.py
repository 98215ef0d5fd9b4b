"""Measure the study's five map aspects from a track's centre line and its wall mask.

The study describes its maps by total distance, straight sections, turn sections, turn
sharpness and track width, without numbers. We make each one a measured quantity:

* ``total_distance``: length of the closed centre line in pixels.
* ``straight_sections`` / ``turn_sections``: the centre line is resampled every
  ``SAMPLE_STEP`` px and each sample labelled by its turn rate (heading change over a centred
  ``RATE_WINDOW`` px window): *straight* below ``STRAIGHT_DEG_PER_100PX`` degrees per 100 px,
  otherwise a *left* or *right* turn. A turn run whose total heading change is below
  ``MIN_TURN_DEG`` counts as straight (a gentle bend); then a straight run shorter than
  ``MIN_STRAIGHT_PX`` is absorbed into its neighbours (a short link between two bends). The
  counts are the numbers of remaining maximal runs around the loop; an S-bend is two turns.
* ``turn_sharpness``: the largest heading change over any ``SHARPNESS_WINDOW_PX`` (100 px) of
  centre line, in degrees. An arc of radius r longer than 100 px scores 5729.6 / r.
* ``track_width``: the median road width across the centre line, in pixels, measured on the
  wall mask along the normals.

Implements: the study, "Maps" (the five aspects the maps vary), as measurable definitions.
"""

from __future__ import annotations

import math

import numpy as np

SAMPLE_STEP = 5.0
RATE_WINDOW = 20.0
STRAIGHT_DEG_PER_100PX = 5.0
MIN_TURN_DEG = 10.0
MIN_STRAIGHT_PX = 100.0
SHARPNESS_WINDOW_PX = 100.0


def closed_length(points: np.ndarray) -> float:
    """Length of the closed polyline through ``points`` (shape (N, 2)), back to the first."""
    pts = np.asarray(points, dtype=float)
    return float(np.sum(np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1)))


def resample_closed(points: np.ndarray, step: float) -> np.ndarray:
    """Points every ``step`` px of arc length along a closed polyline, starting at its first.

    Returns an array (M, 2) with M = round(length / step); the spacing is adjusted slightly so
    the samples close the loop evenly.
    """
    pts = np.asarray(points, dtype=float)
    loop = np.vstack([pts, pts[:1]])
    seg = np.linalg.norm(np.diff(loop, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    count = max(3, int(round(s[-1] / step)))
    at = np.arange(count) * (s[-1] / count)
    return np.column_stack([np.interp(at, s, loop[:, 0]), np.interp(at, s, loop[:, 1])])


def unwrapped_headings(samples: np.ndarray) -> np.ndarray:
    """Heading (radians) of each segment samples[i] -> samples[i+1] of a closed loop, unwrapped
    so consecutive values differ by less than pi."""
    d = np.roll(samples, -1, axis=0) - samples
    return np.unwrap(np.arctan2(d[:, 1], d[:, 0]))


def _turn_over_window(samples: np.ndarray, window_px: float) -> tuple[np.ndarray, float]:
    """Heading change (radians) over ``window_px`` of arc length starting at each sample."""
    step = closed_length(samples) / len(samples)
    k = max(1, int(round(window_px / step)))
    h = unwrapped_headings(samples)
    total = h[-1] - h[0] + _wrap(h[0] - h[-1])  # heading change across the closing segment
    extended = np.concatenate([h, h[:k] + total])
    return extended[k : k + len(h)] - h, k * step


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def turn_sharpness(samples: np.ndarray) -> float:
    """Largest heading change in degrees over any 100 px of a closed, evenly sampled loop."""
    turn, window = _turn_over_window(samples, SHARPNESS_WINDOW_PX)
    return float(np.degrees(np.max(np.abs(turn))) * SHARPNESS_WINDOW_PX / window)


def label_samples(samples: np.ndarray) -> np.ndarray:
    """Per-sample label: 0 straight, +1 turning one way, -1 the other (see module docstring)."""
    turn, window = _turn_over_window(samples, RATE_WINDOW)
    shift = int(round((RATE_WINDOW / 2) / (closed_length(samples) / len(samples))))
    rate = np.roll(turn, shift) * 100.0 / window  # centred on each sample; radians per 100 px
    limit = math.radians(STRAIGHT_DEG_PER_100PX)
    return np.where(np.abs(rate) < limit, 0, np.sign(rate)).astype(int)


def cyclic_runs(labels: np.ndarray) -> list[tuple[int, int, int]]:
    """Maximal runs (label, start index, length) of a cyclic sequence; one run if constant."""
    n = len(labels)
    changes = np.flatnonzero(labels != np.roll(labels, 1))
    if len(changes) == 0:
        return [(int(labels[0]), 0, n)]
    ends = np.append(changes[1:], changes[0] + n)
    return [(int(labels[a]), int(a), int(b - a)) for a, b in zip(changes, ends, strict=True)]


def section_counts(samples: np.ndarray) -> tuple[int, int]:
    """Numbers of (straight, turn) sections of a closed, evenly sampled centre line."""
    step = closed_length(samples) / len(samples)
    labels = label_samples(samples)
    turn_deg = np.degrees(np.abs(_turn_over_window(samples, step)[0]))
    for label, start, length in cyclic_runs(labels):
        idx = np.arange(start, start + length) % len(labels)
        if label != 0 and turn_deg[idx].sum() < MIN_TURN_DEG:
            labels[idx] = 0
    keep = np.ones(len(labels), dtype=bool)
    for label, start, length in cyclic_runs(labels):
        if label == 0 and length * step < MIN_STRAIGHT_PX:
            keep[np.arange(start, start + length) % len(labels)] = False
    if not keep.any():
        return 0, 1
    runs = cyclic_runs(labels[keep])
    straights = sum(1 for label, _, _ in runs if label == 0)
    return straights, len(runs) - straights


def centreline_aspects(points: np.ndarray) -> dict[str, float | int]:
    """Total distance, straight and turn section counts and turn sharpness of a closed centre
    line given as a polyline (N, 2) in pixels, in driving order (last point joins the first).

    Implements: the study, "Maps" aspects 1-4, as defined in this module's docstring.
    """
    samples = resample_closed(points, SAMPLE_STEP)
    straights, turns = section_counts(samples)
    return {
        "total_distance": round(closed_length(points), 1),
        "straight_sections": straights,
        "turn_sections": turns,
        "turn_sharpness": round(turn_sharpness(samples), 1),
    }


def measure_width(wall: np.ndarray, points: np.ndarray, every: int = 10) -> float:
    """Median road width in pixels across a closed centre line, measured on a wall mask.

    From every ``every``-th centre point, walk 1 px at a time along both normals until the first
    wall pixel (or the map's edge); the road width there is the number of non-wall pixels
    between the two walls.

    Args:
        wall: boolean (height, width) array, True on wall pixels.
        points: closed centre line (N, 2), evenly sampled, in pixels.
        every: use every n-th point.

    Implements: the study, "Maps" aspect 5 (track width), as measured road width.
    """
    pts = np.asarray(points, dtype=float)
    tangent = np.roll(pts, -1, axis=0) - np.roll(pts, 1, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])[::every]
    centre = pts[::every]
    reach = np.arange(0, int(np.hypot(*wall.shape)) // 4)
    h, w = wall.shape
    sides = []
    for sign in (1.0, -1.0):
        xy = centre[:, None, :] + sign * reach[None, :, None] * normal[:, None, :]
        ix, iy = np.floor(xy[..., 0]).astype(int), np.floor(xy[..., 1]).astype(int)
        off = (ix < 0) | (iy < 0) | (ix >= w) | (iy >= h)
        hit = off | wall[np.clip(iy, 0, h - 1), np.clip(ix, 0, w - 1)]
        sides.append(np.argmax(hit, axis=1))  # first wall step (0 if the centre is a wall)
    return float(np.median(sides[0] + sides[1] - 1))
