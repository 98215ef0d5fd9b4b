"""``study compare`` through the real entry point on two maps with a tiny budget: results, the
report and its numbers, equal budgets, and ``--resume``."""

import re
import statistics
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # end-to-end: seconds per test (-m 'not slow' skips)

MAPS = ["map1_loop", "map2_curves"]
BUDGET = 5000
ANYTIME = {"curve_points": 3, "validation_episodes": 2, "curve_episodes": 1}
"""The budget points and poses of the runs' anytime tests (``tests/study/budgets.py`` says why
fewer than the study's), in the config file every comparison of this module is given."""
ARGS = ["--maps", ",".join(MAPS), "--seeds", "1", "--budget", BUDGET, "--test-episodes", 2,
        "--no-run-figures"]  # fmt: skip
"""The comparison of this module (with ``--config`` the ``ANYTIME`` file), without the runs'
own figures (test_figures_switch.py checks those; the report draws its own)."""


@pytest.fixture(scope="module")
def anytime_config(tmp_path_factory) -> Path:
    """The config file of ``ANYTIME``."""
    path = tmp_path_factory.mktemp("config") / "anytime.toml"
    path.write_text("".join(f"{k} = {v}\n" for k, v in ANYTIME.items()), encoding="utf-8")
    return path


FIGURES = ["fig_score.png", "fig_success.png", "fig_crash.png", "fig_learning.png",
           "fig_generalisation.png", "fig_profiles.png", "fig_anytime.png"]  # fmt: skip
LABEL = {"neat": "NEAT", "qlearn": "Q-learning"}


@pytest.fixture(scope="module")
def compared(tmp_path_factory, anytime_config, run_cli):
    out = tmp_path_factory.mktemp("compare") / "cmp"
    argv = ["compare", "--config", anytime_config, *ARGS, "--jobs", "1", "--out", out]
    assert run_cli(argv) == 0
    return out


def conclusion_lines(report: str) -> list[str]:
    section = report.split("## Conclusion", 1)[1].split("\n## ", 1)[0]
    return [line[2:] for line in section.splitlines() if line.startswith("- ")]


def test_results_has_one_run_per_learner_map_and_seed(compared, read_json):
    results = read_json(compared / "results.json")
    assert sorted((r["learner"], r["map"], r["seed"]) for r in results) == sorted(
        (learner, m, 0) for learner in LABEL for m in MAPS
    )
    for r in results:
        assert r["test"]["episodes"] == 2
        assert 0.0 <= r["test"]["crash_rate"] <= 1.0
        assert r["env_steps"] >= BUDGET
        other = [m for m in MAPS if m != r["map"]]
        assert sorted(r["cross"]) == other
        assert read_json(compared / "runs" / f"{r['learner']}-{r['map']}-s0" / "result.json") == r


def test_runs_spend_equal_budgets(compared, read_json):
    max_steps = read_json(compared / "run.json")["preset"]["max_steps"]
    for r in read_json(compared / "results.json"):
        assert BUDGET <= r["env_steps"] < BUDGET + max_steps, r["learner"]


def test_report_names_every_map_both_learners_and_the_budget(compared):
    report = (compared / "report.md").read_text(encoding="utf-8")
    for m in MAPS:
        assert f"| {m} | NEAT |" in report and f"| {m} | Q-learning |" in report
    assert f"{BUDGET:,} environment steps per run" in report
    for fig in FIGURES:
        assert (compared / fig).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"]({fig})" in report


def test_conclusion_numbers_are_the_results(compared, read_json):
    """Recompute each learner's mean score, success and crash rate, and the win count."""
    results = read_json(compared / "results.json")
    lines = conclusion_lines((compared / "report.md").read_text(encoding="utf-8"))

    def seed_mean(learner, m, key):
        return statistics.fmean(
            r["test"][key] for r in results if r["learner"] == learner and r["map"] == m
        )

    for learner, label in LABEL.items():
        score = statistics.fmean(seed_mean(learner, m, "mean_score") for m in MAPS)
        success = statistics.fmean(seed_mean(learner, m, "success_rate") for m in MAPS)
        crash = statistics.fmean(seed_mean(learner, m, "crash_rate") for m in MAPS)
        line = next(s for s in lines if s.startswith(f"{label}: "))
        assert f"{label}: score {score:.3f} of the ceiling" in line
        assert f"{success:.2f} of test episodes finished all 3 laps" in line
        assert f"crash rate {crash:.2f}" in line
    assert lines[0].startswith("With 1 seed(s) per learner over the 2 training maps, no conf")


def test_generalisation_line_averages_the_cross_map_tests(compared, read_json):
    results = read_json(compared / "results.json")
    lines = conclusion_lines((compared / "report.md").read_text(encoding="utf-8"))
    for learner, label in LABEL.items():
        cross = [c["mean_score"] for r in results if r["learner"] == learner
                 for c in r["cross"].values()]  # fmt: skip
        line = next(s for s in lines if s.startswith(f"Generalisation, {label}:"))
        assert f"score {statistics.fmean(cross):.3f}" in line
        assert f"({len(cross)} agent x track pairs)" in line


class NewRun(Exception):
    """Raised by the guarded ``run_one`` when a resumed compare starts a run it should not."""


def test_bare_resume_keeps_the_maps_and_budget_and_report_dir_gets_a_readable_copy(
    compared, tmp_path, monkeypatch, folder_state, read_json, run_cli
):
    """``--resume DIR`` alone continues the study with its own maps and budget: a complete
    study trains nothing (no run starts, no run file changes), and ``--report-dir`` gets a
    copy of the report with every figure it links to."""
    import study.compare

    original = study.compare.run_one

    def only_finished(job):
        if not (compared / "runs" / job["out"].rsplit("/", 1)[-1] / "result.json").is_file():
            raise NewRun(job["out"])
        return original(job)

    monkeypatch.setattr(study.compare, "run_one", only_finished)
    before = folder_state(compared / "runs")
    results = read_json(compared / "results.json")
    docs = tmp_path / "docs"
    assert run_cli(["compare", "--jobs", "1", "--resume", compared, "--report-dir", docs]) == 0
    assert folder_state(compared / "runs") == before
    assert read_json(compared / "results.json") == results
    report = (docs / "report.md").read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)]+)\)", report)
    assert set(FIGURES) <= set(links)
    for link in links:  # every figure the copy links to is there
        assert (docs / link).is_file(), link


def test_compare_seed_option_is_not_silently_ignored(tmp_path, monkeypatch, run_cli):
    """``--seed`` is accepted by ``study compare``: it must move the seeds (or be refused)."""
    import study.compare

    seen = []

    def record(job):
        seen.append(job["seed"])
        raise KeyboardInterrupt  # stop before any training

    monkeypatch.setattr(study.compare, "run_one", record)
    argv = ["compare", "--maps", "map1_loop", "--seeds", "2", "--seed", "5", "--jobs", "1"]
    code = run_cli([*argv, "--out", tmp_path / "c"])
    assert code == 2 or (code == 130 and seen and seen[0] == 5)


def test_two_workers_give_the_same_results_as_one(
    compared, anytime_config, tmp_path, read_json, run_cli
):
    out = tmp_path / "par"
    argv = ["compare", "--config", anytime_config, "--maps", "map1_loop", "--seeds", "1",
            "--budget", BUDGET, "--jobs", 2]  # fmt: skip
    assert run_cli([*argv, "--test-episodes", 2, "--no-run-figures", "--out", out]) == 0
    serial = {r["learner"]: r for r in read_json(compared / "results.json")
              if r["map"] == "map1_loop"}  # fmt: skip
    for r in read_json(out / "results.json"):
        same = serial[r["learner"]]
        for key in ("env_steps", "first_lap_env_steps", "test"):
            assert r[key] == same[key], (r["learner"], key)


def test_empty_map_list_is_rejected_before_any_work(tmp_path, capsys, run_cli):
    out = tmp_path / "c"
    assert run_cli(["compare", "--maps", ",", "--jobs", "1", "--out", out]) == 2
    assert "map1_loop" in capsys.readouterr().err
    assert not out.exists()


def test_duplicate_maps_make_one_job_each(tmp_path):
    from study.compare import make_jobs, resolve_maps
    from study.presets import COMPARE_PRESETS

    maps = resolve_maps("map1_loop, map2_curves,map1_loop")
    assert maps == ["map1_loop", "map2_curves"]
    jobs = make_jobs(tmp_path, maps, COMPARE_PRESETS["quick"])
    assert len({j["out"] for j in jobs}) == len(jobs) == 2 * 2 * COMPARE_PRESETS["quick"].seeds


def test_resume_with_another_budget_does_not_misreport_it(compared, tmp_path, read_json, run_cli):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(compared, copy)
    code = run_cli(["compare", "--budget", 2 * BUDGET, "--jobs", "1", "--resume", copy])
    if code == 2:
        return  # refused: fine
    assert code == 0
    stated = re.search(r"([\d,]+) environment steps per run", (copy / "report.md").read_text())
    budget = int(stated.group(1).replace(",", ""))
    assert all(r["env_steps"] >= budget for r in read_json(copy / "results.json"))


def test_hand_written_baseline_is_tested_on_every_map_and_reported(compared, read_json):
    baseline = read_json(compared / "baseline.json")
    results = read_json(compared / "results.json")
    maps = sorted({r["map"] for r in results})
    assert sorted(baseline) == maps
    for summary in baseline.values():
        assert summary["episodes"] == results[0]["test"]["episodes"]
        assert 0.0 <= summary["crash_rate"] <= 1.0
    report = (compared / "report.md").read_text()
    score = sum(b["mean_score"] for b in baseline.values()) / len(baseline)
    assert f"`sim.baselines.follow_walls`) scored {score:.3f}" in report
    for m in maps:
        assert f"| {m} | {baseline[m]['mean_score']:.3f} |" in report


def test_every_test_episode_is_saved_with_its_track_reading_and_measures(compared, read_json):
    """Both readings of the final agent (validated: the top-level summaries; last: ``last``)
    drove the same test episodes, on every track."""
    import csv

    for r in read_json(compared / "results.json"):
        run = compared / "runs" / f"{r['learner']}-{r['map']}-s0"
        with open(run / "test_episodes.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        assert {row["reading"] for row in rows} == {"validated", "last"}
        for reading, summaries in (("validated", r), ("last", r["last"])):
            mine = [row for row in rows if row["reading"] == reading]
            own = [row for row in mine if row["track"] == r["map"]]
            assert len(own) == summaries["test"]["episodes"]
            mean = statistics.fmean(float(row["score"]) for row in own)
            assert mean == pytest.approx(summaries["test"]["mean_score"])
            for other, summary in summaries["cross"].items():
                scores = [float(row["score"]) for row in mine if row["track"] == other]
                assert statistics.fmean(scores) == pytest.approx(summary["mean_score"])
            assert {row["track"] for row in mine} == set(MAPS)
        poses = {reading: [row["pose"] for row in rows if row["reading"] == reading]
                 for reading in ("validated", "last")}  # fmt: skip
        assert poses["validated"] == poses["last"]  # the same test episodes


def test_a_partial_study_is_reported_as_partial(compared, tmp_path, run_cli):
    import shutil

    copy = tmp_path / "partial"
    shutil.copytree(compared, copy)
    (copy / "runs" / "neat-map2_curves-s0" / "result.json").unlink()
    (copy / "report.md").unlink()
    assert run_cli(["report", copy]) == 0  # no --out: into the study folder
    text = (copy / "report.md").read_text()
    assert "Partial study: 1 of 4 runs have not finished." in text
    assert run_cli(["report", tmp_path]) == 2  # not a run folder: a clear error


def report_body(report: Path) -> str:
    """A report without its first paragraph, which states the wall time of the invocations."""
    return report.read_text(encoding="utf-8").split("## Conclusion", 1)[1]


def test_resume_reruns_only_an_unfinished_run_and_the_report_counts_every_invocation(
    compared, anytime_config, tmp_path, folder_state, read_json, run_cli
):
    """A resumed study trains only its unfinished run, which comes out as it did the first
    time; its report counts the wall time of every invocation. ``study report RUN --out DIR``
    rebuilds that report elsewhere without training: the same text and the learning curves
    read from RUN's run folders (it drew empty panels when it looked for them under DIR)."""
    import shutil

    copy = tmp_path / "resumed"
    shutil.copytree(compared, copy)
    first = read_json(copy / "wall_time.json")  # other tests may have resumed it already
    assert first and all(t > 0 for t in first)
    run = copy / "runs" / "qlearn-map1_loop-s0"
    old = read_json(run / "result.json")
    (run / "result.json").unlink()
    others = {k: v for k, v in folder_state(copy / "runs").items() if not k.startswith(run.name)}
    argv = ["compare", "--config", anytime_config, *ARGS, "--jobs", "1", "--resume", copy]
    assert run_cli(argv) == 0
    state = folder_state(copy / "runs")
    assert {k: v for k, v in state.items() if not k.startswith(run.name)} == others
    timing = ("train_seconds", "first_lap_seconds")
    new = read_json(run / "result.json")
    assert {k: v for k, v in new.items() if k not in timing} == {
        k: v for k, v in old.items() if k not in timing
    }
    times = read_json(copy / "wall_time.json")
    assert times[:-1] == first and times[-1] > 0

    def stated(report: Path) -> int:
        header = report.read_text(encoding="utf-8").split("## Conclusion", 1)[0]
        found = re.search(rf"(\d+) s of wall time over {len(times)} invocations \(resumed\)",
                          header)  # fmt: skip
        assert found, header
        return int(found.group(1))

    assert abs(stated(copy / "report.md") - sum(times)) <= 1
    again = tmp_path / "again"
    assert run_cli(["report", copy, "--out", again]) == 0
    assert abs(stated(again / "report.md") - sum(times)) <= 1
    assert report_body(again / "report.md") == report_body(copy / "report.md")
    for fig in FIGURES:
        assert (again / fig).is_file(), fig
    assert (again / "fig_learning.png").read_bytes() == (copy / "fig_learning.png").read_bytes()


def test_each_run_tests_both_readings_at_the_budget_points(compared, read_json):
    from study.anytime import BEST_TABLE, CURVE_FILE, budget_points, read_curve
    from study.presets import ComparePreset

    preset = ComparePreset(**read_json(compared / "run.json")["preset"])
    points = budget_points(BUDGET, preset.curve_points, preset.curve_first)
    assert len(points) == preset.curve_points and points[-1] == BUDGET
    for r in read_json(compared / "results.json"):
        run = compared / "runs" / f"{r['learner']}-{r['map']}-s0"
        rows = read_curve(run / CURVE_FILE)
        assert sorted({row["budget"] for row in rows}) == points
        for point in points:
            at = [row for row in rows if row["budget"] == point]
            assert sorted(row["reading"] for row in at) == sorted(
                ["validated", "last"] * preset.curve_episodes
            )
            assert all(row["env_steps"] >= point for row in at)
            assert all(row["agent_env_steps"] <= row["env_steps"] for row in at)
        final = [row for row in rows if row["budget"] == BUDGET and row["reading"] == "validated"]
        assert {row["agent_env_steps"] for row in final} == {r["final_env_steps"]}
        if r["learner"] == "qlearn":
            from qlearn import QLearner

            assert QLearner.load(run / BEST_TABLE).updates == r["final_env_steps"]


def test_q_schedules_reach_their_floors_at_the_stated_fraction_of_the_budget(
    compared, read_csv, read_json
):
    from qlearn import StepDecay
    from study.presets import ComparePreset

    preset = ComparePreset(**read_json(compared / "run.json")["preset"])
    floor_at = round(preset.q_decay_fraction * BUDGET)
    epsilon, alpha = StepDecay(0.8, 0.001, floor_at), StepDecay(0.8, 0.4, floor_at)
    for m in MAPS:
        rows = read_csv(compared / "runs" / f"qlearn-{m}-s0" / "train.csv")
        starts = np.cumsum([0] + [int(row["length"]) for row in rows])[:-1]
        assert [float(row["epsilon"]) for row in rows] == [epsilon(int(t)) for t in starts]
        assert [float(row["alpha"]) for row in rows] == [alpha(int(t)) for t in starts]
        assert starts[-1] >= floor_at and float(rows[-1]["epsilon"]) == 0.001  # the premise
    report = (compared / "report.md").read_text(encoding="utf-8")
    assert (f"reach their floors at {100 * preset.q_decay_fraction:g} % of the step budget "
            f"({floor_at:,} steps)") in report  # fmt: skip


def test_report_gives_both_readings_and_explains_the_budget_points(compared, read_json):
    results = read_json(compared / "results.json")
    report = (compared / "report.md").read_text(encoding="utf-8")
    section = report.split("## The final agents: validated and last", 1)[1].split("\n## ", 1)[0]
    for learner, label in LABEL.items():
        for reading in ("validated", "last"):
            tests = [r if reading == "validated" else r["last"] for r in results
                     if r["learner"] == learner]  # fmt: skip
            mean = statistics.fmean(t["test"]["mean_score"] for t in tests)
            assert f"| {label} | {reading} | 1 | n/a | {mean:.3f} |" in section
    assert "whether the conclusion changes is not judged" in section  # 1 seed: no intervals
    assert "not a separate run with budget B" in report
    assert "](fig_anytime.png)" in report


def test_run_compare_takes_a_config_and_plain_arguments(compared, tmp_path, capsys, read_json):
    """A script runs a comparison without the command line: ``run_compare`` takes the
    resolved config and plain arguments. The runs ``--reuse`` copies are those the command
    line trained, and the results are the same; resuming with another config is refused."""
    from study import runlock
    from study.compare import run_compare
    from study.compare_config import resolve_config
    from study.executors import LocalExecutor

    values = {"maps": tuple(MAPS), "seeds": 1, "step_budget": BUDGET, "test_episodes": 2,
              **ANYTIME}  # fmt: skip
    config = resolve_config(values)
    out = tmp_path / "api"
    try:
        report = run_compare(config, out, reuse=compared, executor=LocalExecutor(1),
                             command="a script", report_dir=tmp_path / "copy")  # fmt: skip
        assert report == out / "report.md" and (tmp_path / "copy" / "report.md").is_file()
        assert f"compare: {2 * len(MAPS)} finished runs reused" in capsys.readouterr().out
        assert read_json(out / "results.json") == read_json(compared / "results.json")
        assert "a script" in report.read_text(encoding="utf-8")
        assert read_json(out / "run.json")["args"]["maps"] == ",".join(MAPS)
        other = resolve_config({**values, "step_budget": 2 * BUDGET})
        with pytest.raises(ValueError, match="step_budget would change"):
            run_compare(other, out, resume=True, executor=LocalExecutor(1))
    finally:
        runlock.release_all()
