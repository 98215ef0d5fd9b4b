"""The car's actions: what the agent may do at each step.

The study lists six actions — speed up, turn left, turn right, slow down, turn left and speed up,
turn right and speed up — while its Q-table shape names 3 actions. We make the action set a
parameter: ``STUDY_ACTIONS`` (the six, the default) and ``THREE_ACTIONS`` (turn left, go straight,
turn right, the reading of the Q-table shape). Any tuple of ``Action`` can be passed; the named
sets (``ACTION_SETS``: ``"study"``, ``"three"`` and their ``_in_place`` readings, below) are
those a setting or a saved agent may name.

Each action changes the heading by ``turn`` steps of the car's turn step (15 degrees) and the
speed by ``accel`` steps of its speed step (2), then the car moves ``speed`` pixels along its new
heading: an action that speeds up covers 2 px more than the step before, one that slows down
2 px less (never below the minimum speed), a pure turn covers the same distance as before.

The study also says that a pure turn covers no distance: the car turns on the spot. That
reading is an action whose ``moves`` is False (the heading changes, the speed is kept for the
next step, the car stays where it is); ``in_place(actions)`` makes it of any set, and the named
sets ``"study_in_place"`` and ``"three_in_place"`` are the two sets read that way.

Implements: the study, "Car Configuration" (actions, 15-degree turns, speed steps of 2).
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sim.errors import ActionError


@dataclass(frozen=True)
class Action:
    """One action: ``turn`` in {-1, 0, +1} (+1 = left, counter-clockwise), ``accel`` in
    {-1, 0, +1} (+1 = speed up); ``moves`` False: the car turns on the spot and covers no
    distance in this step (the study's reading of a pure turn)."""

    name: str
    turn: int
    accel: int
    moves: bool = True


SPEED_UP = Action("speed_up", 0, +1)
TURN_LEFT = Action("turn_left", +1, 0)
TURN_RIGHT = Action("turn_right", -1, 0)
SLOW_DOWN = Action("slow_down", 0, -1)
TURN_LEFT_SPEED_UP = Action("turn_left_speed_up", +1, +1)
TURN_RIGHT_SPEED_UP = Action("turn_right_speed_up", -1, +1)
STRAIGHT = Action("straight", 0, 0)

STUDY_ACTIONS: tuple[Action, ...] = (
    SPEED_UP,
    TURN_LEFT,
    TURN_RIGHT,
    SLOW_DOWN,
    TURN_LEFT_SPEED_UP,
    TURN_RIGHT_SPEED_UP,
)
THREE_ACTIONS: tuple[Action, ...] = (TURN_LEFT, STRAIGHT, TURN_RIGHT)
ACTIONS = STUDY_ACTIONS


def in_place(actions: Sequence[Action]) -> tuple[Action, ...]:
    """``actions`` with every pure turn (a turn that keeps the speed) made a turn on the spot:
    the study's "a pure turn covers no distance". Other actions are kept as they are."""
    return tuple(
        Action(f"{a.name}_in_place", a.turn, a.accel, moves=False)
        if a.turn and not a.accel and a.moves
        else a
        for a in actions
    )


ACTION_SETS: dict[str, tuple[Action, ...]] = {
    "study": STUDY_ACTIONS,
    "three": THREE_ACTIONS,
    "study_in_place": in_place(STUDY_ACTIONS),
    "three_in_place": in_place(THREE_ACTIONS),
}
"""The named action sets: ``"study"``, the six of ``STUDY_ACTIONS`` (the default),
``"three"``, the 3-action reading ``THREE_ACTIONS``, and each with its pure turns made turns
on the spot (``in_place``): ``"study_in_place"`` and ``"three_in_place"``."""


def action_set(name: str) -> tuple[Action, ...]:
    """The action set ``ACTION_SETS`` calls ``name``.

    Raises:
        ValueError: ``name`` is not a known set (the message lists the known ones).
    """
    if name not in ACTION_SETS:
        raise ValueError(f"unknown action set {name!r}; known: {', '.join(ACTION_SETS)}")
    return ACTION_SETS[name]


def action_set_name(actions: Sequence[Action]) -> str | None:
    """The name in ``ACTION_SETS`` of ``actions``, or None for a set it does not name."""
    return next((k for k, v in ACTION_SETS.items() if v == tuple(actions)), None)


def check_action(action, actions: Sequence[Action]) -> int:
    """The index of ``action`` in the action set, or an ``ActionError`` saying what is allowed.

    Accepts Python ints, numpy integers and 0-d integer arrays; rejects bools, floats, strings.
    """
    if type(action) is int and 0 <= action < len(actions):  # the hot path: a plain valid int
        return action
    if isinstance(action, np.ndarray) and action.shape == () and action.dtype.kind in "iu":
        action = action.item()
    if isinstance(action, bool) or not isinstance(action, numbers.Integral):
        raise ActionError(f"action must be an int in 0..{len(actions) - 1}, got {action!r}")
    index = int(action)
    if not 0 <= index < len(actions):
        names = ", ".join(f"{i} {a.name}" for i, a in enumerate(actions))
        raise ActionError(f"action {index} is outside the action set ({names})")
    return index
