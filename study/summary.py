"""``study summary``: one conclusion from several finished studies, each verdict from its
intervals.

A comparison at one budget, on one track set, with one tuning, answers one question. This
command reads several study folders (``study compare`` and ``study sensitivity`` runs) and
writes what they say together:

- per comparison, the verdict over its training tracks and, when it has them, on its held-out
  tracks (the difference of means NEAT - Q-learning with its 95 % CI, ``study.stats.verdict``),
  and which map aspects separate the learners (``study.aspects``);
- the *budget sweep*: every comparison's budget-point tests (``curve.csv``, ``study.anytime``)
  over all its training tracks, on one log axis of environment steps: each learner's IQM with
  its 95 % band, and at each point the verdict its interval supports, so the reader sees which
  learner is ahead at which budget and where the verdict changes;
- per sensitivity study, whether the base's verdict survives the variants.

Implements: the statistics-and-report issue, "report the same measures at several budgets on
one x axis (100k, 300k, 1M, 3M and the paper's budget); which learner is ahead is a function
of budget: show where the lines cross, with CIs", and "the conclusion follows from those
intervals".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from study.budget import StepBudget
from study.compare import StudyFolder as Comparison
from study.compare import read_study_folder
from study.report import COLOR, LABEL, LEARNERS, MIN_SEEDS
from study.runs import RunFolderError, read_run_info


def read_comparison(folder: Path) -> Comparison:
    """A ``study compare`` folder and its finished runs (``study.compare.read_study_folder``)."""
    return read_study_folder(folder, "summarise")


@dataclass(frozen=True)
class BudgetPoint:
    """One budget point of a comparison, over all its training tracks."""

    budget: int
    iqm: dict[str, Any]  # learner -> stats.Interval
    difference: Any  # stats.Interval of mean(NEAT) - mean(Q-learning)
    source: str = "budget points"  #: or "final tests" (a study made before curve.csv)
    #: learner -> (runs that had ended before this point, runs): those runs stopped at their
    #: episode or generation cap, and the point tests their final agents (``study.anytime``)
    ended: dict[str, tuple[int, int]] = field(default_factory=dict)

    @property
    def winner(self) -> int:
        """+1 NEAT ahead, -1 Q-learning ahead, 0 not distinguishable."""
        return self.difference.sign()

    def past_the_end(self, learner: str) -> bool:
        """Had most of ``learner``'s runs ended before this point?"""
        done, runs = self.ended.get(learner, (0, 0))
        return runs > 0 and 2 * done > runs


AHEAD = {1: "NEAT ahead", -1: "Q-learning ahead", 0: "not distinguishable"}


def budget_sweep(c: Comparison, reps: int = 1000) -> list[BudgetPoint]:
    """The comparison's budget points shared by both learners, each with both IQMs and the
    difference of means over the seeds and training tracks (the validated reading); empty
    when fewer than ``MIN_SEEDS`` seeds have curves."""
    from study import stats
    from study.report import anytime_scores, panel_scores

    curves = anytime_scores(c.out, c.results)
    if not curves:  # a study made before the budget points: its final tests, at its budget
        return final_point(c, reps)
    series = {learner: panel_scores(curves, learner, c.labels) for learner in LEARNERS}
    shared = sorted(set(series["neat"][0]) & set(series["qlearn"][0]))
    if not shared or min(series[k][1].shape[1] for k in LEARNERS) < MIN_SEEDS:
        return []
    pick = {k: [series[k][0].index(b) for b in shared] for k in LEARNERS}
    bands = {k: stats.iqm_intervals(series[k][1][pick[k]], reps=reps) for k in LEARNERS}
    ended = runs_ended(c)
    points = []
    for i, budget in enumerate(shared):
        neat, q = series["neat"][1][pick["neat"][i]], series["qlearn"][1][pick["qlearn"][i]]
        diff = stats.mean_difference(neat, q, reps=reps)
        done = {k: ended[k][budget] for k in LEARNERS if budget in ended.get(k, {})}
        points.append(BudgetPoint(budget, {k: bands[k][i] for k in LEARNERS}, diff, ended=done))
    return points


def runs_ended(c: Comparison) -> dict[str, dict[int, tuple[int, int]]]:
    """Per learner and budget point: how many runs had ended before the point (their
    ``curve.csv`` row was tested after fewer steps than the point's: the run stopped at its
    episode or generation cap), of how many runs were tested there."""
    from study.anytime import CURVE_FILE, read_curve
    from study.runs import job_dir

    out: dict[str, dict[int, tuple[int, int]]] = {}
    for r in c.results:
        rows = read_curve(job_dir(c.out, r["learner"], r["map"], r["seed"]) / CURVE_FILE)
        short = {row["budget"]: row.get("env_steps", row["budget"]) < row["budget"] for row in rows}
        counts = out.setdefault(r["learner"], {})
        for budget, ended in short.items():
            done, runs = counts.get(budget, (0, 0))
            counts[budget] = (done + ended, runs + 1)
    return out


def final_point(c: Comparison, reps: int = 1000) -> list[BudgetPoint]:
    """The comparison's final tests as its one budget point, at its step budget (for a study
    whose runs wrote no ``curve.csv``); empty with fewer than ``MIN_SEEDS`` seeds."""
    from study import stats
    from study.report import score_arrays

    scores = score_arrays(c.results, c.labels)
    if min(len(v) for v in scores.values()) < MIN_SEEDS:
        return []
    iqm = {k: stats.iqm_intervals(scores[k][None], reps=reps)[0] for k in LEARNERS}
    diff = stats.mean_difference(scores["neat"], scores["qlearn"], reps=reps)
    return [BudgetPoint(c.preset.step_budget, iqm, diff, source="final tests")]


def crossings(points: list[BudgetPoint]) -> list[str]:
    """Where the verdict changes along the budget points, in words."""
    if not points:
        return []
    if len(points) == 1:
        p = points[0]
        return [f"{AHEAD[p.winner]} at its one point, {p.budget:,} steps ({p.source})"]
    said = [f"{AHEAD[points[0].winner]} at {points[0].budget:,} steps"]
    for before, after in zip(points, points[1:]):
        if after.winner != before.winner:
            said.append(f"{AHEAD[after.winner]} from {after.budget:,}")
    if len(said) == 1:
        return [f"{AHEAD[points[0].winner]} at every budget point ({points[0].budget:,} to "
                f"{points[-1].budget:,} steps)"]  # fmt: skip
    return [", then ".join(said) + f" (last point {points[-1].budget:,})"]


def comparison_lines(c: Comparison) -> list[str]:
    """The comparison's verdicts: over its training tracks, on its held-out tracks, along
    its budget points, and which aspects separate the learners."""
    from study.aspects import compare_aspects, separation_summary
    from study.report import interval_lines, score_arrays, training_phrase

    budget = f"{c.preset.step_budget:,} environment steps per run"
    where = f"over {training_phrase(c.labels, c.results)}"
    lines = interval_lines(score_arrays(c.results, c.labels), where, budget)[:1]
    if c.heldout:
        held = score_arrays(c.results, c.heldout, part="cross")
        lines += interval_lines(held, f"on the {len(c.heldout)} held-out tracks", budget)[:1]
    sweep = crossings(budget_sweep(c))
    if sweep:
        lines.append("Along the budget points: " + sweep[0] + ".")
    lines += steps_used(c.results, c.preset.step_budget)
    lines += separation_summary(compare_aspects(c.results))
    return lines


CAPS = {"neat": "its generation cap or fitness threshold", "qlearn": "its episode cap"}
"""What ends a learner's run before its step budget."""


def steps_used(results: list[dict], step_budget: int) -> list[str]:
    """How the budget was read: each learner's mean environment steps per run, and how many
    runs the step budget ended (the rest ended at ``CAPS``). Equal steps when the budget
    ended every run; the paper's equal-episodes reading when the caps did."""
    parts = []
    for learner in LEARNERS:
        steps = [r["env_steps"] for r in results if r["learner"] == learner and "env_steps" in r]
        if not steps:
            return []
        by_budget = sum(StepBudget(step_budget, spent=s).reached for s in steps)
        parts.append(
            f"{LABEL[learner]} {sum(steps) / len(steps):,.0f} on average ({by_budget} of "
            f"{len(steps)} runs ended by the step budget, the rest by {CAPS[learner]})"
        )
    return [f"Environment steps per run: {'; '.join(parts)}."]


def sensitivity_lines(folder: Path) -> list[str]:
    """A sensitivity study's conclusion (``study.sensitivity.study_conclusion``)."""
    from study import sensitivity

    design, labels, results = sensitivity.read_study(folder, "summarise")
    found = sensitivity.outcomes(design, results, labels)
    return sensitivity.study_conclusion(design, found, results, labels)


def write_summary(folders: list[Path], out: Path, command: str = "") -> Path:
    """``<out>/summary.md`` and ``fig_budgets.png`` from the study folders."""
    from study.runs import write_atomic

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    comparisons, lines = [], []
    for folder in map(Path, folders):
        kind = read_run_info(folder).get("command")
        if kind == "compare":
            c = read_comparison(folder)
            comparisons.append(c)
            planned = 2 * len(c.labels) * c.preset.seeds
            lines += [f"### {c.name}", "",
                      f"`{c.command}`: {len(c.results)} of {planned} runs, "
                      f"{c.preset.step_budget:,} environment steps per run, NEAT fitness "
                      f"`{c.preset.neat_fitness}`, Q-learning reward `{c.preset.q_reward}`.",
                      "", *[f"- {s}" for s in comparison_lines(c)], ""]  # fmt: skip
        elif kind == "sensitivity":
            lines += [f"### {folder.name} (a `study sensitivity` run)", "",
                      *[f"- {s}" for s in sensitivity_lines(folder)], ""]  # fmt: skip
        else:
            raise RunFolderError(f"{folder}: not a `study compare` or `study sensitivity` run "
                                 f"(run.json says {kind!r})")  # fmt: skip
    sweeps = {c.name: budget_sweep(c) for c in comparisons}
    table = _sweep_table(sweeps)
    figure = _sweep_figure(sweeps, out / "fig_budgets.png") if any(sweeps.values()) else None
    text = [
        "# What the studies say together",
        "",
        "Each verdict below is computed from its study's runs: a learner is named better only "
        "where the 95 % stratified-bootstrap interval of the difference of mean scores "
        "(NEAT - Q-learning) excludes 0; otherwise the two are not distinguishable there."
        + (f" Made with `{command}`." if command else ""),
        "",
        "## Per study",
        "",
        *lines,
    ]
    if table:
        text += [
            "## The budget sweep",
            "",
            "Every comparison's agents were tested at fixed budget points during training "
            "(the validated reading, over all its training tracks; a study made before the "
            "budget points gives its final tests, at its budget). A run that stopped at its "
            "episode or generation cap before a point is tested there with its final agent "
            "(the last column counts them; hollow circles in the figure mark points where most "
            "of a learner's runs had ended). Which learner is ahead is "
            "a function of the budget, and of the preset: the studies differ in more than the "
            "budget (population, signals), which the table's first column names.",
            "",
            *([f"![score at each budget point, every study]({figure.name})", ""] if figure else []),
            *table,
            "",
        ]
    path = out / "summary.md"
    write_atomic(path, "\n".join(text))
    return path


def _sweep_table(sweeps: dict[str, list[BudgetPoint]]) -> list[str]:
    rows = [(name, p) for name, points in sweeps.items() for p in points]
    if not rows:
        return []
    head = [
        "| study | env steps | NEAT IQM | Q-learning IQM | NEAT - Q (mean) | verdict | from "
        "| runs ended before |",
        "|---|---|---|---|---|---|---|---|",
    ]
    return head + [
        f"| {name} | {p.budget:,} | {p.iqm['neat'].fmt(3)} | {p.iqm['qlearn'].fmt(3)} "
        f"| {p.difference.fmt(3)} | {AHEAD[p.winner]} | {p.source} | {_ended_cell(p)} |"
        for name, p in rows
    ]


def _ended_cell(p: BudgetPoint) -> str:
    """``NEAT 60/60, Q-learning 0/60``: the runs that had ended before the point, or ``-``."""
    cells = [f"{LABEL[k]} {p.ended[k][0]}/{p.ended[k][1]}" for k in LEARNERS if k in p.ended]
    return ", ".join(cells) if any(p.ended[k][0] for k in p.ended) else "-"


def _sweep_figure(sweeps: dict[str, list[BudgetPoint]], path: Path) -> Path:
    """Every comparison's IQM per learner against environment steps (log axis), with 95 %
    bands; one line style per study."""
    import matplotlib.pyplot as plt

    from study.figures import save_figure
    from study.report import log_steps_axis

    styles = ["-", "--", ":", "-."]
    fig, ax = plt.subplots(figsize=(8, 4.6))
    budgets: list[int] = []
    ended_drawn = False
    for k, (name, points) in enumerate(sweeps.items()):
        if not points:
            continue
        xs = [p.budget for p in points]
        budgets += xs
        for learner in LEARNERS:
            iv = [p.iqm[learner] for p in points]
            label = f"{LABEL[learner]}, {name}"
            if len(points) == 1:  # one point (final tests only): its interval as an error bar
                nudge = 0.92 if learner == "neat" else 1.08  # side by side on the log axis
                ax.errorbar([xs[0] * nudge], [iv[0].value], yerr=[[iv[0].value - iv[0].low],
                            [iv[0].high - iv[0].value]], fmt="s", capsize=4,
                            color=COLOR[learner], label=label)  # fmt: skip
                continue
            ax.plot(xs, [i.value for i in iv], styles[k % len(styles)], marker=".",
                    color=COLOR[learner], label=label)  # fmt: skip
            past = [(p.budget, p.iqm[learner].value) for p in points if p.past_the_end(learner)]
            if past:  # most runs had ended: the point tests their final agents
                ax.plot(*zip(*past), "o", markerfacecolor="none", markersize=8,
                        color=COLOR[learner])  # fmt: skip
                ended_drawn = True
            ax.fill_between(xs, [i.low for i in iv], [i.high for i in iv], color=COLOR[learner],
                            alpha=0.15, linewidth=0)  # fmt: skip
    ax.axhline(1.0, color="tab:red", linestyle="--", linewidth=1, label="ceiling")
    if ended_drawn:
        ax.plot([], [], "o", markerfacecolor="none", color="gray",
                label="most runs had ended: final agents")  # fmt: skip
    log_steps_axis(ax, budgets)
    ax.set(xlabel="environment steps per run (log scale)",
           ylabel="test score, IQM over seeds and tracks (1 = ceiling)")  # fmt: skip
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    return save_figure(fig, path)
