"""The fused kernel: whole Q-learning episodes of the study's car, compiled by numba.

One episode is ``qlearn.loop.run_episode`` with ``learn=True`` on a ``sim.RaceEnv``, written
as one loop over plain numbers: the car's step (``sim.car.apply_action`` and ``move``), the
swept crash test (``sim.footprint``'s clearance table), the radars (``sim.radar.RadarTable``),
the bucketed state (``qlearn.Discretizer``), signed progress, checkpoints and laps
(``RaceEnv._advance``, ``sim.laps``), the reward (``sim.rewards``), truncation, and the
Q-learning update fused with the next epsilon-greedy choice (``qlearn.fast.step_update``).
Each function below is the same arithmetic, in the same order, on the same float64 values as
the Python function its docstring names, so the kernel's tables and histories equal the
reference's bit for bit (tests/study/test_fastq.py holds them to it).

Random numbers come in as an array: learner k's ``BufferedUniform`` numbers, in order
(``study.fastq.stream``). An episode draws at most two per step, so ``train_learner`` starts
an episode only while ``2 * max_steps`` numbers are left, and returns at that episode boundary
for the caller to refill.

Implements: the study, "Simulator", "Car Configuration" and Q-Learning (eq. (1), the reward,
epsilon-greedy exploration, Table I's training loop).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sim.batch_kernel import reward_of
from study.fastq.jit import njit

RETURN, PROGRESS, DISTANCE = 0, 1, 2
"""Columns of an episode's float results."""
LENGTH, TERMINATED, TRUNCATED, LAPS, CHECKPOINTS, CRASHED = 0, 1, 2, 3, 4, 5
"""Columns of an episode's integer results."""
N_FLOAT, N_INT = 3, 6

OK, NON_FINITE = 0, 1
"""Kernel status: fine, or an update that would make the table non-finite (left unwritten)."""


class LearnerParams(NamedTuple):
    """One learner's constants for the kernel (numba takes a NamedTuple as is)."""

    low: np.ndarray  # float64 [radar]: Discretizer.low
    scale: np.ndarray  # float64 [radar]: buckets / (high - low), as the Discretizer has it
    top: np.ndarray  # int64 [radar]: the last bucket's index
    strides: np.ndarray  # int64 [radar]: flat-table stride of each state component
    gamma: float
    max_steps: int  # truncation: RaceEnv's max_steps
    step_budget: int  # stop once this many env steps are done (-1: no budget)
    reward_id: int  # REWARD_IDS
    reward_values: np.ndarray  # float64 [3]: sim.rewards' checkpoint, finish, crash values


@njit(inline=True)
def below(u, n):
    """``BufferedUniform.below``: a uniform integer in 0..n-1 from one number."""
    return min(int(u * n), n - 1)


@njit(inline=True)
def choose(q, s, n, epsilon, u, pos):
    """``qlearn.fast.choose`` on the row ``q[s : s + n]``: epsilon-greedy, ties at random.

    Returns (action, position of the next unused number in ``u``).
    """
    explore = u[pos]
    pos += 1
    if explore < epsilon:
        return below(u[pos], n), pos + 1
    best = q[s]
    for a in range(1, n):
        if q[s + a] > best:
            best = q[s + a]
    ties = 0
    for a in range(n):
        if q[s + a] == best:
            ties += 1
    pick = 0
    if ties > 1:
        pick = below(u[pos], ties)
        pos += 1
    for a in range(n):
        if q[s + a] == best:
            if pick == 0:
                return a, pos
            pick -= 1
    return n - 1, pos  # not reached: some action holds the maximum


@njit(inline=True)
def row_max(q, s, n):
    """``max(row)`` of the row at ``s`` (Python's max: the first maximal value)."""
    best = q[s]
    for a in range(1, n):
        if q[s + a] > best:
            best = q[s + a]
    return best


@njit(inline=True)
def state_offset(c, k, x, y, low, scale, top, strides):
    """Flat table offset of the state seen from (x, y) at heading ``k``, action 0.

    The radars as ``RadarTable.read_all`` reads them (all 0 off the map), each bucketed as
    ``Discretizer.__call__`` does, combined with the table's strides.
    """
    ix, iy = math.floor(x), math.floor(y)
    inside = 0 <= ix < c.width and 0 <= iy < c.height
    offset = 0
    for r in range(strides.shape[0]):
        v = 0.0
        if inside:
            v = float(c.radar[iy, ix, c.radar_dirs[k, r]])
        z = (v - low[r]) * scale[r]
        if z < 1.0:
            b = 0
        elif z >= top[r]:
            b = top[r]
        else:
            b = int(z)
        offset += b * strides[r]
    return offset


@njit(inline=True)
def clearance_at(c, k, x, y):
    """``RaceEnv._clear_at``: the clearance at heading ``k`` in the pixel holding (x, y)."""
    return c.clearance[math.floor(y), math.floor(x), k]


@njit(inline=True)
def arc_at(c, x, y, fallback):
    """``RaceEnv._arc``: the arc length of the pixel holding (x, y), or ``fallback`` (NaN)."""
    value = float(c.arc[math.floor(y), math.floor(x)])
    return fallback if math.isnan(value) else value


@njit(inline=True)
def wrapped_delta(before, after, length):
    """``sim.centreline.wrapped_delta`` on floats."""
    half = 0.5 * length
    return (after - before + half) % length - half


@njit(inline=True)
def orient(ax, ay, bx, by, cx, cy):
    """``sim.laps._orient``: twice the signed area of triangle abc."""
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(inline=True)
def crosses_forwards(ax, ay, bx, by, f):
    """``sim.laps.crosses_forwards`` of the path a->b over the finish line ``f`` (px, py, qx,
    qy)."""
    d1 = orient(f[0], f[1], f[2], f[3], ax, ay)
    d2 = orient(f[0], f[1], f[2], f[3], bx, by)
    d3 = orient(ax, ay, bx, by, f[0], f[1])
    d4 = orient(ax, ay, bx, by, f[2], f[3])
    return d1 < 0 and d2 >= 0 and d3 * d4 <= 0


@njit(inline=True)
def in_checkpoint(x, y, cp):
    """``sim.laps.in_checkpoint`` for the circle ``cp`` (x, y, radius)."""
    dx, dy = x - cp[0], y - cp[1]
    return dx * dx + dy * dy <= cp[2] * cp[2]


@njit()
def run_episode(c, lp, q, u, pos, epsilon, alpha, out_f, out_i):
    """One training episode from the start pose; results into ``out_f`` / ``out_i``.

    ``lp`` is the learner's ``LearnerParams``. Returns (next unused number's position, status).
    """
    n, n_cps = c.turn.shape[0], c.checkpoints.shape[0]
    px, py, angle, speed, distance = c.start_x, c.start_y, c.start_angle, c.start_speed, 0.0
    cx, cy = px + c.half, py + c.half
    arc = arc_at(c, cx, cy, 0.0)
    lap_progress, progress = c.start_lap_progress, 0.0
    next_cp, cps, laps, t, total = 0, 0, 0, 0, 0.0
    s = state_offset(c, angle // c.turn_step, cx, cy, lp.low, lp.scale, lp.top, lp.strides)
    a, pos = choose(q, s, n, epsilon, u, pos)
    while True:
        bx, by = cx, cy  # RaceEnv.step: apply_action, the swept crash test, move
        angle = (angle + c.turn[a] * c.turn_step) % 360
        speed = min(max(speed + c.accel[a] * c.speed_step, c.min_speed), c.max_speed)
        k = angle // c.turn_step
        start_clear = clearance_at(c, k, bx, by)
        travel = speed * c.moves[a]  # a turn on the spot covers no distance
        if travel:
            px = min(max(px + c.dirs[k, 0] * speed, 0.0), c.max_x)
            py = min(max(py + c.dirs[k, 1] * speed, 0.0), c.max_y)
        distance += travel
        t += 1
        cx, cy = px + c.half, py + c.half
        crashed = clearance_at(c, k, cx, cy) == 0 or (c.swept and start_clear <= travel)
        new_arc = arc_at(c, cx, cy, arc)  # RaceEnv._advance
        step_progress = wrapped_delta(arc, new_arc, c.lap_length)
        arc = new_arc
        progress += step_progress
        lap_progress += step_progress
        gained_cp, gained_lap, finished = 0, 0, False
        if not crashed:
            if next_cp < n_cps:
                forwards = lap_progress >= c.checkpoint_arc[next_cp]
                if forwards and in_checkpoint(cx, cy, c.checkpoints[next_cp]):
                    next_cp, cps, gained_cp = next_cp + 1, cps + 1, 1
            if next_cp == n_cps and crosses_forwards(bx, by, cx, cy, c.finish):
                laps, next_cp, gained_lap = laps + 1, 0, 1
                lap_progress -= c.lap_length
                finished = c.max_laps > 0 and laps >= c.max_laps
        reward = reward_of(
            lp.reward_id, lp.reward_values, gained_cp, gained_lap, crashed, distance, step_progress
        )
        terminated = crashed or finished
        truncated = (not terminated) and t >= lp.max_steps
        s_next = state_offset(c, k, cx, cy, lp.low, lp.scale, lp.top, lp.strides)
        i = s + a  # qlearn.fast.step_update: the update, then the next choice
        target = reward + lp.gamma * row_max(q, s_next, n) * (0.0 if terminated else 1.0)
        q_sa = q[i]
        new = q_sa + alpha * (target - q_sa)
        if not math.isfinite(new):
            return pos, NON_FINITE
        q[i] = new
        total += reward
        if terminated or truncated:
            break
        a, pos = choose(q, s_next, n, epsilon, u, pos)
        s = s_next
    out_f[RETURN], out_f[PROGRESS], out_f[DISTANCE] = total, progress, distance
    out_i[LENGTH], out_i[TERMINATED], out_i[TRUNCATED] = t, terminated, truncated
    out_i[LAPS], out_i[CHECKPOINTS], out_i[CRASHED] = laps, cps, crashed
    return pos, OK


@njit()
def train_learner(c, lp, q, u, pos, end, epsilons, alphas, done, steps, out_f, out_i):
    """Episodes ``done``, ``done + 1``, ... of one learner, up to ``len(epsilons)``.

    ``epsilons[j]`` and ``alphas[j]`` are episode j's schedule values; the random numbers
    ``u[pos:end]`` are the learner's next ones. Stops before an episode when fewer than
    ``2 * lp.max_steps`` numbers are left, or when ``steps`` (env steps so far) has reached
    ``lp.step_budget`` (if >= 0), and on a non-finite update.

    Returns (episodes done, next unused number's position, env steps so far, status).
    """
    need = 2 * lp.max_steps
    status = OK
    while done < epsilons.shape[0]:
        if end - pos < need or (lp.step_budget >= 0 and steps >= lp.step_budget):
            break
        pos, status = run_episode(
            c, lp, q, u, pos, epsilons[done], alphas[done], out_f[done], out_i[done]
        )
        if status != OK:
            break
        steps += out_i[done, LENGTH]
        done += 1
    return done, pos, steps, status
