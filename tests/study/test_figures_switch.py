"""``--no-figures`` (``study qlearn``, ``study neat``) and ``--no-run-figures`` (``study
compare``, config key ``run_figures``) leave out the runs' PNG figures and nothing else; a
resumed run keeps the choice it started with."""

import json

import pytest

from tests.study.budgets import TINY_COMPARE

pytestmark = pytest.mark.slow  # end-to-end runs

NEAT = ["neat", "--pop", "6", "--max-steps", "80", "--test-episodes", "1", "--seed", "1"]
QLEARN = ["qlearn", "--episodes", "6", "--max-steps", "80", "--test-episodes", "1", "--seed", "1"]


def files(folder):
    return {str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file()}


def untimed_summary(folder):
    summary = json.loads((folder / "summary.json").read_text())
    return {k: v for k, v in summary.items() if "seconds" not in k}


@pytest.mark.parametrize(
    ("argv", "same"),
    [(NEAT + ["--generations", "2"], "best_genome.json"), (QLEARN, "train.csv")],
    ids=["neat", "qlearn"],
)
def test_no_figures_leaves_out_the_pngs_and_nothing_else(argv, same, tmp_path, run_cli):
    drawn, bare = tmp_path / "drawn", tmp_path / "bare"
    assert run_cli([*argv, "--out", drawn]) == 0
    assert run_cli([*argv, "--no-figures", "--out", bare]) == 0
    pngs = {name for name in files(drawn) if name.endswith(".png")}
    assert pngs and files(bare) == files(drawn) - pngs
    assert untimed_summary(bare) == untimed_summary(drawn)
    assert (bare / same).read_bytes() == (drawn / same).read_bytes()


def test_a_resumed_run_keeps_drawing_no_figures(tmp_path, run_cli):
    out = tmp_path / "run"
    assert run_cli([*NEAT, "--generations", "1", "--no-figures", "--out", out]) == 0
    assert run_cli(["neat", "--resume", out, "--generations", "2"]) == 0
    assert json.loads((out / "summary.json").read_text())["generations"] == 2
    assert not list(out.glob("*.png"))


def test_no_run_figures_leaves_out_the_runs_figures_not_the_reports(tmp_path, run_cli):
    """The option and the config key resolve to the same config (the default draws), so one
    study, with the key, checks what both leave out."""
    from study.cli import build_parser
    from study.compare_config import command_config

    bare, keyed = tmp_path / "bare.toml", tmp_path / "keyed.toml"
    bare.write_text(TINY_COMPARE.replace("run_figures = false\n", ""))
    keyed.write_text(TINY_COMPARE)
    assert "run_figures" in TINY_COMPARE and "run_figures" not in bare.read_text()
    parse = build_parser().parse_args
    by_option = command_config(parse(["compare", "--config", str(bare), "--no-run-figures"]))
    assert by_option == command_config(parse(["compare", "--config", str(keyed)]))
    assert by_option.settings.run_figures is False
    assert command_config(parse(["compare", "--config", str(bare)])).settings.run_figures

    out = tmp_path / "cmp"
    assert run_cli(["compare", "--config", keyed, "--jobs", 1, "--out", out]) == 0
    runs = sorted((out / "runs").iterdir())
    assert len(runs) == 2 and all((run / "result.json").is_file() for run in runs)
    assert not list((out / "runs").rglob("*.png"))
    assert (out / "fig_score.png").is_file() and "fig_score.png" in (out / "report.md").read_text()
    assert "run_figures = false" in (out / "compare.toml").read_text()
