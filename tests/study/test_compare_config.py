"""``study compare``'s settings: the shipped presets, ``--config`` files and their precedence.

The committed reports under ``docs/`` each state the command that made them and the settings
table it ran with: they are the oracle that the presets have not moved."""

import re
import shlex
from dataclasses import asdict, replace
from pathlib import Path

import pytest

from study.cli import build_parser
from study.presets import COMPARE_PRESETS, ComparePreset

ROOT = Path(__file__).resolve().parents[2]
COMMITTED_REPORTS = sorted(
    p for p in ROOT.glob("docs/report*/report.md") if "made with `study compare" in p.read_text()
)
SENSITIVITY_REPORTS = sorted(
    p for p in ROOT.glob("docs/report*/report.md") if "`study sensitivity" in p.read_text()
)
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


def setting_defaults() -> dict[str, str]:
    """The default of every config key that has one, as a report's table writes it."""
    from dataclasses import MISSING, fields

    from study.compare_config import CompareSettings

    both = [*fields(CompareSettings), *fields(ComparePreset)]
    return {f.name: str(f.default) for f in both if f.default is not MISSING}


def test_the_committed_reports_are_there_to_check_against():
    assert len(COMMITTED_REPORTS) >= 3 and SENSITIVITY_REPORTS


@pytest.mark.parametrize("report", SENSITIVITY_REPORTS, ids=lambda p: p.parent.name)
@pytest.mark.slow
def test_each_committed_sensitivity_report_states_its_designs_base(report):
    """A committed sensitivity report made by the shipped design (``study sensitivity``
    without ``--config``, or extended to it with ``--resume DIR --config`` the shipped file):
    its base's settings table is the shipped design's base, resolved, and it has a row for
    every variant of the shipped design."""
    from study.sensitivity import DEFAULT_DESIGN, read_design

    text = report.read_text(encoding="utf-8")
    argv = shlex.split(re.search(r"made with `study (sensitivity[^`]*)`", text).group(1))
    if "--config" in argv:
        assert argv[argv.index("--config") + 1].endswith("study/presets/sensitivity.toml")
    section = text.split("## Settings of the base", 1)[1].split("\n## ", 1)[0]
    rows = dict(re.findall(r"^\| (\w+) \| ([^|]+) \|$", section, flags=re.MULTILINE))
    rows.pop("key")
    base = {k: str(v) for k, v in read_design(DEFAULT_DESIGN).base.values().items()}
    added = {k: base[k] for k in base.keys() - rows.keys()}  # keys added since it was made
    assert added == {k: v for k, v in setting_defaults().items() if k in added}
    assert rows == {k: v for k, v in base.items() if k in rows}
    for name in [v.name for v in read_design(DEFAULT_DESIGN).variants]:
        assert f"| {name} |" in text  # every variant of the design has its row


@pytest.mark.parametrize("report", COMMITTED_REPORTS, ids=lambda p: p.parent.name)
def test_each_committed_report_is_remade_by_its_command(report):
    """The preset its command names, with the command's overrides, is the report's table (on
    the settings the table lists: a field added after the report was made is not in it)."""
    import tomllib

    argv, table = stated_command_and_settings(report)
    args = build_parser().parse_args(argv)
    given = {field: getattr(args, flag) for flag, field in FLAG_FIELDS.items()}
    filed = tomllib.loads((ROOT / args.config).read_text()) if args.config else {}
    preset = COMPARE_PRESETS[args.preset or filed.get("preset", "quick")]
    fields_of = asdict(preset)
    preset = replace(
        preset,
        **{k: type(fields_of[k])(v) for k, v in filed.items() if k in fields_of},
        **{k: v for k, v in given.items() if v is not None},
    )
    assert set(table) <= set(asdict(preset)) and len(table) >= 14
    assert {k: str(v) for k, v in asdict(preset).items() if k in table} == table


@pytest.mark.parametrize("name", sorted(COMPARE_PRESETS))
def test_each_preset_is_read_from_its_shipped_toml_file_in_field_order(name):
    """The file sets every field without a default, in the dataclass's order (a field added
    with a default may be left out: the preset then takes the default)."""
    from dataclasses import MISSING, fields

    from study.presets import PRESETS_DIR, load_compare_preset
    from study.presets.config_files import read_toml

    path = PRESETS_DIR / f"{name}.toml"
    assert load_compare_preset(path) == COMPARE_PRESETS[name]
    order = [f.name for f in fields(COMPARE_PRESETS[name])]
    keys = list(read_toml(path))
    assert keys == [k for k in order if k in keys]
    assert {f.name for f in fields(COMPARE_PRESETS[name]) if f.default is MISSING} <= set(keys)


def test_a_preset_file_missing_a_required_field_is_refused(tmp_path):
    from study.presets import PRESETS_DIR, load_compare_preset

    text = (PRESETS_DIR / "quick.toml").read_text(encoding="utf-8")
    path = write(tmp_path / "p.toml", "\n".join(line for line in text.splitlines()
                                               if not line.startswith("neat_pop ")))  # fmt: skip
    with pytest.raises(ValueError, match=f"{re.escape(str(path))}: missing key\\(s\\) neat_pop"):
        load_compare_preset(path)


def test_the_package_data_ships_the_toml_presets():
    from study.presets.config_files import read_toml

    data = read_toml(ROOT / "pyproject.toml")["tool"]["setuptools"]["package-data"]
    assert "*.toml" in data["study.presets"]


# -- config files: reading, writing, precedence ------------------------------------------------


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def compare_args(*argv):
    """The parsed options of ``study compare ARGV``."""
    return build_parser().parse_args(["compare", *map(str, argv)])


@pytest.mark.parametrize("report", COMMITTED_REPORTS, ids=lambda p: p.parent.name)
def test_the_config_resolver_remakes_each_committed_reports_settings(report):
    from study.compare_config import cli_values, resolve_config

    argv, table = stated_command_and_settings(report)
    args = build_parser().parse_args(argv)
    config = resolve_config(cli_values(args), ROOT / args.config if args.config else None)
    stated = {k: str(v) for k, v in asdict(config.preset).items() if k in table}
    assert set(table) <= set(asdict(config.preset)) and stated == table


@pytest.mark.slow
def test_a_resolved_config_round_trips_through_its_toml_file(tmp_path):
    """Every value changed from its default, written, read back: the same config."""
    from study.compare_config import CompareConfig, CompareSettings, resolve_config

    preset = replace(
        COMPARE_PRESETS["paper"], seeds=3, step_budget=12_345, test_episodes=4, cross_episodes=2,
        jitter=2.5, max_steps=321, neat_pop=17, neat_max_generations=9, q_episodes=77,
        q_decay_fraction=0.25, neat_fitness="distance", q_reward="flat_crash", laps=2,
        validation_episodes=3, curve_points=4, curve_first=0.05, curve_episodes=2,
        q_decay_over="budget", q_epsilon_start=0.7, q_epsilon_end=0.01, q_alpha_start=0.6,
        q_alpha_end=0.2,
        neat_node_prob=0.1, neat_conn_prob=0.3,
        actions="three",
    )  # fmt: skip
    settings = CompareSettings(preset="paper", seed=4, tracks="bundled",
                               maps=("map2_curves", "map1_loop"), train_on="rotate")  # fmt: skip
    config = CompareConfig(settings, preset)
    assert all(v != getattr(COMPARE_PRESETS["paper"], k) for k, v in asdict(preset).items())
    path = write(tmp_path / "c.toml", config.to_toml("study compare --out 'a b'"))
    assert resolve_config({}, path) == config
    assert resolve_config({}, saved=path) == config


def test_the_default_config_round_trips_with_its_unset_train_on(tmp_path):
    """TOML has no null: an unset value is written as a comment and read back unset."""
    from study.compare_config import CompareConfig, CompareSettings, resolve_config

    config = CompareConfig(CompareSettings(), COMPARE_PRESETS["quick"])
    text = config.to_toml()
    assert "# train_on: not set" in text
    assert resolve_config({}, write(tmp_path / "c.toml", text)) == config == resolve_config({})


def test_a_bad_word_on_the_command_line_names_the_option(tmp_path, capsys, run_cli):
    out = tmp_path / "o"
    assert run_cli(["compare", "--neat-fitness", "speed", "--out", out]) == 2
    assert "--neat-fitness: neat_fitness must be one of" in capsys.readouterr().err
    assert not out.exists()


def test_command_line_beats_the_file_which_beats_the_preset(tmp_path):
    from study.compare_config import cli_values, resolve_config

    path = write(tmp_path / "c.toml", 'preset = "paper"\nstep_budget = 111\ntest_episodes = 7\n')
    config = resolve_config(cli_values(compare_args("--budget", 222)), path)
    paper = COMPARE_PRESETS["paper"]
    assert config.preset.step_budget == 222  # the command line
    assert config.preset.test_episodes == 7  # the file
    assert (config.preset.neat_pop, config.preset.q_reward) == (paper.neat_pop, paper.q_reward)
    assert config.settings.preset == "paper"
    quick = resolve_config(cli_values(compare_args("--preset", "quick")), path)
    assert quick.settings.preset == "quick"
    assert quick.preset == replace(COMPARE_PRESETS["quick"], step_budget=111, test_episodes=7)


def test_a_shipped_preset_file_is_a_config_file_that_gives_that_preset():
    from study.compare_config import resolve_config
    from study.presets import PRESETS_DIR

    assert resolve_config({}, PRESETS_DIR / "paper.toml").preset == COMPARE_PRESETS["paper"]


@pytest.mark.slow
def test_the_example_config_loads_and_says_what_it_changes():
    from study.compare_config import read_config_file, resolve_config

    path = ROOT / "examples" / "compare_small.toml"
    table = read_config_file(path)
    config = resolve_config({}, path)
    assert table["step_budget"] == config.preset.step_budget < COMPARE_PRESETS["quick"].step_budget
    assert config.settings.maps == tuple(table["maps"])
    for key, value in table.items():
        assert config.values()[key] == value


def test_a_field_added_to_compare_preset_is_settable_from_a_file(tmp_path, monkeypatch):
    """The loader knows no field by name: a new field (with a default) is a key at once."""
    from dataclasses import field, make_dataclass

    import study.compare_config as compare_config
    from study.presets import ComparePreset

    extended = make_dataclass(
        "ExtendedPreset",
        [("eval_points", tuple[int, ...], field(default=())), ("final_agent", str, "last")],
        bases=(ComparePreset,),
        frozen=True,
    )
    monkeypatch.setattr(compare_config, "ComparePreset", extended)
    monkeypatch.setattr(compare_config, "COMPARE_PRESETS",
                        {k: extended(**asdict(v)) for k, v in COMPARE_PRESETS.items()})  # fmt: skip
    path = write(tmp_path / "c.toml", 'eval_points = [1000, 5000]\nfinal_agent = "best"\n')
    config = compare_config.resolve_config({}, path)
    assert (config.preset.eval_points, config.preset.final_agent) == ((1000, 5000), "best")
    again = write(tmp_path / "again.toml", config.to_toml())
    assert compare_config.resolve_config({}, again) == config
    bad = write(tmp_path / "bad.toml", "eval_points = [1000, 'x']\n")
    with pytest.raises(ValueError, match="eval_points must be an array of integers"):
        compare_config.resolve_config({}, bad)


BAD_FILES = [  # file text, what the message must say besides the file's name
    ("neat_popp = 12\n", ["unknown key 'neat_popp'", "did you mean 'neat_pop'", "known keys: "]),
    ("[budget]\nseeds = 2\n", ["unknown key 'budget'", "flat keys"]),
    ('neat_pop = "fifty"\n', ["neat_pop must be an integer", "got 'fifty' (a string)"]),
    ("jitter = true\n", ["jitter must be a finite number", "got True (a boolean)"]),
    ('maps = [1, 2]\n', ["maps must be a string or an array of strings", "got [1, 2]"]),
    ("neat_pop = 1\n", ["neat_pop must be at least 2", "got 1"]),
    ("q_decay_fraction = 1.5\n", ["q_decay_fraction must be in (0, 1]", "got 1.5"]),
    ("seed = -1\n", ["seed must be at least 0", "got -1"]),
    ('q_reward = "speed"\n', ["q_reward must be one of", "'progress'", "got 'speed'"]),
    ('tracks = "moon"\n', ["tracks must be one of 'bundled', 'challenge'", "got 'moon'"]),
    ('maps = ["map1_loop", "nomap"]\n', ["maps: unknown track 'nomap'"]),
    ("seeds = 2\nneat_pop = \n", ["line 2, column 12", "not valid TOML"]),
    ('seeds = 2\n\nmaps = ["a",\n', ["line 3 (the end of the file)", "not valid TOML"]),
]  # fmt: skip


@pytest.mark.parametrize("text, needles", BAD_FILES, ids=[t.split()[0] for t, _ in BAD_FILES])
def test_a_bad_config_file_is_refused_naming_file_key_and_value(
    text, needles, tmp_path, capsys, run_cli
):
    path = write(tmp_path / "bad.toml", text)
    out = tmp_path / "out"
    assert run_cli(["compare", "--config", path, "--jobs", 1, "--out", out]) == 2
    err = capsys.readouterr().err
    assert f"{path}: " in err
    for needle in needles:
        assert needle in err
    assert not out.exists()


def test_a_missing_config_file_is_named(tmp_path, capsys, run_cli):
    missing = tmp_path / "nothere.toml"
    assert run_cli(["compare", "--config", missing, "--out", tmp_path / "o"]) == 2
    assert f"{missing}: no such file" in capsys.readouterr().err


# -- end to end: `study compare --config`, its record, its report and --resume -----------------

TINY = """\
# one map, one seed, a tiny budget
maps = ["map1_loop"]
seeds = 1
step_budget = 3000
test_episodes = 2
cross_episodes = 1
neat_pop = 10
max_steps = 300
run_figures = false
"""


@pytest.fixture(scope="module")
def configured(tmp_path_factory, run_cli):
    """A finished ``study compare --config tiny.toml --budget 2500`` (the option wins)."""
    folder = tmp_path_factory.mktemp("configured")
    path = write(folder / "tiny.toml", TINY)
    out = folder / "cmp"
    argv = ["compare", "--config", path, "--budget", 2500, "--jobs", 1, "--out", out]
    assert run_cli(argv) == 0
    return out, path, [str(a) for a in argv]


@pytest.mark.slow
def test_the_study_records_its_resolved_config_and_command(configured, read_json):
    from study.compare_config import cli_values, read_config_file, resolve_config, with_tracks

    out, path, argv = configured
    recorded = resolve_config({}, out / "compare.toml")
    given = resolve_config(cli_values(compare_args("--budget", 2500)), path)
    assert recorded == with_tracks(given, ["map1_loop"], rotate=False)
    assert recorded.preset.step_budget == 2500 and recorded.preset.neat_pop == 10
    assert set(read_config_file(out / "compare.toml")) == set(recorded.values())  # every key
    info = read_json(out / "run.json")
    assert info["argv"] == argv
    assert f"# made with: {shlex.join(['study', *argv])}" in (out / "compare.toml").read_text()
    for r in read_json(out / "results.json"):
        assert 2500 <= r["env_steps"] < 2500 + 300


@pytest.mark.slow
def test_the_report_and_a_rebuilt_report_quote_the_resolved_config(configured, tmp_path, run_cli):
    out, _, _ = configured
    quoted = "```toml\n" + (out / "compare.toml").read_text(encoding="utf-8") + "```"
    assert quoted in (out / "report.md").read_text(encoding="utf-8")
    assert run_cli(["report", out, "--out", tmp_path / "again"]) == 0
    assert quoted in (tmp_path / "again" / "report.md").read_text(encoding="utf-8")


@pytest.mark.slow
@pytest.mark.parametrize(
    "change, key",
    [(["--budget", 9999], "step_budget"), (["--config", "OTHER"], "neat_pop"),
     (["--preset", "paper"], "preset"), (["--maps", "map2_curves"], "maps")],
)  # fmt: skip
def test_resume_with_another_config_is_refused_naming_the_key(
    configured, change, key, tmp_path, capsys, folder_state, run_cli
):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(configured[0], copy)
    other = write(tmp_path / "other.toml", "neat_pop = 12\n")
    change = [other if a == "OTHER" else a for a in change]
    before = folder_state(copy)
    assert run_cli(["compare", *change, "--jobs", 1, "--resume", copy]) == 2
    assert f"{key} would change from " in capsys.readouterr().err
    assert folder_state(copy) == before


@pytest.mark.slow
def test_bare_resume_keeps_the_config_and_an_old_folder_resumes_as_before(
    configured, tmp_path, read_json, run_cli
):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(configured[0], copy)
    config = (copy / "compare.toml").read_text()
    results = read_json(copy / "results.json")
    assert run_cli(["compare", "--jobs", 1, "--resume", copy]) == 0
    assert (copy / "compare.toml").read_text() == config
    assert read_json(copy / "results.json") == results
    (copy / "compare.toml").unlink()  # a study folder made before compare.toml existed
    assert run_cli(["compare", "--jobs", 1, "--resume", copy]) == 0
    assert read_json(copy / "results.json") == results
    assert not (copy / "compare.toml").exists()
    assert "How this report was made" not in (copy / "report.md").read_text()
    assert run_cli(["compare", "--budget", 9999, "--jobs", 1, "--resume", copy]) == 2


def test_a_schedule_floor_above_its_start_is_refused_before_any_run(tmp_path):
    """The floor of a decaying schedule above its start would fail in a worker (QConfig
    refuses it): the config names both keys at once."""
    from study.compare_config import resolve_config
    from study.presets.config_files import ConfigFileError

    path = write(tmp_path / "c.toml", "q_epsilon_start = 0.1\nq_epsilon_end = 0.2\n")
    with pytest.raises(ConfigFileError, match=r"c\.toml: q_epsilon_end \(0\.2\) must not exceed "
                       r"q_epsilon_start \(0\.1\)"):  # fmt: skip
        resolve_config({}, path)
    with pytest.raises(ConfigFileError, match="q_alpha_end"):
        resolve_config({}, write(tmp_path / "d.toml", "q_alpha_end = 0.9\n"))


@pytest.mark.slow
def test_q_schedules_can_decay_over_the_episode_cap_instead_of_the_budget(tmp_path, run_cli):
    """``q_decay_over = "episodes"``: the floors come at ``q_decay_fraction`` of ``q_episodes``
    (Table I's reading), although the step budget is far from spent."""
    from qlearn import QLearner

    path = write(tmp_path / "c.toml", 'maps = ["map1_loop"]\nseeds = 1\nstep_budget = 10000000\n'
                 "q_episodes = 6\nneat_max_generations = 1\nneat_pop = 4\nmax_steps = 200\n"
                 "test_episodes = 1\ncurve_points = 1\nvalidation_episodes = 1\n"
                 'q_decay_over = "episodes"\nq_decay_fraction = 0.5\n'
                 "run_figures = false\n")  # fmt: skip
    assert run_cli(["compare", "--config", path, "--jobs", 1, "--out", tmp_path / "o"]) == 0
    learner = QLearner.load(tmp_path / "o" / "runs" / "qlearn-map1_loop-s0" / "qtable.npz")
    assert learner.episodes_trained == 6
    assert (learner.epsilon, learner.alpha) == (0.001, 0.4)  # Table I's floors, reached
    qconfig = learner.metadata["qconfig"]
    assert (qconfig["decay_steps"], qconfig["decay_fraction"]) == (0, 0.5)
    with pytest.raises(Exception, match="q_decay_over"):
        from study.compare_config import read_config_file

        read_config_file(write(tmp_path / "d.toml", 'q_decay_over = "steps"\n'))


@pytest.mark.parametrize("path", sorted((Path(__file__).parents[2] / "examples").glob("*.toml")),
                         ids=lambda p: p.name)  # fmt: skip
def test_every_example_config_file_resolves_and_says_how_to_run_it(path):
    from study.compare_config import resolve_config

    assert resolve_config({}, path).preset.seeds >= 1
    assert "study compare --config examples/" + path.name in path.read_text()


def test_table_i_s_episode_length_is_one_number_everywhere():
    """Table I's 2000 steps per episode is written in ``sim`` (``MAX_STEPS``), in ``qlearn``
    (``QConfig``, which may not import sim) and in the shipped compare presets: they agree."""
    from qlearn import QConfig
    from sim import MAX_STEPS

    assert QConfig().max_steps == MAX_STEPS
    assert {p.max_steps for p in COMPARE_PRESETS.values()} == {MAX_STEPS}
