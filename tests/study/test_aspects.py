"""``study.aspects``: score trends against each map aspect, their bootstrap intervals, and the
sentence saying whether an aspect separates the learners, on synthetic results."""

import numpy as np
import pytest

from study.aspects import (
    TrackInfo,
    aspect_lines,
    bootstrap_lines,
    compare_aspects,
    fit_line,
    run_scores,
    separation_sentence,
    separation_summary,
    tracks_for,
)

BASE = {"total_distance": 5200.0, "straight_sections": 8.0, "turn_sections": 12.0,
        "turn_sharpness": 38.2, "track_width": 120.0}  # fmt: skip
WIDTHS = {"w_low": 80.0, "base": 120.0, "w_high": 160.0}
FAMILY = {
    "base": TrackInfo(BASE, "aspects", None),
    "w_low": TrackInfo({**BASE, "track_width": 80.0}, "aspects", "track_width"),
    "w_high": TrackInfo({**BASE, "track_width": 160.0}, "aspects", "track_width"),
    "d_high": TrackInfo({**BASE, "total_distance": 6800.0}, "aspects", "total_distance"),
}


def result(learner, track, seed, score):
    summary = {"mean_score": score, "success_rate": 0.0, "crash_rate": 1.0}
    return {"learner": learner, "map": track, "train": [track], "seed": seed,
            "test": summary, "tracks": {track: summary}, "cross": {}}  # fmt: skip


def synthetic(neat_per_px, q_per_px, seeds=10, sd=0.03, tracks=("w_low", "base", "w_high")):
    """Runs whose scores follow 0.4 + slope * (width - 120) plus noise (sd), the same noise
    for both learners."""
    noise = np.random.default_rng(1).normal(0, sd, (len(tracks), seeds))
    out = []
    for learner, slope in (("neat", neat_per_px), ("qlearn", q_per_px)):
        for j, track in enumerate(tracks):
            width = FAMILY[track].aspects["track_width"]
            for seed in range(seeds):
                out.append(
                    result(learner, track, seed, 0.4 + slope * (width - 120) + noise[j, seed])
                )
    return out


def only(comparisons, aspect):
    (comp,) = [c for c in comparisons if c.aspect == aspect]
    return comp


def test_the_sentence_flips_when_one_learner_depends_on_the_aspect_and_the_other_does_not():
    separated = only(compare_aspects(synthetic(0.004, 0.0), FAMILY), "track_width")
    same = only(compare_aspects(synthetic(0.004, 0.004), FAMILY), "track_width")
    assert separated.difference.low > 0
    assert separation_sentence(separated).startswith(
        "Track width separates the learners: NEAT's score rises more"
    )
    assert same.difference.low < 0 < same.difference.high
    assert separation_sentence(same).startswith("Track width does not separate the learners")
    flipped = only(compare_aspects(synthetic(0.0, 0.004), FAMILY), "track_width")
    assert "Q-learning's score rises more" in separation_sentence(flipped)
    assert separation_summary([separated]) == [
        "Aspects that separate the learners (the 95 % CI of the difference of their score "
        "slopes excludes 0; one aspect varied at a time): track width, of the 1 tested."
    ]
    assert separation_summary([same])[0].endswith(": none, of the 1 tested.")


def test_the_slope_is_the_least_squares_fit_to_the_runs_and_scaled_over_the_range():
    results = synthetic(0.003, -0.001)
    comp = only(compare_aspects(results, FAMILY), "track_width")
    for learner in ("neat", "qlearn"):
        x = [FAMILY[r["map"]].aspects["track_width"] for r in results if r["learner"] == learner]
        y = [r["test"]["mean_score"] for r in results if r["learner"] == learner]
        slope, intercept = np.polyfit(x, y, 1)
        trend = comp.trends[learner]
        assert trend.slope.value == pytest.approx(slope)
        assert trend.intercept == pytest.approx(intercept)
        assert trend.slope.low < slope < trend.slope.high
    assert comp.span == 80.0 and comp.held and comp.seeds == 10
    line = separation_sentence(comp)  # slopes stated as the score change over 80 px
    assert f"from 80 to 160 px: NEAT {comp.trends['neat'].slope.value * 80:.3f} [" in line


def test_only_the_base_and_the_tracks_varying_an_aspect_enter_its_trend():
    assert tracks_for("track_width", FAMILY) == ["base", "w_low", "w_high"]
    assert tracks_for("total_distance", FAMILY) == ["base", "d_high"]
    measured = {"a": TrackInfo(BASE), "b": TrackInfo({**BASE, "track_width": 90.0})}
    assert tracks_for("turn_sections", measured) == ["a", "b"]  # no family: every track


def test_tracks_with_measured_aspects_give_a_trend_said_to_mix_the_aspects():
    measured = {name: TrackInfo(info.aspects) for name, info in FAMILY.items() if name in WIDTHS}
    comps = compare_aspects(synthetic(0.004, 0.0), measured)
    assert [c.aspect for c in comps] == ["track_width"]  # the others take one value only
    assert not comps[0].held
    assert "the slope mixes their effects" in separation_sentence(comps[0])
    assert "aspects as measured, varying together" in separation_summary(comps)[0]


def test_the_bootstrap_resamples_seeds_within_each_track():
    """Each track keeps its runs: scores constant within tracks leave every replicate's line
    equal to the fit, and a replicate never mixes one track's scores into another's."""
    groups = [np.full(4, 0.2), np.full(7, 0.5), np.full(3, 0.9)]
    values = [1.0, 2.0, 3.0]
    lines = bootstrap_lines(groups, values, np.random.default_rng(0), 200)
    x = np.repeat(values, [4, 7, 3])
    slope, intercept = fit_line(x, np.concatenate(groups))
    assert np.allclose(lines[:, 0], slope) and np.allclose(lines[:, 1], intercept)
    noisy = [np.array([0.1, 0.3]), np.array([0.4, 0.6]), np.array([0.8, 1.0])]
    a = bootstrap_lines(noisy, values, np.random.default_rng(5), 300)
    b = bootstrap_lines(noisy, values, np.random.default_rng(5), 300)
    assert np.array_equal(a, b) and a[:, 0].std() > 0  # seeded: the same replicates


def test_the_intervals_are_reproducible_from_the_seed():
    results = synthetic(0.002, 0.001, sd=0.1)
    one = only(compare_aspects(results, FAMILY, seed=3), "track_width")
    two = only(compare_aspects(results, FAMILY, seed=3), "track_width")
    other = only(compare_aspects(results, FAMILY, seed=4), "track_width")
    assert one.difference == two.difference
    assert one.difference != other.difference


def test_too_few_seeds_state_no_interval():
    comp = only(compare_aspects(synthetic(0.004, 0.0, seeds=2), FAMILY), "track_width")
    line = separation_sentence(comp)
    assert line.startswith("Track width: with 2 run(s) per track no interval is stated")
    assert separation_summary([comp]) == [] and aspect_lines([comp]) == [line]


def test_a_rotating_run_contributes_its_score_on_each_training_track():
    rotate = {"learner": "neat", "map": "rotate", "train": ["a", "b"], "seed": 0,
              "test": {"mean_score": 0.5}, "cross": {},
              "tracks": {"a": {"mean_score": 0.2}, "b": {"mean_score": 0.8}}}  # fmt: skip
    old = {**rotate, "learner": "qlearn"}
    del old["tracks"]  # no per-track scores: cannot be put on either track
    assert run_scores([rotate, old]) == {"neat": {"a": [0.2], "b": [0.8]}, "qlearn": {}}


def test_unknown_tracks_give_no_aspects_section(tmp_path):
    from study.report import aspects_section

    results = [result("neat", "m1", 0, 0.5), result("qlearn", "m1", 0, 0.4)]
    assert compare_aspects(results) == []
    assert aspects_section(tmp_path, []) == []


@pytest.mark.slow
def test_the_report_section_has_the_figure_and_a_sentence_per_aspect(tmp_path):
    from study.report import aspects_section

    comps = compare_aspects(synthetic(0.004, 0.0) + synthetic(0.0, 0.0, tracks=("d_high",)),
                            FAMILY)  # fmt: skip
    assert [c.aspect for c in comps] == ["total_distance", "track_width"]
    lines = aspects_section(tmp_path, comps)
    assert lines[0] == "## Aspects"
    assert "![score against each aspect](fig_aspects.png)" in lines
    assert sum(line.startswith("- Track width separates the learners") for line in lines) == 1
    assert sum(line.startswith("- Total distance") for line in lines) == 1
    assert (tmp_path / "fig_aspects.png").stat().st_size > 10_000


def test_compare_tracks_aspects_trains_on_each_aspects_track(tmp_path, monkeypatch, run_cli):
    import sim
    import study.compare

    jobs = []

    def record(job):
        jobs.append(job)
        raise KeyboardInterrupt  # stop before any training

    monkeypatch.setattr(study.compare, "run_one", record)
    monkeypatch.setattr(study.compare, "warm_radar_tables", lambda maps: None)
    argv = ["compare", "--tracks", "aspects", "--seeds", "1", "--jobs", "1"]
    assert run_cli([*argv, "--out", tmp_path / "c"]) == 130
    info = (tmp_path / "c" / "run.json").read_text()
    names = sim.list_tracks("aspects")
    assert len(names) == 11 and all(f'"{n}"' in info for n in names)
    assert jobs and jobs[0]["train"] == [names[0]] and jobs[0]["map"] == names[0]


def test_a_count_aspect_reads_as_a_number_of_sections_without_a_unit():
    infos = {name: TrackInfo({**BASE, "straight_sections": s}, "aspects", "straight_sections")
             for name, s in (("s_low", 4.0), ("s_high", 12.0))}  # fmt: skip
    infos["base"] = TrackInfo(BASE, "aspects", None)
    results = [
        result(learner, name, seed, 0.5 + 0.01 * seed)
        for learner in ("neat", "qlearn")
        for name in infos
        for seed in range(3)
    ]
    line = separation_sentence(only(compare_aspects(results, infos), "straight_sections"))
    assert line.startswith("The number of straight sections does not separate the learners")
    assert "from 4 to 12: NEAT 0.000 [" in line


@pytest.mark.slow
def test_a_report_on_the_aspects_tracks_names_the_separating_aspects_in_its_conclusion(tmp_path):
    from dataclasses import replace

    from study.presets import COMPARE_PRESETS
    from study.report import write_report

    names = {"w_low": "asp_track_width_low", "base": "asp_base", "w_high": "asp_track_width_high"}
    results = []
    for r in synthetic(0.004, 0.0, seeds=4):
        name = names[r["map"]]
        full = {"mean_lap_time": None, "mean_progress_fraction": 0.5, **r["test"]}
        run = {"env_steps": 1000, "train_seconds": 1.0, "first_lap_env_steps": None}
        results.append({**r, **run, "map": name, "train": [name], "test": full,
                        "tracks": {name: full}})  # fmt: skip
    preset = replace(COMPARE_PRESETS["quick"], seeds=4, step_budget=1000)
    report = write_report(tmp_path, results, preset, list(names.values()), 1.0).read_text()
    conclusion = report.split("## Conclusion", 1)[1].split("\n## ", 1)[0]
    assert "one aspect varied at a time): track width, of the 1 tested." in conclusion
    section = report.split("## Aspects", 1)[1]
    assert "- Track width separates the learners: NEAT's score rises more" in section
    assert (tmp_path / "fig_aspects.png").is_file()
