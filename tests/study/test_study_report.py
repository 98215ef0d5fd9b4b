"""``study.report``: the conclusion's sentences from a hand-made results list."""

from dataclasses import replace

import numpy as np

from study.compare import COMPARE_PRESETS
from study.report import aggregate, conclusion, generalisation_matrix, write_report

MAPS = ["m1", "m2", "m3"]
PRESET = replace(COMPARE_PRESETS["quick"], seeds=2, step_budget=1000)
# (learner, map) -> per seed: (test laps, crash rate, env steps to first lap or None)
RUNS = {
    ("neat", "m1"): [(1.0, 0.0, 100), (3.0, 0.5, 300)],  # mean laps 2.0: NEAT wins m1
    ("qlearn", "m1"): [(1.0, 1.0, 400), (1.0, 0.0, 800)],  # 1.0
    ("neat", "m2"): [(0.5, 1.0, None), (0.5, 1.0, None)],  # 0.5: Q wins m2
    ("qlearn", "m2"): [(2.0, 0.0, 50), (1.0, 0.5, None)],  # 1.5
    ("neat", "m3"): [(1.0, 0.0, 200), (1.0, 0.0, 200)],  # 1.0: a tie on m3
    ("qlearn", "m3"): [(0.0, 1.0, 100), (2.0, 1.0, 300)],  # 1.0
}


def results() -> list[dict]:
    out = []
    for (learner, m), seeds in RUNS.items():
        for seed, (laps, crash, first) in enumerate(seeds):
            cross = {o: {"mean_laps": laps / 2, "crash_rate": 1.0} for o in MAPS if o != m}
            out.append({
                "learner": learner, "map": m, "seed": seed, "env_steps": 1000 + seed,
                "train_seconds": 2.0 if learner == "neat" else 4.0,
                "first_lap_env_steps": first, "first_lap_seconds": None if first is None else 1.0,
                "test": {"episodes": 2, "mean_laps": laps, "crash_rate": crash,
                         "mean_distance": 10.0 * laps},
                "cross": cross,
            })  # fmt: skip
    return out


def test_win_counts_and_maps():
    lines = conclusion(aggregate(results(), MAPS), MAPS, PRESET)
    assert lines[0] == (
        "At an equal budget of 1,000 environment steps per run (2 seeds per map and learner), "
        "NEAT's final agents completed more test laps than Q-learning's on 1 of 3 maps (m1), "
        "fewer on 1 (m2) and as many on 1."
    )


def test_learner_lines_average_over_maps_of_seed_means():
    lines = conclusion(aggregate(results(), MAPS), MAPS, PRESET)
    # NEAT: laps (2 + 0.5 + 1) / 3, crash (0.25 + 1 + 0) / 3, 4 of 6 runs lapped
    assert (
        "NEAT: 1.17 laps per test episode on average over the maps, crash rate 0.42; "
        "4 of 6 runs completed a lap during training." in lines
    )
    # Q: laps (1 + 1.5 + 1) / 3, crash (0.5 + 0.25 + 1) / 3, 5 of 6 runs lapped
    assert (
        "Q-learning: 1.17 laps per test episode on average over the maps, crash rate 0.58; "
        "5 of 6 runs completed a lap during training." in lines
    )


def test_first_lap_ratio_is_the_median_over_maps_where_both_lapped():
    lines = conclusion(aggregate(results(), MAPS), MAPS, PRESET)
    # both lapped on m1 (Q 600 / NEAT 200 = 3) and m3 (Q 200 / NEAT 200 = 1): median 2
    speed = next(s for s in lines if s.startswith("Sample cost"))
    assert "on the 2 maps where both learners lapped, Q-learning needed 2.00 times" in speed
    wall = next(s for s in lines if s.startswith("Wall time"))
    assert "a NEAT run took 2.0 s and a Q-learning run 4.0 s" in wall


def test_generalisation_line_and_matrix():
    res = results()
    lines = conclusion(aggregate(res, MAPS), MAPS, PRESET)
    # NEAT's cross laps: half of each seed's own laps, on 2 other maps each
    neat_cross = np.mean([laps / 2 for (lrn, _), s in RUNS.items() if lrn == "neat"
                          for laps, _, _ in s for _ in range(2)])  # fmt: skip
    line = next(s for s in lines if s.startswith("Generalisation, NEAT"))
    assert f"{neat_cross:.2f} laps per episode and crash rate 1.00 (12 agent x map pairs)" in line
    grid = generalisation_matrix(res, MAPS, "neat")
    assert grid[0, 0] == 2.0 and grid[0, 1] == 1.0 and grid[1, 2] == 0.25


def test_write_report_writes_markdown_and_figures(tmp_path):
    report = write_report(tmp_path, results(), PRESET, MAPS, 12.0)
    text = report.read_text(encoding="utf-8")
    assert "| m2 | Q-learning | 1.50 ± 0.71 |" in text
    for name in ("fig_laps.png", "fig_crash.png", "fig_first_lap.png", "fig_learning.png",
                 "fig_generalisation.png"):  # fmt: skip
        assert (tmp_path / name).is_file()
        assert f"({name})" in text


def test_no_lapped_seed_gives_no_first_lap_mean():
    table = aggregate(results(), MAPS)
    assert table[("neat", "m2")]["lapped_seeds"] == 0
    mean, _ = table[("neat", "m2")]["first_lap_steps"]
    assert mean != mean  # NaN: shown as n/a, never as 0
    assert table[("qlearn", "m2")]["first_lap_steps"] == (50.0, 0.0)  # the one seed that lapped
