"""``BatchRace``'s step as one loop over the running cars, compiled by numba when it is there.

For a population of a few hundred cars, a numpy step costs its number of numpy calls (about 40),
not its number of cars; compiled, the same step is one call. This module is the step of
``BatchRace._advance`` written car by car, with ``RaceEnv``'s arithmetic in ``RaceEnv``'s order
(``sim.car.apply_action`` and ``move`` through the same precomputed tables, the swept crash
test, the radars, ``sim.centreline.wrapped_delta``, ``sim.laps.in_checkpoint`` and
``crosses_forwards``), so that it moves every car exactly as the numpy step does (tested car
for car, bit for bit). The same call also computes what ``BatchRace.step`` returns besides the
observation: each car's reward (for the rewards of ``sim.rewards.REWARDS``, ``reward_of``),
terminated and truncated, and the cars still running.

The car state comes in as three blocks, one row per quantity and one column per car (the rows
``REAL``, ``WHOLE`` and ``FLAG`` name), so that a call passes a few arrays rather than
seventeen: numba's cost of calling a compiled function grows with its number of arguments.

numba is optional (``pip install '.[fast]'``): ``AVAILABLE`` says whether it is installed
(and not switched off with ``NEATQ_NUMBA=0``); without it ``BatchRace`` uses its numpy step,
which stays the reference.

Implements: the study, "Simulator" and "Car Configuration", for a population at once.
"""

from __future__ import annotations

import math
import os
from typing import Any

numba: Any
try:
    import numba
except ImportError:  # the numpy step is used instead
    numba = None

AVAILABLE = numba is not None and os.environ.get("NEATQ_NUMBA", "1") != "0"
"""Can ``BatchRace`` use the compiled step? (numba installed, ``NEATQ_NUMBA`` not ``0``)"""

REAL = ("px", "py", "distance", "arc", "progress", "lap_progress", "step_progress")
"""The rows of the float64 state block, in order."""
WHOLE = (
    "motion",
    "pixel",
    "next_checkpoint",
    "checkpoints",
    "laps",
    "steps",
    "lap_start",
    "lap_time",
)
"""The rows of the int64 state block, in order."""
FLAG = ("alive", "finished")
"""The rows of the bool state block, in order."""

PX, PY, DISTANCE, ARC, PROGRESS, LAP_PROGRESS, STEP_PROGRESS = range(len(REAL))
MOTION, PIXEL, NEXT_CP, CHECKPOINTS, LAPS, STEPS, LAP_START, LAP_TIME = range(len(WHOLE))
ALIVE, FINISHED = range(len(FLAG))

SPEED, CLEAR_PLANE, RADAR_PLANES = 0, 1, 2
"""Columns of the per-motion integer table: speed, clearance plane offset, then one radar
plane offset per radar."""
CP_X, CP_Y, CP_R2, CP_ARC = range(4)
"""Columns of the checkpoint table (one row per checkpoint, and one no car reaches)."""
HALF, MAX_X, MAX_Y, LAP_LENGTH, FPX, FPY, FQX, FQY, BOX_X0, BOX_X1, BOX_Y0, BOX_Y1 = range(12)
CHECKPOINT_REWARD, FINISH_REWARD, CRASH_PENALTY = 12, 13, 14
"""Entries of the float geometry array: half the car's size, the clamp limits, the lap
length, the finish line p-q, the box around it a car's centre can cross it from, and
``sim.rewards``' constants (passed in, so that a kernel in numba's cache holds no stale ones)."""
WIDTH, SWEPT, N_CP, MAX_LAPS, MAX_STEPS, REWARD = range(6)
"""Entries of the integer settings array (``MAX_LAPS`` 0: no limit; ``REWARD`` -1: a reward
the kernel does not compute, left to the caller)."""

REWARD_IDS = {"study": 0, "tutorial_copy": 1, "flat_crash": 2, "progress": 3}
"""The rewards of ``sim.rewards.REWARDS`` the kernel computes, by name."""


def _njit(fn):
    return numba.njit(cache=True, nogil=True)(fn) if numba is not None else fn


@_njit
def _orient(ax, ay, bx, by, cx, cy):
    """``sim.laps._orient``: twice the signed area of triangle abc."""
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@_njit
def _crosses_forwards(ax, ay, bx, by, px, py, qx, qy):
    """``sim.laps.crosses_forwards`` for the path a->b and the finish line p-q."""
    d1 = _orient(px, py, qx, qy, ax, ay)
    d2 = _orient(px, py, qx, qy, bx, by)
    d3 = _orient(ax, ay, bx, by, px, py)
    d4 = _orient(ax, ay, bx, by, qx, qy)
    return d1 < 0 and d2 >= 0 and d3 * d4 <= 0


@_njit
def reward_of(reward_id, values, checkpoints, laps, crashed, distance, progress):
    """The reward ``sim.rewards.REWARDS`` names (by ``REWARD_IDS``) of one car's step, with
    ``sim.rewards``' arithmetic in its order (tested equal on every combination).

    ``values`` are ``sim.rewards``' constants (checkpoint, finish, crash penalty), passed in so
    that a compiled kernel in numba's cache never holds stale ones. The fused Q-learning trainer
    (``study.fastq.kernel``) calls this same function.
    """
    checkpoint_reward, finish_reward, crash_penalty = values[0], values[1], values[2]
    if reward_id == 0:  # study_reward
        if crashed:
            return crash_penalty + distance / 10.0
        return checkpoint_reward * checkpoints + finish_reward * laps
    if reward_id == 1:  # tutorial_copy_reward
        if crashed:
            return crash_penalty + distance / 10.0
        return (distance / 10.0) * checkpoints + finish_reward * laps
    if reward_id == 2:  # flat_crash_reward
        if crashed:
            return crash_penalty
        return checkpoint_reward * checkpoints + finish_reward * laps
    if crashed:  # progress_reward
        return crash_penalty
    return progress


@_njit
def advance(
    running,
    actions,
    t,
    real,
    whole,
    flag,
    radars,
    next_motion,
    action_moves,
    motion_ints,
    motion_moves,
    clear_flat,
    radar_flat,
    arc_flat,
    cps,
    geometry,
    settings,
    events,
    still,
    reward,
    ends,
):
    """Step the cars ``running`` (indices) with ``actions`` (one per running car) at step
    ``t``, updating the state blocks ``real``, ``whole``, ``flag`` and ``radars`` in place.

    The tables are ``BatchRace._build_tables``'s. Per running car ``j``, ``events[0, j]``,
    ``events[1, j]`` and ``events[2, j]`` say whether it crashed, reached a checkpoint and
    finished a lap; ``still`` receives the indices of the cars still running after the step;
    per car ``c``, ``reward[c]`` (for the cars that moved, when the kernel computes the
    reward), ``ends[0, c]`` terminated and ``ends[1, c]`` truncated. Returns the number of laps
    finished in the step and the number of cars still running.
    """
    half, max_x, max_y = geometry[HALF], geometry[MAX_X], geometry[MAX_Y]
    lap_length = geometry[LAP_LENGTH]
    fpx, fpy, fqx, fqy = geometry[FPX], geometry[FPY], geometry[FQX], geometry[FQY]
    x0, x1, y0, y1 = geometry[BOX_X0], geometry[BOX_X1], geometry[BOX_Y0], geometry[BOX_Y1]
    width, swept, n_cp = settings[WIDTH], settings[SWEPT], settings[N_CP]
    max_laps, max_steps, reward_id = settings[MAX_LAPS], settings[MAX_STEPS], settings[REWARD]
    reward_values = geometry[CHECKPOINT_REWARD : CRASH_PENALTY + 1]
    half_lap = 0.5 * lap_length
    n_radars = radars.shape[1]
    n_laps = 0
    n_still = 0
    real[STEP_PROGRESS, :] = 0.0
    for j in range(running.shape[0]):
        c = running[j]
        m = next_motion[whole[MOTION, c], actions[j]]
        plane = motion_ints[m, CLEAR_PLANE]
        start = clear_flat[plane + whole[PIXEL, c]]
        bx, by = real[PX, c] + half, real[PY, c] + half
        x, y = real[PX, c], real[PY, c]
        speed = 0  # a turn on the spot (action_moves 0) covers no distance
        if action_moves[actions[j]]:
            x += motion_moves[m, 0]
            x = max_x if x > max_x else (0.0 if x < 0.0 else x)
            y += motion_moves[m, 1]
            y = max_y if y > max_y else (0.0 if y < 0.0 else y)
            speed = motion_ints[m, SPEED]
        cx, cy = x + half, y + half
        pix = int(cy) * width + int(cx)  # centres are >= 0: int() is floor
        hit = clear_flat[plane + pix] == 0 or (swept > 0 and start <= speed)
        whole[MOTION, c], whole[PIXEL, c] = m, pix
        real[PX, c], real[PY, c] = x, y
        whole[STEPS, c] = t
        real[DISTANCE, c] += speed
        for r in range(n_radars):
            radars[c, r] = radar_flat[motion_ints[m, RADAR_PLANES + r] + pix]
        a = arc_flat[pix]
        if math.isnan(a):
            a = real[ARC, c]
        delta = (a - real[ARC, c] + half_lap) % lap_length - half_lap
        real[ARC, c] = a
        real[PROGRESS, c] += delta
        real[LAP_PROGRESS, c] += delta
        real[STEP_PROGRESS, c] = delta
        got_cp = got_lap = False
        if hit:
            flag[ALIVE, c] = False
        else:
            k = whole[NEXT_CP, c]
            if k < n_cp and real[LAP_PROGRESS, c] >= cps[k, CP_ARC]:
                dx, dy = cx - cps[k, CP_X], cy - cps[k, CP_Y]
                if dx * dx + dy * dy <= cps[k, CP_R2]:
                    whole[NEXT_CP, c] = k = k + 1
                    whole[CHECKPOINTS, c] += 1
                    got_cp = True
            if k == n_cp and x0 <= cx <= x1 and y0 <= cy <= y1:
                if _crosses_forwards(bx, by, cx, cy, fpx, fpy, fqx, fqy):
                    whole[LAPS, c] += 1
                    whole[NEXT_CP, c] = 0
                    real[LAP_PROGRESS, c] -= lap_length
                    whole[LAP_TIME, c] = t - whole[LAP_START, c]
                    whole[LAP_START, c] = t
                    if max_laps > 0 and whole[LAPS, c] >= max_laps:
                        flag[FINISHED, c] = True
                    got_lap = True
                    n_laps += 1
            if not flag[FINISHED, c]:
                still[n_still] = c
                n_still += 1
        events[0, j], events[1, j], events[2, j] = hit, got_cp, got_lap
        if reward_id >= 0:
            reward[c] = reward_of(
                reward_id, reward_values, int(got_cp), int(got_lap), hit, real[DISTANCE, c], delta
            )
    for c in range(ends.shape[1]):
        on = flag[ALIVE, c] and not flag[FINISHED, c]
        ends[0, c] = not on
        ends[1, c] = on and whole[STEPS, c] >= max_steps
    return n_laps, n_still
