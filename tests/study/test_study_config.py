"""``study compare``'s settings: the shipped presets, ``--config`` files and their precedence.

The committed reports under ``docs/`` each state the command that made them and the settings
table it ran with: they are the oracle that the presets have not moved."""

import re
import shlex
from dataclasses import asdict, replace
from pathlib import Path

import pytest

from study.cli import build_parser
from study.presets import COMPARE_PRESETS

ROOT = Path(__file__).resolve().parents[2]
COMMITTED_REPORTS = sorted(ROOT.glob("docs/report*/report.md"))
FLAG_FIELDS = {  # the `study compare` options that set a ComparePreset field
    "seeds": "seeds",
    "budget": "step_budget",
    "test_episodes": "test_episodes",
    "neat_fitness": "neat_fitness",
    "q_reward": "q_reward",
}


def stated_command_and_settings(report: Path) -> tuple[list[str], dict[str, str]]:
    """The command a committed report says made it, and its Settings table (key -> cell)."""
    text = report.read_text(encoding="utf-8")
    command = re.search(r"made with `study ([^`]+)`", text).group(1)
    section = text.split("## Settings", 1)[1].split("\n## ", 1)[0]
    rows = re.findall(r"^\| (\w+) \| ([^|]+) \|$", section, flags=re.MULTILINE)
    return shlex.split(command), {k: v.strip() for k, v in rows if k != "setting"}


def test_the_committed_reports_are_there_to_check_against():
    assert len(COMMITTED_REPORTS) >= 3


@pytest.mark.parametrize("report", COMMITTED_REPORTS, ids=lambda p: p.parent.name)
def test_each_committed_report_is_remade_by_its_command(report):
    """The preset its command names, with the command's overrides, is the report's table."""
    argv, table = stated_command_and_settings(report)
    args = build_parser().parse_args(argv)
    given = {field: getattr(args, flag) for flag, field in FLAG_FIELDS.items()}
    preset = replace(
        COMPARE_PRESETS[args.preset or "quick"],
        **{k: v for k, v in given.items() if v is not None},
    )
    assert {k: str(v) for k, v in asdict(preset).items()} == table


@pytest.mark.parametrize("name", sorted(COMPARE_PRESETS))
def test_each_preset_is_read_from_its_shipped_toml_file_which_sets_every_field(name):
    from dataclasses import fields

    from study.presets import PRESETS_DIR, load_compare_preset
    from study.presets.config_files import read_toml

    path = PRESETS_DIR / f"{name}.toml"
    assert load_compare_preset(path) == COMPARE_PRESETS[name]
    assert list(read_toml(path)) == [f.name for f in fields(COMPARE_PRESETS[name])]


def test_the_package_data_ships_the_toml_presets():
    from study.presets.config_files import read_toml

    data = read_toml(ROOT / "pyproject.toml")["tool"]["setuptools"]["package-data"]
    assert "*.toml" in data["study.presets"]
