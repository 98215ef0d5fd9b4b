"""``study compare --config FILE``: every setting of a comparison in one TOML file.

A config file is one flat table. Its keys are those of ``CompareSettings`` (what is compared:
``preset``, ``seed``, ``tracks``, ``maps``, ``train_on``) and those of
``study.presets.ComparePreset`` (the budgets, tests and learning signals), each with its
field's name. A value is taken, from highest precedence to lowest, from

1. an option given on the command line (``--budget`` sets ``step_budget``: ``CLI_OPTIONS``),
2. the ``--config`` file,
3. the saved ``compare.toml`` of a resumed study,
4. the preset (``preset`` key or ``--preset``; ``quick`` by default), then the defaults.

A study records the result, every value, in ``<out>/compare.toml`` (``CompareConfig.to_toml``),
a file ``--config`` takes again. How many worker processes run it (``--jobs``, ``--executor``,
``--ray-address``) and where the report is copied (``--report-dir``) change no result: they are
command-line options only.
"""

from __future__ import annotations

import shlex
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import sim
from study.presets import COMPARE_BOUNDS, COMPARE_PRESETS, DEFAULT_PRESET, ComparePreset
from study.presets.config_files import (
    Bounds,
    ConfigFileError,
    check_value,
    convert_table,
    field_hints,
    read_toml,
    toml_lines,
)

TRACK_SETS = ("bundled", "challenge", "aspects")
"""The track sets ``tracks`` (``--tracks``) names: the bundled maps, the challenge set, or the
aspects set (one map aspect varied at a time)."""

Q_DECAY_OVER = ("budget", "episodes")
"""What Q-learning's ``q_decay_fraction`` is a fraction of: the step budget (environment
steps; equal steps for both learners) or the episode cap ``q_episodes`` (Table I's reading,
for a comparison at the study's own episode and generation counts)."""

CONFIG_NAME = "compare.toml"
"""The resolved config in a study folder, beside ``run.json``."""


@dataclass(frozen=True)
class CompareSettings:
    """What a comparison compares, beside its budgets (the ``ComparePreset``)."""

    #: the preset the budgets start from (``study/presets/<name>.toml``)
    preset: str = DEFAULT_PRESET
    seed: int = 0  #: the first seed: runs use ``seed`` .. ``seed + seeds - 1``
    tracks: str = "bundled"  #: the track set (``TRACK_SETS``)
    maps: str | tuple[str, ...] = "all"  #: bundled maps trained on: "all" or a list of names
    train_on: str | None = None  #: "each" map alone, or "rotate" through all (the set's default)
    #: each run draws its own figures (false: ``--no-run-figures``; the report draws its own)
    run_figures: bool = True


CLI_OPTIONS = {  # config key -> the `study compare` option (argparse dest) that sets it
    "preset": "preset",
    "seed": "seed",
    "tracks": "tracks",
    "maps": "maps",
    "train_on": "train_on",
    "seeds": "seeds",
    "step_budget": "budget",
    "test_episodes": "test_episodes",
    "neat_fitness": "neat_fitness",
    "q_reward": "q_reward",
    "run_figures": "figures",
}
"""The config keys that command-line options set, and those options' names."""

SETTINGS_BOUNDS = {"seed": Bounds(0)}


def config_hints() -> dict[str, Any]:
    """Every key a config file may hold, with its type, in the file's order."""
    settings, preset = field_hints(CompareSettings), field_hints(ComparePreset)
    shared = settings.keys() & preset.keys()
    if shared:  # one flat table: a name may mean one thing only
        raise TypeError(f"CompareSettings and ComparePreset both have {sorted(shared)}")
    return {**settings, **preset}


def key_choices() -> dict[str, tuple[str, ...]]:
    """The allowed words of the string keys."""
    from sim.actions import ACTION_SETS
    from sim.rewards import REWARDS
    from study.neat_fitness import FITNESS_FUNCTIONS

    return {
        "preset": tuple(COMPARE_PRESETS),
        "tracks": TRACK_SETS,
        "train_on": ("each", "rotate"),
        "neat_fitness": tuple(FITNESS_FUNCTIONS),
        "q_reward": tuple(sorted(REWARDS)),
        "q_decay_over": Q_DECAY_OVER,
        "actions": tuple(ACTION_SETS),
    }


@dataclass(frozen=True)
class CompareConfig:
    """A comparison's every setting: what is compared and its budgets."""

    settings: CompareSettings
    preset: ComparePreset

    def values(self) -> dict[str, Any]:
        """Key -> value, as in the file: the settings' keys, then the preset's."""
        return {**asdict(self.settings), **asdict(self.preset)}

    def to_toml(self, command: str = "") -> str:
        """The config as a TOML file ``--config`` reads back to the same config."""
        values = self.values()
        settings = {k: values.pop(k) for k in asdict(self.settings)}
        head = [
            "# The resolved settings of a `study compare` run: every value it ran with.",
            "# `study compare --config compare.toml --out NEW` runs the same comparison again.",
        ]
        if command:
            head.append(f"# made with: {command}")
        return "\n".join(
            [*head, "", "# what is compared", *toml_lines(settings), "",
             "# budgets, tests and learning signals (study.presets.ComparePreset)",
             *toml_lines(values), ""]
        )  # fmt: skip


def read_config_file(path: str | Path) -> dict[str, Any]:
    """A config file's keys and values, each checked (type, range, choices).

    Raises:
        ConfigFileError: naming the file and the key: an unknown key (with the closest known
            one), a wrong type or an out-of-range value; or the file's TOML error and line.
    """
    return check_config_table(read_toml(path), str(path))


def check_config_table(table: Mapping[str, Any], source: str) -> dict[str, Any]:
    """A config table's keys and values, each checked (type, range, choices; map names),
    errors naming ``source`` and the key (``read_config_file``, and the tables of a
    ``study sensitivity`` design)."""
    table = convert_table(table, config_hints(), source,
                          {**SETTINGS_BOUNDS, **COMPARE_BOUNDS}, key_choices())  # fmt: skip
    if "maps" in table:
        table["maps"] = normalize_maps(table["maps"], source)
        check_map_names(table["maps"], source)
    return table


def check_map_names(maps: str | tuple[str, ...], source: str) -> None:
    """Every name of ``maps`` names a track (``sim.load_track``), else a ``ConfigFileError``."""
    for name in () if maps == "all" else maps:
        try:
            sim.load_track(name)
        except sim.TrackError as exc:
            raise ConfigFileError(f"{source}: maps: {exc}") from None


def normalize_maps(value: str | tuple[str, ...], source: str) -> str | tuple[str, ...]:
    """``"all"``, or the names (a list, or one comma-separated string), each once, in order."""
    if value == "all":
        return value
    names = value.split(",") if isinstance(value, str) else value
    chosen = tuple(dict.fromkeys(n.strip() for n in names if n.strip()))
    if not chosen:
        raise ConfigFileError(
            f"{source}: maps names no map; give 'all' or some of: {', '.join(sim.list_tracks())}"
        )
    return chosen


def cli_values(args) -> dict[str, Any]:
    """The config keys the command line set (options left out are None in ``args``)."""
    values = {key: getattr(args, opt, None) for key, opt in CLI_OPTIONS.items()}
    values = {key: value for key, value in values.items() if value is not None}
    hints, choices = config_hints(), key_choices()
    for key, value in values.items():  # argparse checked the types; the words are ours
        option = "--" + CLI_OPTIONS[key].replace("_", "-")
        values[key] = check_value(key, value, hints[key], option, choices=choices)
    if "maps" in values:
        values["maps"] = normalize_maps(values["maps"], "--maps")
    return values


def command_config(args) -> CompareConfig:
    """The config a ``study compare`` command line gives (``args``, argparse's): its options
    over its ``--config`` file over, with ``--resume``, the study's saved ``compare.toml``
    (``resolve_config``). ``args`` is filled in from the resumed study's ``run.json``
    (``study.runs.apply_resume``); a study folder made before ``compare.toml`` existed is
    resolved from those recorded options, as it always was."""
    from study.runs import apply_resume

    given = cli_values(args)  # before a resumed run's recorded options fill in the rest
    config_file = getattr(args, "config", None)
    args = apply_resume(args)
    saved = args.resume / CONFIG_NAME if args.resume is not None else None
    if saved is not None and not saved.is_file():  # a study folder made before compare.toml
        saved, given = None, cli_values(args)  # its run.json's options
        config_file = config_file or getattr(args, "config", None)
    return resolve_config(given, config_file, saved)


def resolve_config(
    cli: Mapping[str, Any],
    config_file: str | Path | None = None,
    saved: str | Path | None = None,
) -> CompareConfig:
    """The comparison's config: ``cli`` (keys the command line set) over ``config_file`` over
    the ``saved`` config of a resumed study over the preset over the defaults.

    Raises:
        ConfigFileError: a bad ``config_file`` or ``saved`` file (naming it and the key).
    """
    layers = [read_config_file(path) for path in (saved, config_file) if path is not None]
    layers.append(dict(cli))
    named = (layer["preset"] for layer in reversed(layers) if "preset" in layer)
    name = next(named, DEFAULT_PRESET)
    values = {**asdict(CompareSettings()), **asdict(COMPARE_PRESETS[name])}
    for layer in layers:
        values.update(layer)
    values["preset"] = name
    settings = {f.name: values.pop(f.name) for f in fields(CompareSettings)}
    preset = ComparePreset(**values)
    check_schedules(preset, " over ".join(map(str, [p for p in (config_file, saved) if p])))
    return CompareConfig(CompareSettings(**settings), preset)


def check_schedules(preset: ComparePreset, source: str = "") -> None:
    """Each Q-learning schedule decays: its floor (``q_*_end``) does not exceed its start,
    else a ``ConfigFileError`` naming both keys (found before any run starts, not in a
    worker)."""
    for name in ("epsilon", "alpha"):
        start, end = getattr(preset, f"q_{name}_start"), getattr(preset, f"q_{name}_end")
        if end > start:
            where = f"{source}: " if source else ""
            raise ConfigFileError(
                f"{where}q_{name}_end ({end:g}) must not exceed q_{name}_start ({start:g})"
            )


def with_tracks(config: CompareConfig, maps: list[str], rotate: bool) -> CompareConfig:
    """``config`` with the training tracks and the training plan the track set resolved to."""
    settings = replace(config.settings, maps=tuple(maps), train_on="rotate" if rotate else "each")
    return replace(config, settings=settings)


def first_difference(saved: CompareConfig, new: CompareConfig) -> tuple[str, Any, Any] | None:
    """The first key (in file order) whose value differs, with the saved and the new value."""
    old, now = saved.values(), new.values()
    for key in dict.fromkeys([*old, *now]):
        if old.get(key) != now.get(key):
            return key, old.get(key), now.get(key)
    return None


def command_line(argv: list[str]) -> str:
    """``study <argv>`` as one shell command (arguments quoted where the shell needs it)."""
    return shlex.join(["study", *map(str, argv)])
