"""A run's environment-step budget: what ``study compare``'s equal budgets count and when a
run stops.

Every step of every car counts for NEAT, every step of every episode for Q-learning. A run
stops at its first boundary (a Q episode, a NEAT generation) at which its steps reach the
budget; so a Q-learning run ends within one episode's steps past it. NEAT's last generation
is cut short when the budget runs out mid-generation (``NeatDriver.step_allowance`` is the
budget ``left``), so a NEAT run ends within one step of its population past it.

Implements: the task-and-measures issue (equal environment-step budgets for both learners).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class StepBudget:
    """``limit`` environment steps (None: no budget), of which ``spent`` are spent."""

    limit: int | None
    spent: int = 0

    def __post_init__(self) -> None:
        if self.limit is not None and self.limit < 1:
            raise ValueError(f"a step budget must be at least 1 step, got {self.limit}")

    def spend(self, steps: int) -> None:
        self.spent += int(steps)

    @property
    def reached(self) -> bool:
        """Has the run spent its budget? (Never, without one.)"""
        return self.limit is not None and self.spent >= self.limit

    @property
    def left(self) -> int | None:
        """Steps left to spend (0 once reached; None without a budget)."""
        return None if self.limit is None else max(0, self.limit - self.spent)
