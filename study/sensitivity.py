"""``study sensitivity``: does the comparison's conclusion depend on tuning, or on a reading?

Henderson et al. (2018), "Deep RL that Matters", show that a comparison of learners can turn
on hyper-parameters and on details of the task. This command runs a *design*: a base
comparison (any ``study compare`` config: preset, maps, seeds, budgets) and named *variants*,
each a few config keys changed over the base, in two groups:

- ``tuning``: each learner's most influential hyper-parameters (Q-learning's epsilon and alpha
  schedules, NEAT's population size and mutation rates). The report counts the alternative
  settings of each learner and says whether both got the same tuning budget;
- ``ablations``: the readings of the study that a reader could dispute (the rewards, the
  fitness, the action set).

A variant that changes only Q-learning's keys (``q_*``) reruns only Q-learning and is compared
with the base's NEAT runs, and the other way round for ``neat_*`` keys; any other key (the
budget, the action set) reruns both learners. Every comparison is summarised as the base
report summarises a set of tracks (``study.stats``): IQM per learner with its 95 %
stratified-bootstrap CI, the difference of means NEAT - Q-learning with its CI and the verdict
it supports, and the verdict per map. The conclusion says in how many variants the base's
verdict holds, and which variants change it.

Runs go to ``<out>/<study>/runs/<learner>-<map>-s<seed>/`` (``base`` or the variant's name),
made by ``study.compare.run_one`` exactly as in a comparison, so ``--resume`` skips every
finished run. The design, resolved, is recorded in ``<out>/sensitivity.toml``.

Implements: the statistics-and-report issue, "a small sensitivity check: each learner with
2-3 alternative settings of its most influential hyper-parameters on two maps; give both
learners the same tuning budget", and its fairness checks (rewards, action sets, schedules).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from study.compare_config import (
    CompareConfig,
    CompareSettings,
    check_config_table,
    check_schedules,
    resolve_config,
)
from study.executors import Executor, LocalExecutor, default_workers
from study.presets import ComparePreset, learners_of
from study.presets.config_files import ConfigFileError, read_toml, toml_lines
from study.report import LABEL
from study.runs import safe_name

DESIGN_NAME = "sensitivity.toml"
"""The resolved design in a sensitivity folder, beside ``run.json``."""

DEFAULT_DESIGN = Path(__file__).parent / "presets" / "sensitivity.toml"
"""The design ``study sensitivity`` runs without ``--config``."""

GROUPS = ("tuning", "ablations")
"""The groups of variants of a design file, each a table of named variants."""


@dataclass(frozen=True)
class Variant:
    """One comparison of a design: the base's config with ``changes``.

    Attributes:
        name: the variant's name (its folder under the study's ``--out``).
        group: ``"base"``, or the group of the design file it came from (``GROUPS``).
        changes: the config keys it changes, with their values.
        preset: the base's budgets with the changes applied.
        picks: for the comparison of both learners at their best tuning (``best_tuned``),
            the study each learner's runs come from; empty otherwise.
    """

    name: str
    group: str
    changes: dict[str, Any]
    preset: ComparePreset
    picks: dict[str, str] = field(default_factory=dict)

    @property
    def learners(self) -> tuple[str, ...]:
        """The learners whose runs the changes touch (``learners_of``)."""
        return learners_of(self.changes) if self.group != "base" else ("qlearn", "neat")

    def describe(self) -> str:
        """The changes in words: ``q_decay_fraction = 0.3, q_alpha_end = 0.1``."""
        return ", ".join(f"{k} = {v!r}" for k, v in self.changes.items()) or "the base settings"


@dataclass(frozen=True)
class Design:
    """A sensitivity study: the base comparison and its variants (base first)."""

    base: CompareConfig
    variants: list[Variant] = field(default_factory=list)

    @property
    def studies(self) -> list[Variant]:
        """The base as a variant without changes, then the variants."""
        return [Variant("base", "base", {}, self.base.preset), *self.variants]

    def to_toml(self, command: str = "") -> str:
        """The design as a file ``--config`` reads back to the same design: the base with
        every value resolved, then each group's variants."""
        head = [
            "# The resolved design of a `study sensitivity` run: the base comparison (every",
            "# value it ran with) and the variants, each a few keys changed over it.",
        ]
        if command:
            head.append(f"# made with: {command}")
        lines = [*head, "", "[base]", *toml_lines(self.base.values())]
        for variant in self.variants:
            lines += ["", f"[{variant.group}.{variant.name}]", *toml_lines(variant.changes)]
        return "\n".join(lines) + "\n"


SHARED_KEYS = {f.name for f in fields(CompareSettings)} | {"seeds"}
"""Keys a variant may not change: what is compared (tracks, maps, seeds) is the base's."""


def read_design(path: str | Path) -> Design:
    """A design file: a ``[base]`` table (keys of ``study compare --config``) and tables of
    named variants under ``[tuning.<name>]`` and ``[ablations.<name>]``.

    Raises:
        ConfigFileError: naming the file and the table: an unknown table, a variant that
            changes nothing or changes what is compared (``SHARED_KEYS``), two variants of one
            name, or any bad key or value (as ``study compare --config`` reports it).
    """
    source = str(path)
    table = read_toml(path)
    unknown = [key for key in table if key not in ("base", *GROUPS)]
    if unknown:
        raise ConfigFileError(
            f"{source}: unknown table {unknown[0]!r}; a design has [base], "
            + ", ".join(f"[{g}.<name>]" for g in GROUPS)
        )
    base_table = table.get("base", {})
    if not isinstance(base_table, dict):
        raise ConfigFileError(f"{source}: base must be a table ([base])")
    base = resolve_config(check_config_table(base_table, f"{source}: [base]"))
    variants: list[Variant] = []
    for group in GROUPS:
        entries = table.get(group, {})
        if not isinstance(entries, dict) or not all(isinstance(v, dict) for v in entries.values()):
            raise ConfigFileError(f"{source}: {group} must hold tables, e.g. [{group}.my_variant]")
        for name, changes in entries.items():
            variants.append(_variant(name, group, changes, base.preset, source))
    names = [v.name for v in variants]
    repeated = sorted({n for n in names if names.count(n) > 1} | ({"base"} & set(names)))
    if repeated:
        raise ConfigFileError(f"{source}: two studies are named {repeated[0]!r}; rename one")
    return Design(base, variants)


def _variant(name: str, group: str, changes: dict, base: ComparePreset, source: str) -> Variant:
    where = f"{source}: [{group}.{name}]"
    if safe_name(name) != name:
        raise ConfigFileError(f"{where}: a variant's name is a folder name: letters, digits, "
                              f"'.', '_' and '-' only (e.g. {safe_name(name)!r})")  # fmt: skip
    if not changes:
        raise ConfigFileError(f"{where}: changes nothing; give the keys it changes")
    shared = sorted(SHARED_KEYS & changes.keys())
    if shared:
        raise ConfigFileError(
            f"{where}: {shared[0]} is the base's (every variant compares the same tracks and "
            "seeds); set it in [base]"
        )
    checked = check_config_table(changes, where)
    preset = replace(base, **checked)
    check_schedules(preset, where)
    return Variant(name, group, checked, preset)


def extended_design(recorded: Design, new: Design, source: Path) -> Design:
    """``new``, a design that keeps the ``recorded`` one's base and variants and adds variants
    (``study sensitivity --resume DIR --config NEW``: the added variants run, the rest is
    skipped as finished).

    Raises:
        ConfigFileError: ``new`` changes the base, or drops or changes a recorded variant.
    """
    if new.base != recorded.base:
        raise ConfigFileError(f"{source}: --config changes the base comparison; a resumed study "
                              "keeps its base (extend it with variants only)")  # fmt: skip
    kept = {v.name: v for v in new.variants}
    for variant in recorded.variants:
        if kept.get(variant.name) != variant:
            what = "drops" if variant.name not in kept else "changes"
            raise ConfigFileError(f"{source}: --config {what} the recorded variant "
                                  f"{variant.name!r}; a resumed study keeps its variants "
                                  "(extend it with new ones only)")  # fmt: skip
    return new


# -- running -----------------------------------------------------------------------------------
def design_jobs(out: Path, design: Design, maps, heldout, rotate) -> list[dict[str, Any]]:
    """Every run of the design: the base's runs of both learners, each variant's runs of the
    learners it touches, each in ``<out>/<study>/runs/`` (``study.compare.make_jobs``); the
    runs draw their own figures unless the base says ``run_figures = false``."""
    from study.compare import make_jobs

    jobs = []
    base = design.base.settings
    for study in design.studies:
        for job in make_jobs(out / study.name, maps, study.preset, base.seed, heldout=heldout,
                             rotate=rotate, draw_figures=base.run_figures):  # fmt: skip
            if job["learner"] in study.learners:
                jobs.append({**job, "study": study.name})
    return jobs


def run_sensitivity(
    config: Path | None = None,
    out: Path | None = None,
    *,
    resume: bool = False,
    executor: Executor | None = None,
    report_dir: Path | None = None,
    command: str = "",
    options: Mapping[str, Any] | None = None,
) -> Path:
    """Run the sensitivity study of the design file ``config`` (the shipped
    ``DEFAULT_DESIGN`` when None) into ``out`` and write its report; returns the report's path.

    With ``resume``, ``out`` is continued with its recorded design; a ``config`` given then
    may only add variants (``extended_design``). ``executor``, ``report_dir``, ``command``
    and ``options`` are as in ``study.compare.run_compare``.
    """
    from study.compare import execute_runs, result_line, training_tracks
    from study.runs import copy_report, open_run_folder, write_atomic, write_json

    options = {**(options or {}), "config": config}
    out = open_run_folder("sensitivity", out, resume=resume, label="design", options=options)
    if resume:
        design = read_design(out / DESIGN_NAME)
        if config is not None:  # extend the study: the new design adds variants only
            design = extended_design(design, read_design(config), out / DESIGN_NAME)
            write_atomic(out / DESIGN_NAME, design.to_toml(command))
    else:
        design = read_design(config or DEFAULT_DESIGN)
        write_atomic(out / DESIGN_NAME, design.to_toml(command))
    s = design.base.settings
    maps, heldout, rotate = training_tracks(s.tracks, maps_text(s.maps), s.train_on)
    jobs = design_jobs(out, design, maps, heldout, rotate)
    executor = executor or LocalExecutor(default_workers())
    print(f"sensitivity: {len(design.studies)} comparisons (base + {len(design.variants)} "
          f"variants) on {len(maps)} maps, {design.base.preset.seeds} seeds = {len(jobs)} runs, "
          f"{executor.workers} workers -> {out}", flush=True)  # fmt: skip
    ran, clock = execute_runs(executor, jobs, out, "sensitivity", maps + heldout,
                              lambda job, r: f"{job['study']}: {result_line(r)}")  # fmt: skip
    results = [{**r, "study": job["study"]} for job, r in zip(jobs, ran)]
    write_json(out / "results.json", results)
    clock.save()
    report = write_sensitivity_report(out, design, results, labels(maps, rotate),
                                      command, clock.total)  # fmt: skip
    print(f"report: {report}")
    if report_dir is not None:
        print(f"report copied to {copy_report(report, report_dir)}")
    return report


def maps_text(maps: str | tuple[str, ...]) -> str:
    """A config's ``maps`` as ``--maps`` takes it: ``"all"`` or comma-separated names."""
    return maps if isinstance(maps, str) else ",".join(maps)


def labels(maps: list[str], rotate: bool) -> list[str]:
    """The training labels of the runs: the maps, or ``["rotate"]``."""
    return ["rotate"] if rotate else list(maps)


def read_study(out: Path, what: str = "report") -> tuple[Design, list[str], list[dict]]:
    """A sensitivity folder read back: its recorded design, the runs' training labels, and
    every finished run's ``result.json`` (with its ``study``), in the design's order.

    Raises:
        RunFolderError: ``out`` is not a ``study sensitivity`` folder, or no run has finished
            (nothing to ``what``).
    """
    import json

    from study.compare import training_tracks
    from study.runs import RunFolderError, read_run_info

    out = Path(out)
    if read_run_info(out).get("command") != "sensitivity":
        raise RunFolderError(f"{out}: not a `study sensitivity` run")
    design = read_design(out / DESIGN_NAME)
    s = design.base.settings
    maps, heldout, rotate = training_tracks(s.tracks, maps_text(s.maps), s.train_on)
    results = []
    for job in design_jobs(out, design, maps, heldout, rotate):
        path = Path(job["out"]) / "result.json"
        if path.is_file():
            results.append({**json.loads(path.read_text()), "study": job["study"]})
    if not results:
        raise RunFolderError(f"{out}: no run has finished yet: there is nothing to {what}")
    return design, labels(maps, rotate), results


def report_from_folder(out: Path, target: Path | None = None) -> Path:
    """Rebuild a sensitivity report from its folder without training (a partial study is
    reported as far as it got)."""
    from study.runs import read_run_info, read_wall_times

    design, maps, results = read_study(out)
    command = " ".join(["study", *read_run_info(out).get("argv", [])])
    times = read_wall_times(out)
    return write_sensitivity_report(target or out, design, results, maps, command,
                                    sum(times) if times else None)  # fmt: skip


# -- the report --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Outcome:
    """One comparison of the design, summarised: the runs it pairs (the variant's runs of the
    learners it touches, the base's of the other), IQMs, the difference and its verdict."""

    study: Variant
    seeds: int
    iqm: dict[str, Any]  # learner -> stats.Interval
    difference: Any  # stats.Interval of mean(NEAT) - mean(Q-learning), or None (< MIN_SEEDS)
    per_map: list[int]  # per map: +1 NEAT better, -1 Q-learning better, 0 not distinguishable

    @property
    def winner(self) -> int:
        """+1 NEAT better, -1 Q-learning better, 0 not distinguishable (or too few seeds)."""
        return 0 if self.difference is None else self.difference.sign()


VERDICTS = {1: "NEAT better", -1: "Q-learning better", 0: "not distinguishable"}


def outcomes(design: Design, results: list[dict], maps: list[str],
             reps: int | None = None) -> list[Outcome]:  # fmt: skip
    """Each comparison's summary (``Outcome``), from the runs of ``results`` (``reps``
    bootstrap draws per interval: ``study.stats.DEFAULT_REPS`` unless given)."""
    by_study: dict[str, list[dict]] = {}
    for r in results:
        by_study.setdefault(r["study"], []).append(r)
    found = []
    for study in design.studies:
        runs = [r for r in by_study.get(study.name, []) if r["learner"] in study.learners]
        runs += [r for r in by_study.get("base", []) if r["learner"] not in study.learners]
        found.append(summarise(study, runs, maps, reps))
    return found


def summarise(study: Variant, runs: list[dict], maps: list[str], reps: int | None = None):
    """The ``Outcome`` of one comparison's runs (both learners'): IQMs, the difference of
    means and its verdict, the verdicts per map; no intervals below ``MIN_SEEDS`` seeds."""
    from study import stats
    from study.report import MIN_SEEDS, score_arrays

    scores = score_arrays(runs, maps)
    seeds = min(len(v) for v in scores.values())
    if seeds < MIN_SEEDS:
        return Outcome(study, seeds, {}, None, [])
    draws = reps or stats.DEFAULT_REPS
    agg = stats.aggregates(scores, reps=draws)
    diff = stats.mean_difference(scores["neat"], scores["qlearn"], reps=draws)
    per_map = []
    for j in range(len(maps)):
        d = stats.mean_difference(scores["neat"][:, j], scores["qlearn"][:, j], reps=draws)
        per_map.append(d.sign())
    return Outcome(study, seeds, {k: agg[k]["iqm"] for k in scores}, diff, per_map)


def best_tuned(found: list[Outcome], results: list[dict], maps: list[str],
               reps: int | None = None) -> Outcome | None:  # fmt: skip
    """Each learner at its best setting: of the base and that learner's own ``tuning``
    variants, the one where its IQM is highest; the two learners' runs at those settings
    compared. The settings are picked on the same test runs, which favours both alike."""
    judged = [o for o in found if o.difference is not None]
    picks: dict[str, Variant] = {}
    for learner in ("neat", "qlearn"):
        own = [o for o in judged if o.study.group == "base"
               or (o.study.group == "tuning" and o.study.learners == (learner,))]  # fmt: skip
        if not own:
            return None
        picks[learner] = max(own, key=lambda o: o.iqm[learner].value).study
    runs = [r for r in results if r["study"] == picks[r["learner"]].name]
    changes = {**picks["neat"].changes, **picks["qlearn"].changes}
    name = "+".join(dict.fromkeys(p.name for p in picks.values()))
    chosen = {learner: p.name for learner, p in picks.items()}
    study = Variant(name, "best", changes, picks["neat"].preset, picks=chosen)
    return summarise(study, runs, maps, reps)


def tuning_budget_line(design: Design) -> str:
    """How many alternative settings each learner's tuning got, and whether they are equal."""
    counts = {learner: 0 for learner in LABEL}
    for v in design.variants:
        if v.group == "tuning":
            for learner in v.learners:
                counts[learner] += 1
    said = f"NEAT {counts['neat']}, Q-learning {counts['qlearn']}"
    if counts["neat"] == counts["qlearn"]:
        return f"Tuning budget: {said} alternative settings: the same for both learners."
    return (f"Tuning budget: {said} alternative settings: NOT the same for both learners, so "
            "the tuning favours the learner with more.")  # fmt: skip


def best_tuned_line(best: Outcome | None) -> list[str]:
    """The sentence on both learners at their best tuning, if it can be said."""
    if best is None or best.difference is None:
        return []
    neat, q = best.study.picks["neat"], best.study.picks["qlearn"]
    return [f"Each learner at its best tuning (NEAT: `{neat}`, Q-learning: `{q}`; picked on "
            f"these same test runs, which favours both alike): {VERDICTS[best.winner]} "
            f"(difference {best.difference.fmt(3)}; IQM NEAT {best.iqm['neat'].fmt(3)}, "
            f"Q-learning {best.iqm['qlearn'].fmt(3)})."]  # fmt: skip


def conclusion_lines(found: list[Outcome], maps: list[str], budget: str) -> list[str]:
    """The sentences the intervals support: the base's verdict, in how many variants it holds,
    and which variants change it (a variant whose interval says otherwise)."""
    base, variants = found[0], found[1:]
    if base.difference is None:
        return [f"With {base.seeds} seed(s) per learner, no confidence interval is stated; "
                "the tables give the runs' numbers."]  # fmt: skip
    where = f"over the {len(maps)} map{'s' if len(maps) > 1 else ''} ({', '.join(maps)})"
    lines = [f"Base: {VERDICTS[base.winner]} {where} at {budget} (NEAT - Q-learning mean score "
             f"difference {base.difference.fmt(3)}, 95 % CI)."]  # fmt: skip
    judged = [o for o in variants if o.difference is not None]
    same = [o for o in judged if o.winner == base.winner]
    changed = [o for o in judged if o.winner != base.winner]
    if judged:
        lines.append(f"The base's verdict holds in {len(same)} of {len(judged)} variants.")
    for o in changed:
        lines.append(f"It changes under `{o.study.name}` ({o.study.describe()}): "
                     f"{VERDICTS[o.winner]} (difference {o.difference.fmt(3)}).")  # fmt: skip
    return lines


def study_conclusion(design: Design, found: list[Outcome], results: list[dict],
                     maps: list[str]) -> list[str]:  # fmt: skip
    """The conclusion of a sensitivity study: the base's verdict and the variants that keep or
    change it, both learners at their best tuning, and the tuning budget."""
    budget = f"{design.base.preset.step_budget:,} environment steps per run"
    best = best_tuned(found, results, maps)
    return [*conclusion_lines(found, maps, budget), *best_tuned_line(best),
            tuning_budget_line(design)]  # fmt: skip


def write_sensitivity_report(out: Path, design: Design, results: list[dict], maps: list[str],
                             command: str, seconds: float | None) -> Path:  # fmt: skip
    """``<out>/report.md`` and ``fig_sensitivity.png``."""
    from study.runs import write_atomic

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    found = outcomes(design, results, maps)
    planned = sum(len(s.learners) for s in design.studies) * len(maps) * design.base.preset.seeds
    made = f" in {seconds:.0f} s of wall time" if seconds is not None else ""
    lines = [
        "# Does the conclusion depend on tuning?",
        "",
        f"Generated from {len(results)} of {planned} planned runs{made}, made with "
        f"`{command}`. Each variant changes a few settings of the base comparison; a change "
        "of one learner's keys reruns only that learner, against the base's runs of the other.",
        "",
        "## Conclusion",
        "",
        *[f"- {line}" for line in study_conclusion(design, found, results, maps)],
        "",
        "![the difference NEAT - Q-learning in each comparison](fig_sensitivity.png)",
        "",
    ]
    for group, title in (("base", "The base"), ("tuning", "Tuning"), ("ablations", "Ablations")):
        rows = [o for o in found if o.study.group == group]
        if rows:
            lines += [f"## {title}", "", *_table(rows, maps), ""]
    lines += [
        "## Settings of the base",
        "",
        "| key | value |",
        "|---|---|",
        *[f"| {k} | {v} |" for k, v in design.base.values().items()],
        "",
        "Scores are each run's mean test score on its training map (the validated final agent, "
        "as in `study compare`); IQM and the difference of means carry 95 % stratified-"
        "bootstrap CIs (`study.stats`); a verdict names a winner only when the interval of the "
        "difference excludes 0.",
        "",
    ]
    _forest(found, out / "fig_sensitivity.png")
    path = out / "report.md"
    write_atomic(path, "\n".join(lines))
    return path


def _table(rows: list[Outcome], maps: list[str]) -> list[str]:
    head = [
        "| study | changes | reruns | seeds | NEAT IQM | Q-learning IQM | NEAT - Q (mean) "
        "| verdict | per map (NEAT / Q / tie) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    body = []
    for o in rows:
        reruns = ", ".join(LABEL[x] for x in o.study.learners)
        if o.difference is None:
            body.append(f"| {o.study.name} | {o.study.describe()} | {reruns} | {o.seeds} "
                        "| - | - | - | too few seeds | - |")  # fmt: skip
            continue
        tally = f"{o.per_map.count(1)} / {o.per_map.count(-1)} / {o.per_map.count(0)}"
        body.append(
            f"| {o.study.name} | {o.study.describe()} | {reruns} | {o.seeds} "
            f"| {o.iqm['neat'].fmt(3)} | {o.iqm['qlearn'].fmt(3)} | {o.difference.fmt(3)} "
            f"| {VERDICTS[o.winner]} | {tally} |"
        )
    return head + body


def _forest(found: list[Outcome], path: Path) -> Path:
    """One row per comparison: the difference NEAT - Q-learning with its CI, the base on top,
    coloured by the verdict; the line at 0 is "no difference"."""
    import matplotlib.pyplot as plt

    from study.figures import save_figure
    from study.report import COLOR

    judged = [o for o in found if o.difference is not None]
    fig, ax = plt.subplots(figsize=(7.5, 0.45 * max(len(judged), 1) + 1.4))
    colour = {1: COLOR["neat"], -1: COLOR["qlearn"], 0: "0.45"}
    for row, o in enumerate(judged):
        d = o.difference
        ax.errorbar(d.value, row, xerr=[[d.value - d.low], [d.high - d.value]], fmt="o",
                    color=colour[o.winner], capsize=3)  # fmt: skip
    ax.axvline(0.0, color="0.2", lw=0.8, ls="--")
    ax.set_yticks(range(len(judged)), [o.study.name for o in judged])
    ax.invert_yaxis()
    ax.set_xlabel("mean score difference, NEAT - Q-learning (95 % CI)")
    ax.set_title("Right of 0: NEAT better; left: Q-learning better; grey: CI includes 0")
    fig.tight_layout()
    return save_figure(fig, path)
