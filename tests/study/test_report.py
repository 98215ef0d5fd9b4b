"""``study.report``: the conclusion's sentences from a hand-made results list."""

from dataclasses import replace

import numpy as np
import pytest

from study.presets import COMPARE_PRESETS
from study.report import (
    aggregate,
    conclusion,
    generalisation_matrix,
    saturation_lines,
    write_report,
)

MAPS = ["m1", "m2", "m3"]
PRESET = replace(COMPARE_PRESETS["quick"], seeds=2, step_budget=1000)
# (learner, map) -> per seed: (test score, success rate, crash rate, env steps to first lap)
RUNS = {
    ("neat", "m1"): [(0.5, 1.0, 0.0, 100), (0.7, 0.5, 0.5, 300)],  # 0.6: NEAT wins m1
    ("qlearn", "m1"): [(0.2, 0.0, 1.0, 400), (0.4, 0.0, 0.0, 800)],  # 0.3
    ("neat", "m2"): [(0.1, 0.0, 1.0, None), (0.1, 0.0, 1.0, None)],  # 0.1: Q wins m2
    ("qlearn", "m2"): [(0.6, 1.0, 0.0, 50), (0.4, 0.5, 0.5, None)],  # 0.5
    ("neat", "m3"): [(0.3, 0.0, 0.0, 200), (0.3, 0.0, 0.0, 200)],  # 0.3: a tie on m3
    ("qlearn", "m3"): [(0.0, 0.0, 1.0, 100), (0.6, 1.0, 1.0, 300)],  # 0.3
}


def summary(score, success, crash):
    return {"episodes": 2, "mean_score": score, "success_rate": success, "crash_rate": crash,
            "mean_lap_time": None if not success else 300.0, "mean_progress_fraction": score,
            "mean_laps": 3 * success, "mean_distance": 100.0, "mean_return": 0.0}  # fmt: skip


def results() -> list[dict]:
    out = []
    for (learner, m), seeds in RUNS.items():
        for seed, (score, success, crash, first) in enumerate(seeds):
            cross = {o: summary(score / 2, 0.0, 1.0) for o in MAPS if o != m}
            out.append({
                "learner": learner, "map": m, "train": [m], "seed": seed,
                "env_steps": 1000 + seed, "train_seconds": 2.0 if learner == "neat" else 4.0,
                "first_lap_env_steps": first, "first_lap_seconds": None if first is None else 1.0,
                "fitness_ceiling": 4.0 if learner == "neat" else None,
                "ceiling_generation": 3 if (learner, m, seed) == ("neat", "m1", 0) else None,
                "final_generation": 7 if learner == "neat" else None,
                "test": summary(score, success, crash), "cross": cross,
            })  # fmt: skip
    return out


def synthetic(neat_mean: float, q_mean: float, seeds: int = 10) -> list[dict]:
    """Runs on MAPS whose scores scatter (sd 0.05) around the given means; both learners get
    the same scatter, so equal means are an exact tie."""
    noise = np.random.default_rng(0).normal(0, 0.05, (len(MAPS), seeds))
    out = []
    for learner, mean in (("neat", neat_mean), ("qlearn", q_mean)):
        for j, m in enumerate(MAPS):
            for seed in range(seeds):
                score = float(np.clip(mean + noise[j, seed], 0, 1))
                out.append({"learner": learner, "map": m, "train": [m], "seed": seed,
                            "env_steps": 1000, "train_seconds": 1.0, "first_lap_env_steps": 10,
                            "first_lap_seconds": 1.0, "test": summary(score, 0.5, 0.5),
                            "cross": {}})  # fmt: skip
    return out


@pytest.mark.slow
@pytest.mark.parametrize(
    ("neat", "q", "overall"),
    [
        (0.5, 0.5, "NEAT and Q-learning are not distinguishable over the 3 training maps"),
        (0.7, 0.4, "NEAT is better than Q-learning over the 3 training maps"),
        (0.3, 0.6, "Q-learning is better than NEAT over the 3 training maps"),
    ],
)
def test_the_conclusion_flips_with_the_intervals(neat, q, overall):
    res = synthetic(neat, q)
    lines = conclusion(aggregate(res, MAPS), MAPS, PRESET, results=res)
    assert lines[0].startswith(overall), lines[0]
    per_map = [line for line in lines if " on m" in line and "score difference" in line]
    assert len(per_map) == 3
    assert all(line.startswith(overall.split(" over")[0]) for line in per_map)
    assert "P(NEAT > Q-learning)" in lines[1]


def test_too_few_seeds_state_no_interval():
    res = synthetic(0.9, 0.1, seeds=2)
    lines = conclusion(aggregate(res, MAPS), MAPS, PRESET, results=res)
    assert lines[0].startswith("With 2 seed(s) per learner over the 3 training maps, no confid")


def test_learner_lines_average_over_maps_of_seed_means():
    lines = conclusion(aggregate(results(), MAPS), MAPS, PRESET)
    # NEAT: score (0.6 + 0.1 + 0.3) / 3, success (0.75 + 0 + 0) / 3, crash (0.25 + 1 + 0) / 3
    assert (
        "NEAT: score 0.333 of the ceiling on average over the training maps, 0.25 of test "
        "episodes finished all 3 laps, crash rate 0.42 (2 seeds, 1,000 environment steps per "
        "run)." in lines
    )


def test_generalisation_line_and_matrix():
    res = results()
    lines = conclusion(aggregate(res, MAPS), MAPS, PRESET)
    neat_cross = np.mean([score / 2 for (lrn, _), s in RUNS.items() if lrn == "neat"
                          for score, *_ in s for _ in range(2)])  # fmt: skip
    line = next(s for s in lines if s.startswith("Generalisation, NEAT"))
    assert f"score {neat_cross:.3f} (12 agent x track pairs)" in line
    grid = generalisation_matrix(res, MAPS, MAPS, "neat")
    assert grid[0, 0] == 0.6 and grid[0, 1] == 0.3 and grid[1, 2] == 0.05


def test_saturation_says_when_and_how_often_the_fitness_ceiling_was_reached():
    lines = saturation_lines(results(), PRESET)
    assert "reached it (within 0.1 %) in 1 of 6 runs, first at generation 3" in lines[0]
    assert "it came from generation 7 to 7" in lines[1]


@pytest.mark.slow
def test_write_report_writes_markdown_and_figures(tmp_path):
    baseline = {m: summary(0.9, 1.0, 0.0) for m in MAPS}
    report = write_report(tmp_path, results(), PRESET, MAPS, 12.0, baseline=baseline)
    text = report.read_text(encoding="utf-8")
    assert "| m2 | Q-learning | 0.500 ± 0.141 | 0.75 ± 0.35 |" in text
    assert "| m1 | 0.900 | 1.00 |" in text
    for name in ("fig_score.png", "fig_success.png", "fig_crash.png", "fig_learning.png",
                 "fig_generalisation.png", "fig_profiles.png"):  # fmt: skip
        assert (tmp_path / name).is_file()
        assert f"({name})" in text


def test_no_lapped_seed_gives_no_first_lap_mean():
    table = aggregate(results(), MAPS)
    assert table[("neat", "m2")]["lapped_seeds"] == 0
    mean, _ = table[("neat", "m2")]["first_lap_steps"]
    assert np.isnan(mean)  # shown as n/a, never as 0
    assert table[("qlearn", "m2")]["first_lap_steps"] == (50.0, 0.0)  # the one seed that lapped


@pytest.mark.slow
def test_runs_on_a_rotating_list_are_described_as_such():
    """``--train-on rotate`` gives one label, "rotate": the sentences name the list's tracks,
    not "1 training maps"."""
    rows = [dict(r, map="rotate", train=["a", "b", "c", "d"]) for r in synthetic(0.6, 0.3)
            if r["map"] == "m1"]  # fmt: skip
    table = aggregate(rows, ["rotate"])
    lines = conclusion(table, ["rotate"], replace(PRESET, seeds=10), results=rows)
    assert lines[0].startswith("NEAT is better than Q-learning over the rotating list of 4 tra")
    assert not any("1 training maps" in line for line in lines)


@pytest.mark.slow
def test_a_study_in_which_nothing_laps_is_still_reported(tmp_path):
    """Issue 11: "a study in which nothing laps is a result": no lap, no success, every test
    episode a crash, and the report with all its figures is written all the same."""
    rows = []
    for r in results():
        rows.append(dict(r, first_lap_env_steps=None, first_lap_seconds=None,
                         test=summary(0.0, 0.0, 1.0),
                         cross={m: summary(0.0, 0.0, 1.0) for m in r["cross"]}))  # fmt: skip
    report = write_report(tmp_path, rows, PRESET, MAPS, 1.0)
    text = report.read_text(encoding="utf-8")
    lines = text.split("## Conclusion", 1)[1]
    assert "NEAT: score 0.000 of the ceiling" in lines and "0.00 of test episodes" in lines
    for name in ("fig_score.png", "fig_success.png", "fig_crash.png", "fig_learning.png",
                 "fig_generalisation.png", "fig_profiles.png"):  # fmt: skip
        assert (tmp_path / name).is_file() and f"({name})" in text


def with_last(res: list[dict], last_score) -> list[dict]:
    """``res`` with a last reading whose test score is ``last_score(run)``."""
    out = []
    for r in res:
        s = last_score(r)
        out.append({**r, "last": {"test": summary(s, 0.0, 1.0), "tracks": {}, "cross": {}}})
    return out


@pytest.mark.slow
def test_the_readings_section_says_whether_the_conclusion_changes():
    from study.report import reading_lines

    res = synthetic(0.7, 0.4)  # NEAT better on the validated reading
    same = with_last(res, lambda r: r["test"]["mean_score"] - 0.05)
    text = "\n".join(reading_lines(same, MAPS, PRESET))
    assert "The conclusion does not change with the last reading: NEAT is better" in text
    flipped = with_last(res, lambda r: 1.0 - r["test"]["mean_score"])  # Q better when last
    text = "\n".join(reading_lines(flipped, MAPS, PRESET))
    assert "**The conclusion changes with the last reading:** Q-learning is better" in text
    assert "| NEAT | validated | 10 |" in text and "| Q-learning | last | 10 |" in text
    assert reading_lines(res, MAPS, PRESET) == []  # results without the reading: no section


def test_anytime_scores_average_each_runs_curve_rows_per_budget(tmp_path):
    from study.anytime import write_curve
    from study.report import anytime_scores, panel_scores
    from study.runs import job_dir

    res = [r for r in results() if r["map"] in ("m1", "m2")]
    for r in res:
        rows = [
            {
                "budget": b,
                "env_steps": b + 1,
                "reading": reading,
                "agent_env_steps": b,
                "track": r["map"],
                "episode": e,
                "score": 0.1 * e + b / 1000 + (reading == "last"),
                "success": False,
                "crashed": True,
                "laps": 0,
                "progress_fraction": 0.0,
                "steps": 5,
            }  # fmt: skip
            for b in (10, 100)
            for reading in ("validated", "last")
            for e in range(3)
        ]
        out = job_dir(tmp_path, r["learner"], r["map"], r["seed"])
        out.mkdir(parents=True)
        write_curve(out, rows)
    curves = anytime_scores(tmp_path, res)
    assert curves[("neat", "m1")][0] == pytest.approx({10: 0.11, 100: 0.2})  # mean of 3 rows
    budgets, x = panel_scores(curves, "qlearn", ["m1", "m2"])
    assert budgets == [10, 100] and x.shape == (2, 2, 2)  # budgets, seeds, maps
    assert anytime_scores(tmp_path, res, "last")[("neat", "m2")][1][100] == pytest.approx(1.2)
