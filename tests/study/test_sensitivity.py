"""``study sensitivity``: the design file's checks, which runs a variant reruns, the verdicts
the intervals support, and a tiny study through the real entry point (report, rebuild,
resume)."""

import re
from pathlib import Path

import pytest

from study.presets import learners_of
from study.presets.config_files import ConfigFileError
from study.sensitivity import (
    DEFAULT_DESIGN,
    Design,
    Variant,
    best_tuned,
    best_tuned_line,
    conclusion_lines,
    design_jobs,
    outcomes,
    read_design,
    tuning_budget_line,
)

BASE = """
[base]
preset = "quick"
maps = ["map1_loop"]
seeds = 1
step_budget = 4000
test_episodes = 2
curve_points = 2
validation_episodes = 1
run_figures = false
"""


def design_file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "design.toml"
    path.write_text(BASE + text)
    return path


@pytest.mark.slow  # resolves the 12 comparisons of the shipped design
def test_the_shipped_design_gives_both_learners_the_same_tuning_budget():
    design = read_design(DEFAULT_DESIGN)
    assert tuning_budget_line(design).endswith("the same for both learners.")
    assert design.base.settings.maps == ("map1_loop", "map3_sharp")
    assert design.base.preset.seeds == 10


@pytest.mark.parametrize(
    "keys, learners",
    [
        (["q_decay_fraction"], ("qlearn",)),
        (["neat_pop", "neat_conn_prob"], ("neat",)),
        (["q_reward", "neat_fitness"], ("qlearn", "neat")),
        (["step_budget"], ("qlearn", "neat")),  # a shared key reruns both
    ],
)
def test_a_variant_reruns_only_the_learners_its_keys_belong_to(keys, learners):
    assert learners_of(keys) == learners


@pytest.mark.parametrize(
    "text, message",
    [
        ("[tunning.x]\nq_decay_fraction = 0.3\n", "unknown table 'tunning'"),
        ("[tuning.x]\nmaps = ['map2_curves']\n", "maps is the base's"),
        ("[tuning.x]\nseeds = 5\n", "seeds is the base's"),
        ("[tuning.x]\n", "changes nothing"),
        ("[tuning.x]\nq_decay_fractoin = 0.3\n", "did you mean 'q_decay_fraction'"),
        ("[tuning.x]\nq_alpha_end = 0.9\n", "q_alpha_end (0.9) must not exceed q_alpha_start"),
        ("[tuning.base]\nneat_pop = 9\n", "two studies are named 'base'"),
        ("[tuning.x]\nneat_pop = 9\n[ablations.x]\nneat_pop = 8\n", "named 'x'"),
        ("[tuning.'a b']\nneat_pop = 9\n", "a variant's name is a folder name"),
        ("[ablations.x]\nq_reward = 'nope'\n", "q_reward"),
    ],
)
def test_a_bad_design_is_refused_naming_the_file_and_the_variant(tmp_path, text, message):
    path = design_file(tmp_path, text)
    with pytest.raises(ConfigFileError, match="design.toml") as caught:
        read_design(path)
    assert message in str(caught.value)


def test_each_variant_runs_in_its_own_folder_and_only_its_learners(tmp_path):
    path = design_file(tmp_path, "[tuning.q]\nq_decay_fraction = 0.3\n"
                                 "[tuning.n]\nneat_pop = 9\n")  # fmt: skip
    design = read_design(path)
    jobs = design_jobs(tmp_path / "out", design, ["map1_loop"], [], False)
    by_study = {}
    for job in jobs:
        by_study.setdefault(job["study"], set()).add(job["learner"])
        assert Path(job["out"]).parent.parent == tmp_path / "out" / job["study"]
    assert by_study == {"base": {"qlearn", "neat"}, "q": {"qlearn"}, "n": {"neat"}}
    assert len(jobs) == 2 + 1 + 1
    q_preset = next(j["preset"] for j in jobs if j["study"] == "q")
    assert q_preset["q_decay_fraction"] == 0.3 and q_preset["neat_pop"] == 50


def synthetic(study: str, learner: str, scores: list[float]) -> list[dict]:
    return [{"study": study, "learner": learner, "map": "m", "seed": seed,
             "test": {"mean_score": s}} for seed, s in enumerate(scores)]  # fmt: skip


def verdicts_of(neat_base, q_base, q_variant) -> list[str]:
    from study.presets import COMPARE_PRESETS

    preset = COMPARE_PRESETS["quick"]
    design = Design(read_design(DEFAULT_DESIGN).base,
                    [Variant("v", "tuning", {"q_alpha_end": 0.1}, preset)])  # fmt: skip
    results = (synthetic("base", "neat", neat_base) + synthetic("base", "qlearn", q_base)
               + synthetic("v", "qlearn", q_variant))  # fmt: skip
    return conclusion_lines(outcomes(design, results, ["m"], reps=300), ["m"], "a budget")


HIGH = [0.9, 0.95, 1.0, 0.92, 0.97, 0.93]
LOW = [0.2, 0.3, 0.25, 0.1, 0.35, 0.28]


@pytest.mark.slow
def test_the_conclusion_says_the_verdict_holds_when_the_variant_agrees():
    lines = verdicts_of(HIGH, LOW, [x + 0.05 for x in LOW])
    assert lines[0].startswith("Base: NEAT better over the 1 map (m)")
    assert lines[1] == "The base's verdict holds in 1 of 1 variants."
    assert len(lines) == 2


@pytest.mark.slow
def test_the_conclusion_names_the_variant_that_flips_the_verdict():
    lines = verdicts_of(HIGH, LOW, [x + 0.1 for x in HIGH])
    assert lines[1] == "The base's verdict holds in 0 of 1 variants."
    assert lines[2].startswith("It changes under `v` (q_alpha_end = 0.1): Q-learning better")


@pytest.mark.slow
def test_a_variant_that_closes_the_gap_is_not_distinguishable():
    lines = verdicts_of(HIGH, LOW, [0.93, 0.94, 0.96, 0.91, 0.98, 0.95])
    assert "It changes under `v`" in lines[2] and "not distinguishable" in lines[2]


def test_unequal_tuning_is_said(tmp_path):
    design = read_design(design_file(tmp_path, "[tuning.q]\nq_decay_fraction = 0.3\n"))
    assert "NOT the same" in tuning_budget_line(design)


@pytest.mark.slow
def test_a_tiny_study_runs_reports_rebuilds_and_resumes(tmp_path, read_json, run_cli):
    path = design_file(tmp_path, "[tuning.q_late]\nq_decay_fraction = 0.5\n"
                                 "[tuning.neat_less]\nneat_node_prob = 0.05\n"
                                 "neat_conn_prob = 0.1\n")  # fmt: skip
    out = tmp_path / "sens"
    assert run_cli(["sensitivity", "--config", path, "--jobs", "1", "--out", out]) == 0
    results = read_json(out / "results.json")
    assert sorted((r["study"], r["learner"]) for r in results) == sorted(
        [("base", "neat"), ("base", "qlearn"), ("q_late", "qlearn"), ("neat_less", "neat")]
    )
    config = (out / "neat_less" / "runs" / "neat-map1_loop-s0" / "config.ini").read_text()
    assert re.search(r"node_add_prob\s*=\s*0\.05\b", config)
    assert re.search(r"conn_delete_prob\s*=\s*0\.1\b", config)
    report = (out / "report.md").read_text()
    for heading in ("## Conclusion", "## The base", "## Tuning", "## Settings of the base"):
        assert heading in report
    assert (
        "| q_late | q_decay_fraction = 0.5 | Q-learning | 1 | - | - | - | too few seeds" in report
    )
    assert (out / "fig_sensitivity.png").stat().st_size > 1000
    assert not list(out.glob("*/runs/*/*.png"))  # the base's run_figures = false: none of their own
    assert "sensitivity --config" in (out / "sensitivity.toml").read_text()

    rebuilt = tmp_path / "rebuilt"
    assert run_cli(["report", out, "--out", rebuilt]) == 0
    assert (rebuilt / "report.md").read_text().split("## Conclusion")[1] == report.split(
        "## Conclusion"
    )[1]
    assert "Generated from 4 of 4 planned runs" in report

    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("result.json")}
    assert run_cli(["sensitivity", "--jobs", "1", "--resume", out]) == 0
    assert {p: p.stat().st_mtime_ns for p in out.rglob("result.json")} == stamps

    # extended with a variant: only its runs are made, the recorded ones are kept
    added = '[ablations.spot]\nactions = "study_in_place"\n'
    more = design_file(tmp_path, path.read_text()[len(BASE) :] + added)
    assert run_cli(["sensitivity", "--config", more, "--jobs", "1", "--resume", out]) == 0
    again = {p: p.stat().st_mtime_ns for p in out.rglob("result.json")}
    assert {p: again[p] for p in stamps} == stamps and len(again) == len(stamps) + 2
    assert "[ablations.spot]" in (out / "sensitivity.toml").read_text()
    assert "| spot | actions = 'study_in_place' |" in (out / "report.md").read_text()


@pytest.mark.parametrize(
    "extra, message",
    [("", "drops the recorded variant 'q'"),
     ("[tuning.q]\nq_decay_fraction = 0.4\n", "changes the recorded variant 'q'")],
)  # fmt: skip
def test_extending_a_study_keeps_its_base_and_variants(tmp_path, extra, message):
    from study.sensitivity import extended_design

    recorded = read_design(design_file(tmp_path, "[tuning.q]\nq_decay_fraction = 0.3\n"))
    new = read_design(design_file(tmp_path, extra + "[tuning.n]\nneat_pop = 20\n"))
    with pytest.raises(ConfigFileError, match=re.escape(message)):
        extended_design(recorded, new, tmp_path / "sensitivity.toml")
    grown = read_design(design_file(tmp_path, "[tuning.q]\nq_decay_fraction = 0.3\n"
                                              "[tuning.n]\nneat_pop = 20\n"))  # fmt: skip
    assert [v.name for v in extended_design(recorded, grown, tmp_path).variants] == ["q", "n"]


def test_extending_a_study_refuses_another_base(tmp_path):
    from study.sensitivity import extended_design

    recorded = read_design(design_file(tmp_path, "[tuning.q]\nq_decay_fraction = 0.3\n"))
    path = design_file(tmp_path, "[tuning.q]\nq_decay_fraction = 0.3\n")
    path.write_text(path.read_text().replace("seeds = 1", "seeds = 2"))
    with pytest.raises(ConfigFileError, match="changes the base comparison"):
        extended_design(recorded, read_design(path), tmp_path / "sensitivity.toml")


@pytest.mark.slow
def test_each_learner_at_its_best_tuning_is_compared_on_those_runs():
    from study.presets import COMPARE_PRESETS

    preset = COMPARE_PRESETS["quick"]
    design = Design(read_design(DEFAULT_DESIGN).base,
                    [Variant("v", "tuning", {"q_alpha_end": 0.1}, preset),
                     Variant("n", "tuning", {"neat_pop": 9}, preset)])  # fmt: skip
    results = (synthetic("base", "neat", HIGH) + synthetic("base", "qlearn", LOW)
               + synthetic("v", "qlearn", [x + 0.1 for x in HIGH])
               + synthetic("n", "neat", [x - 0.5 for x in HIGH]))  # fmt: skip
    found = outcomes(design, results, ["m"], reps=300)
    best = best_tuned(found, results, ["m"], reps=300)
    (line,) = best_tuned_line(best)
    assert line.startswith("Each learner at its best tuning (NEAT: `base`, Q-learning: `v`;")
    assert best.study.picks == {"neat": "base", "qlearn": "v"}
    assert "Q-learning better" in line
    assert best.iqm["qlearn"].value > 0.95 and best.iqm["neat"].value > 0.9
