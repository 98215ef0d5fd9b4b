"""``study.budget.StepBudget``: when a run has spent its environment-step budget, and that it
is the one place the study compares steps with a budget."""

import re
from pathlib import Path

import pytest

from study.budget import StepBudget

STUDY = Path(__file__).resolve().parents[2] / "study"


def test_a_budget_is_reached_at_its_limit_not_before():
    budget = StepBudget(100)
    assert not budget.reached and budget.left == 100
    budget.spend(99)
    assert not budget.reached and budget.left == 1
    budget.spend(1)
    assert budget.reached and budget.left == 0
    budget.spend(250)  # an episode that ran past it: spent counts it, nothing is left
    assert budget.reached and budget.left == 0 and budget.spent == 350


def test_no_budget_is_never_reached():
    budget = StepBudget(None, spent=10**12)
    assert not budget.reached and budget.left is None


def test_a_resumed_run_starts_with_what_it_spent():
    assert StepBudget(500, spent=500).reached and StepBudget(500, spent=499).left == 1


@pytest.mark.parametrize("limit", [0, -5])
def test_a_budget_below_one_step_is_refused(limit):
    with pytest.raises(ValueError, match="at least 1 step"):
        StepBudget(limit)


# a step count compared with a budget: `steps >= step_budget`, `step_budget - spent`, ...
COMPARISON = re.compile(
    r"(>=|<=|<|>|-)\s*(self\.)?step_budget\b|\bstep_budget\s*(>=|<=|<|>|-)\s*(?![\d\s])"
)


def test_only_study_budget_compares_steps_with_a_budget():
    """One rule for both learners: the runners ask ``StepBudget``. The compiled Q kernel
    (study/fastq/kernel.py) keeps the same rule in its own loop, tested equal to
    ``run_qlearning`` in tests/study/test_fastq.py."""
    found = [
        f"{path.relative_to(STUDY.parent)}:{n}: {line.strip()}"
        for path in sorted(STUDY.rglob("*.py"))
        if path.name != "budget.py" and path != STUDY / "fastq" / "kernel.py"
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if COMPARISON.search(line)
    ]
    assert found == []
