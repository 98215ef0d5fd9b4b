"""The steps of a NEAT generation whose actions are known, as one compiled loop.

``study.neat_fitness.NeatDriver.drive`` steps the running cars one environment step at a time:
the networks' actions (``LiveNetworks.actions``), the step (``BatchRace.step_running``), the
fitness increment and the bookkeeping, each a few numpy calls. Most steps need no network:
``LiveNetworks`` keeps each network's action for every input it has met (its ``memo``), and a
car driving laps meets the same inputs lap after lap. Such a step costs only its Python and
numpy overhead, about half a millisecond for a few cars.

``drive_known`` runs those steps in one compiled loop: it reads each running car's action from
the memo, steps the cars with ``sim.batch_kernel.advance`` (the compiled step ``BatchRace``
itself uses), adds the fitness increment and keeps the same books as the Python loop. It stops
at the first step where a running car meets an input its network has not seen, and returns;
the caller then evaluates the networks with numpy (``neatlite.nn.BatchNetwork``) for the
inputs met there, which fills the memo, and calls the kernel again to take that step. The
networks are therefore only ever computed by numpy, and every step is the Python loop's
arithmetic in its order, so a generation's fitness and drive are bit for bit the Python
loop's (tests/sim/test_neat_drive.py holds both to the plain drive).

Implements: the study's NEAT evaluation loop (a generation's drive, fitness eq. (2)).
"""

from __future__ import annotations

import inspect

import numpy as np

from sim.batch_kernel import DISTANCE, FINISHED, MOTION, SPEED, advance
from study.fastq.jit import HAVE_NUMBA, njit

AVAILABLE = HAVE_NUMBA
"""Can the drive use the compiled loop? (numba installed; the env must be compiled too)"""

FITNESS_IDS = {"study": 0, "distance": 1, "progress": 2}
"""The per-step fitness increments the kernel computes (``study.neat_fitness``'s functions)."""

DONE, UNKNOWN, ALLOWANCE, OFF_TABLE = 0, 1, 2, 3
"""Why ``drive_known`` returned: the generation is over (every car stopped or ``max_steps``), a
running car needs its network (an input not in the memo), the step allowance is spent, or a
radar reads past the level table (the Python loop then takes the step)."""

ADVANCE_ARRAYS = tuple(inspect.signature(getattr(advance, "py_func", advance)).parameters)[3:]
"""The names of the arrays ``sim.batch_kernel.advance`` takes after ``(running, actions, t)``,
in its order: those of ``BatchRace.kernel_arguments()``, read from ``advance`` itself."""

AT_REAL, AT_WHOLE, AT_FLAG, AT_RADARS, AT_MOTION_INTS, AT_STILL = (
    ADVANCE_ARRAYS.index(name)
    for name in ("real", "whole", "flag", "radars", "motion_ints", "still")
)
"""The positions in ``BatchRace.kernel_arguments()`` of the arrays ``drive_known`` reads too
(``sim.batch_kernel``'s ``REAL``, ``WHOLE`` and ``FLAG`` are rows of the first three)."""

T, N_RUNNING, ENV_STEPS, FIRST_LAP, LAPS_GAINED = range(5)
"""Entries of the loop's integer books, ``books``: the step count, the number of running cars
(the first entries of ``running``), the environment steps spent, the environment steps when a
car first finished a lap (-1 before), and the laps finished in the last step."""


@njit(inline=True)
def increment(fitness_id, distance, speed):
    """``study.neat_fitness``'s per-step increments, in their arithmetic: ``study_fitness``
    (distance x speed x 10^-6), ``distance_fitness`` (speed / 1000) and ``progress_fitness``
    (0: the progress fitness is computed once, at the end of the generation)."""
    if fitness_id == 0:
        return distance * speed * 1e-6
    if fitness_id == 1:
        return speed / 1000.0
    return 0.0


@njit()
def drive_known(
    books,
    running,
    actions,
    max_steps,
    allowance,
    memo,
    combinations,
    level_of,
    powers,
    fitness,
    fitness_id,
    finish_step,
    arrays,
):
    """Step the running cars ``running[:books[N_RUNNING]]`` while every one's action is in
    ``memo`` (car ``c``'s action for input code ``k`` at ``c * combinations + k``, -1 when
    unknown), updating ``books`` (see ``T``, ...), ``running``, ``fitness`` and ``finish_step``
    as ``NeatDriver.drive``'s loop does. ``allowance`` < 0 means none. An input code is
    ``sum_r level_of[radar_r] * powers[r]`` (``network_inputs`` and its code in ``LiveNetworks``).
    ``arrays`` is ``BatchRace.kernel_arguments()``, the tuple that follows ``(running,
    actions, t)`` in ``advance``'s call. Returns ``DONE``, ``UNKNOWN`` (before the step that
    needs a network), ``ALLOWANCE`` or ``OFF_TABLE``."""
    real, whole, flag = arrays[AT_REAL], arrays[AT_WHOLE], arrays[AT_FLAG]
    radars, motion_ints, still = arrays[AT_RADARS], arrays[AT_MOTION_INTS], arrays[AT_STILL]
    n_radars = radars.shape[1]
    n_levels = level_of.shape[0]
    while books[T] < max_steps and books[N_RUNNING] > 0:
        n = books[N_RUNNING]
        if allowance >= 0 and books[ENV_STEPS] >= allowance:
            return ALLOWANCE
        for j in range(n):
            c = running[j]
            code = 0
            for r in range(n_radars):
                reading = int(radars[c, r])
                if reading >= n_levels:
                    return OFF_TABLE
                code += level_of[reading] * powers[r]
            a = memo[c * combinations + code]
            if a < 0:
                return UNKNOWN
            actions[j] = a
        books[T] += 1
        t = books[T]
        laps, n_still = advance(running[:n], actions[:n], t, *arrays)
        books[ENV_STEPS] += n
        for j in range(n):
            c = running[j]
            speed = motion_ints[whole[MOTION, c], SPEED]
            fitness[c] += increment(fitness_id, real[DISTANCE, c], speed)
        books[LAPS_GAINED] = laps
        if books[FIRST_LAP] < 0 and laps > 0:
            books[FIRST_LAP] = books[ENV_STEPS]
        if n_still != n:
            for j in range(n):
                c = running[j]
                if flag[FINISHED, c]:
                    finish_step[c] = t
            running[:n_still] = still[:n_still]
            books[N_RUNNING] = n_still
    return DONE


def level_table(network_inputs, radar_range: int) -> np.ndarray:
    """``network_inputs`` of every whole radar reading 0 .. ``radar_range``, as the kernel's
    lookup (computed by that very function on the radars' float32, so the levels are equal)."""
    readings = np.arange(radar_range + 1, dtype=np.float32)
    return network_inputs(readings).astype(np.int64)
