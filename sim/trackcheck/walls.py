"""Walls too thin for the study's corner crash test: the thin-wall check of ``check_track``.

With ``CarParams(crash_test="corners")`` a crash is a footprint corner *ending* a step on a
wall pixel, so a wall thinner than a corner moves in one step can be stepped over. The check
measures, at every road pixel next to a wall, the wall's thickness along its normal.

Implements: issue 8, "walls are too thin for the top speed only when the swept test is not
used".
"""

from __future__ import annotations

import math

import numpy as np

from sim.car import CarParams, Kinematics
from sim.errors import TrackProblem
from sim.track import Track
from sim.trackcheck.cuts import mask_array, pixel_mask


def corner_step_reach(params: CarParams) -> float:
    """The farthest a footprint corner moves in one step at top speed, turning or not (px)."""
    kin, n = Kinematics.of(params), params.n_headings
    reach = 0.0
    for k in range(n):
        for turn in (-1, 0, 1):
            k2 = (k + turn) % n
            dx, dy = kin.dirs[k2]
            for (ax, ay), (bx, by) in zip(kin.corner_offsets[k], kin.corner_offsets[k2]):
                move = math.hypot(params.max_speed * dx + bx - ax, params.max_speed * dy + by - ay)
                reach = max(reach, move)
    return reach


def wall_normals(wall: np.ndarray, xs: np.ndarray, ys: np.ndarray, half: int = 3) -> np.ndarray:
    """Unit vectors into the wall at pixels (xs, ys): toward the centroid of the wall pixels
    in the (2 half + 1)^2 box around each (off-map counts as wall); zero where it is centred."""
    h, w = wall.shape
    oy, ox = np.mgrid[-half : half + 1, -half : half + 1]
    ox, oy = ox.ravel(), oy.ravel()
    px, py = xs[:, None] + ox[None, :], ys[:, None] + oy[None, :]
    on_map = (px >= 0) & (py >= 0) & (px < w) & (py < h)
    hit = ~on_map | wall[np.clip(py, 0, h - 1), np.clip(px, 0, w - 1)]
    g = np.column_stack([hit @ ox, hit @ oy]).astype(float)
    norm = np.hypot(g[:, 0], g[:, 1])
    return np.where(norm[:, None] > 0, g / np.maximum(norm, 1e-12)[:, None], 0.0)


def wall_thickness(wall: np.ndarray, xs: np.ndarray, ys: np.ndarray, limit: int) -> np.ndarray:
    """Thickness of the wall next to road pixels (xs, ys), along its normal: the wall pixels
    a ray crosses before it reaches non-wall pixels again; ``inf`` beyond ``limit`` px, off the
    map, or where the ray meets no wall within 3 px."""
    h, w = wall.shape
    n = wall_normals(wall, xs, ys)
    t = np.arange(1, limit + 1)
    px = np.floor(xs[:, None] + 0.5 + t[None, :] * n[:, 0:1]).astype(int)
    py = np.floor(ys[:, None] + 0.5 + t[None, :] * n[:, 1:2]).astype(int)
    on_map = (px >= 0) & (py >= 0) & (px < w) & (py < h)
    hit = ~on_map | wall[np.clip(py, 0, h - 1), np.clip(px, 0, w - 1)]
    enter = np.argmax(hit, axis=1)
    after = hit | (t[None, :] <= t[enter][:, None])  # a non-wall step after entering = exit
    exits = ~after.all(axis=1)
    exit_at = np.argmin(after, axis=1)
    usable = hit[np.arange(len(xs)), enter] & (enter < 3) & exits & on_map.all(axis=1)
    return np.where(usable, (exit_at - enter).astype(float), np.inf)


def thin_wall_problem(track: Track, params: CarParams) -> TrackProblem | None:
    """Walls next to the start's road thinner than ``corner_step_reach``: with the study's
    corner test a corner can step over them (the swept test cannot be tunnelled)."""
    reach = corner_step_reach(params)
    open_ = ~track.wall
    s = (math.floor(track.start.x), math.floor(track.start.y))
    on_road = mask_array(pixel_mask(open_).connected_component(s))
    touching = np.zeros_like(open_)
    touching[1:] |= track.wall[:-1]
    touching[:-1] |= track.wall[1:]
    touching[:, 1:] |= track.wall[:, :-1]
    touching[:, :-1] |= track.wall[:, 1:]
    ys, xs = np.nonzero(on_road & touching & open_)
    if len(xs) == 0:
        return None
    thickness = wall_thickness(track.wall, xs, ys, math.ceil(reach) + 2)
    thin = np.flatnonzero(thickness < reach)
    if len(thin) == 0:
        return None
    examples = spaced(xs[thin], ys[thin], thickness[thin], 100.0)[:3]
    near = ", ".join(f"({x}, {y}): {d:.0f} px" for x, y, d in examples)
    return TrackProblem(
        "walls",
        f"{len(thin)} road-side wall pixels are on walls thinner than {reach:.1f} px (how far a"
        f" car corner moves in one step at the top speed {params.max_speed}), e.g. near {near};"
        " with crash_test='corners' a car can jump through them: make walls at least"
        f" {math.ceil(reach)} px thick (32 px is safe) or use CarParams(crash_test='swept')",
    )


def spaced(xs: np.ndarray, ys: np.ndarray, d: np.ndarray, gap: float) -> list[tuple]:
    """Points at least ``gap`` px apart, thinnest first (examples for a message)."""
    chosen: list[tuple] = []
    for k in np.argsort(d, kind="stable"):
        x, y = int(xs[k]), int(ys[k])
        if all(math.hypot(x - cx, y - cy) >= gap for cx, cy, _ in chosen):
            chosen.append((x, y, float(d[k])))
    return chosen
