"""``study summary``: verdicts read from study folders, and the budget sweep's verdict per budget
point, which flips exactly where the synthetic curves cross."""

import csv
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from study.presets import COMPARE_PRESETS
from study.stats import Interval
from study.summary import AHEAD, BudgetPoint, budget_sweep, crossings, read_comparison

pytest.importorskip("rliable")

BUDGETS = [1000, 10_000, 100_000]
SEEDS = 6


def point(budget, low, high):
    return BudgetPoint(budget, {}, Interval((low + high) / 2, low, high))


def test_crossings_name_each_budget_where_the_verdict_changes():
    points = [point(1000, 0.1, 0.3), point(10_000, -0.1, 0.2), point(100_000, -0.4, -0.2)]
    assert crossings(points) == [
        "NEAT ahead at 1,000 steps, then not distinguishable from 10,000, then Q-learning "
        "ahead from 100,000 (last point 100,000)"
    ]
    assert crossings([point(1000, 0.1, 0.3), point(5000, 0.2, 0.4)]) == [
        "NEAT ahead at every budget point (1,000 to 5,000 steps)"
    ]
    assert crossings([]) == []
    assert crossings([point(20_000_000, -0.1, 0.1)]) == [
        "not distinguishable at its one point, 20,000,000 steps (budget points)"
    ]


def fake_compare(folder: Path, neat: dict[int, float], q: dict[int, float], q_end=None) -> Path:
    """A `study compare` folder of one map whose runs' budget-point scores are ``neat`` and
    ``q`` (budget -> mean score) plus seed noise, as the real runs write them; with ``q_end``,
    Q-learning's runs stopped (their episode cap) after that many steps."""
    preset = COMPARE_PRESETS["quick"]
    preset = type(preset)(**{**asdict(preset), "seeds": SEEDS, "step_budget": BUDGETS[-1]})
    folder.mkdir(parents=True)
    info = {
        "command": "compare", "argv": ["compare", "--out", str(folder)], "preset": asdict(preset),
        "maps": ["map1_loop"], "heldout": [], "args": {"seed": 0},
    }  # fmt: skip
    (folder / "run.json").write_text(json.dumps(info))
    rng = np.random.default_rng(0)
    for learner, curve in (("neat", neat), ("qlearn", q)):
        for seed in range(SEEDS):
            run = folder / "runs" / f"{learner}-map1_loop-s{seed}"
            run.mkdir(parents=True)
            scores = {b: curve[b] + rng.normal(0, 0.02) for b in BUDGETS}
            final = scores[BUDGETS[-1]]
            test = {"mean_score": final, "success_rate": 1.0, "crash_rate": 0.0}
            result = {
                "learner": learner, "map": "map1_loop", "train": ["map1_loop"], "seed": seed,
                "test": test, "tracks": {"map1_loop": test}, "cross": {},
            }  # fmt: skip
            (run / "result.json").write_text(json.dumps(result))
            with open(run / "curve.csv", "w", newline="") as fh:
                w = csv.DictWriter(fh, ["budget", "env_steps", "reading", "track", "episode",
                                        "score"])  # fmt: skip
                w.writeheader()
                for b, s in scores.items():
                    steps = min(b, q_end) if learner == "qlearn" and q_end else b + 7
                    for reading in ("validated", "last"):
                        w.writerow({"budget": b, "env_steps": steps, "reading": reading,
                                    "track": "map1_loop", "episode": 0, "score": s})  # fmt: skip
    return folder


@pytest.mark.slow
def test_the_sweep_verdict_flips_where_the_curves_cross(tmp_path):
    folder = fake_compare(tmp_path / "cmp", neat={1000: 0.8, 10_000: 0.5, 100_000: 0.5},
                          q={1000: 0.1, 10_000: 0.5, 100_000: 0.9})  # fmt: skip
    points = budget_sweep(read_comparison(folder), reps=300)
    assert [p.budget for p in points] == BUDGETS
    assert [AHEAD[p.winner] for p in points] == [
        "NEAT ahead", "not distinguishable", "Q-learning ahead"]  # fmt: skip
    assert points[0].iqm["neat"].value == pytest.approx(0.8, abs=0.05)


@pytest.mark.slow
def test_the_summary_states_each_studys_verdict_and_its_sweep(tmp_path, run_cli):
    ahead = fake_compare(tmp_path / "ahead", neat={b: 0.9 for b in BUDGETS},
                         q={1000: 0.1, 10_000: 0.3, 100_000: 0.5})  # fmt: skip
    tie = fake_compare(tmp_path / "tie", neat={b: 0.6 for b in BUDGETS},
                       q={b: 0.6 for b in BUDGETS})  # fmt: skip
    out = tmp_path / "summary"
    assert run_cli(["summary", ahead, tie, "--out", out]) == 0
    text = (out / "summary.md").read_text()
    ahead_part = text.split("### ahead")[1].split("###")[0]
    tie_part = text.split("### tie")[1].split("## The budget sweep")[0]
    assert "- NEAT is better than Q-learning over the 1 training maps" in ahead_part
    assert "NEAT ahead at every budget point (1,000 to 100,000 steps)" in ahead_part
    assert "are not distinguishable over the 1 training maps" in tie_part
    assert "| ahead | 100,000 |" in text and "| tie | 1,000 |" in text
    assert (out / "fig_budgets.png").stat().st_size > 1000


def test_a_folder_that_is_no_study_is_refused(tmp_path):
    from study.runs import RunFolderError
    from study.summary import write_summary

    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "run.json").write_text(json.dumps({"command": "neat"}))
    with pytest.raises(RunFolderError, match="not a `study compare` or `study sensitivity`"):
        write_summary([tmp_path / "x"], tmp_path / "out")


@pytest.mark.slow
def test_a_study_without_budget_points_gives_its_final_tests_at_its_budget(tmp_path):
    folder = fake_compare(tmp_path / "old", neat={b: 0.9 for b in BUDGETS},
                          q={b: 0.2 for b in BUDGETS})  # fmt: skip
    for curve in folder.rglob("curve.csv"):
        curve.unlink()
    (only,) = budget_sweep(read_comparison(folder), reps=300)
    assert (only.budget, only.source, AHEAD[only.winner]) == (BUDGETS[-1], "final tests",
                                                               "NEAT ahead")  # fmt: skip
    assert only.iqm["qlearn"].value == pytest.approx(0.2, abs=0.05)


@pytest.mark.slow
def test_points_past_the_runs_end_are_counted_and_marked(tmp_path):
    """Q-learning's runs stopped at 20,000 steps: the 100,000-step point tests their final
    agents, and the summary says so (table column, hollow circles in the figure)."""
    from study.summary import runs_ended, write_summary

    curve = {1000: 0.5, 10_000: 0.6, 100_000: 0.7}
    folder = fake_compare(tmp_path / "cmp", neat=curve, q=curve, q_end=20_000)
    ended = runs_ended(read_comparison(folder))
    assert ended["qlearn"] == {1000: (0, SEEDS), 10_000: (0, SEEDS), 100_000: (SEEDS, SEEDS)}
    assert ended["neat"] == {b: (0, SEEDS) for b in BUDGETS}
    points = budget_sweep(read_comparison(folder), reps=200)
    assert [p.past_the_end("qlearn") for p in points] == [False, False, True]
    assert not any(p.past_the_end("neat") for p in points)
    text = write_summary([folder], tmp_path / "out").read_text()
    rows = [r for r in text.splitlines() if r.startswith("| cmp |")]
    assert rows[-1].endswith(f"| NEAT 0/{SEEDS}, Q-learning {SEEDS}/{SEEDS} |")
    assert rows[0].endswith("| - |")


def test_the_steps_line_says_what_ended_the_runs():
    from study.summary import steps_used

    results = [{"learner": "neat", "env_steps": n} for n in (1000, 900)] + [
        {"learner": "qlearn", "env_steps": n} for n in (1003, 1001)
    ]
    assert steps_used(results, 1000) == [
        "Environment steps per run: NEAT 950 on average (1 of 2 runs ended by the step "
        "budget, the rest by its generation cap or fitness threshold); Q-learning 1,002 on "
        "average (2 of 2 runs ended by the step budget, the rest by its episode cap)."
    ]
    assert steps_used([{"learner": "neat"}], 1000) == []
