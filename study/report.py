"""The comparison report: tables, figures and the conclusion the study never wrote, all computed
from ``results.json`` of ``study compare`` (nothing in the text is typed in by hand).

The measures are those of ``study.measures`` (the task "drive L laps as fast as you can"):
score (progress per step relative to the ceiling, the centre line at top speed), success rate,
lap time, signed progress and crash rate. Every figure of a measure that has a ceiling or a
yardstick shows both: the ceiling (score 1) and the hand-written wall follower.
"""

from __future__ import annotations

import json
import statistics
from dataclasses import asdict
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from sim.car import CarParams
from study.aspects import compare_aspects, separation_summary
from study.figures import save_figure
from study.runs import job_dir, write_atomic

TOP_SPEED = CarParams().max_speed
LEARNERS = ("neat", "qlearn")
LABEL = {"neat": "NEAT", "qlearn": "Q-learning"}
COLOR = {"neat": "tab:green", "qlearn": "tab:blue"}
MEASURES = {  # key in a test summary -> (column title, digits)
    "mean_score": ("score", 3),
    "success_rate": ("success rate", 2),
    "mean_lap_time": ("lap time (steps)", 0),
    "mean_progress_fraction": ("progress (of L laps)", 2),
    "crash_rate": ("crash rate", 2),
}


def _mean_sd(values: list[float]) -> tuple[float, float]:
    values = [v for v in values if v is not None]
    if not values:
        return float("nan"), float("nan")
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return statistics.fmean(values), sd


def _fmt(mean: float, sd: float, digits: int = 2) -> str:
    if np.isnan(mean):
        return "n/a"
    return f"{mean:.{digits}f} ± {sd:.{digits}f}"


def aggregate(results: list[dict], maps: list[str]) -> dict[tuple[str, str], dict[str, Any]]:
    """Per (learner, training map): the seeds' test measures, first-lap costs and budgets."""
    table = {}
    for learner in LEARNERS:
        for m in maps:
            runs = [r for r in results if r["learner"] == learner and r["map"] == m]
            lapped = [r for r in runs if r["first_lap_env_steps"] is not None]
            row = {key: _mean_sd([r["test"][key] for r in runs]) for key in MEASURES}
            row.update(
                seeds=len(runs),
                lapped_seeds=len(lapped),
                first_lap_steps=_mean_sd([r["first_lap_env_steps"] for r in lapped]),
                env_steps=_mean_sd([r["env_steps"] for r in runs]),
                train_seconds=_mean_sd([r["train_seconds"] for r in runs]),
                cross_score=[c["mean_score"] for r in runs for c in r["cross"].values()],
                cross_success=[c["success_rate"] for r in runs for c in r["cross"].values()],
            )
            table[(learner, m)] = row
    return table


def generalisation_matrix(
    results: list[dict], train_maps: list[str], test_maps: list[str], learner: str
) -> np.ndarray:
    """Mean test score with rows = training map, columns = test track (own map: its tests)."""
    grid = np.full((len(train_maps), len(test_maps)), np.nan)
    for i, train_map in enumerate(train_maps):
        runs = [r for r in results if r["learner"] == learner and r["map"] == train_map]
        for j, test_map in enumerate(test_maps):
            if test_map in r_train(runs):
                vals = [r.get("tracks", {}).get(test_map, r["test"])["mean_score"] for r in runs]
            else:
                vals = [r["cross"][test_map]["mean_score"] for r in runs if test_map in r["cross"]]
            if vals:
                grid[i, j] = statistics.fmean(vals)
    return grid


def with_track_summaries(out: Path, result: dict) -> dict:
    """``result`` with its per-training-track test scores (``"tracks"``), read from the run's
    ``test_episodes.csv`` for results written before ``run_one`` stored them."""
    train = result.get("train", [result["map"]])
    if "tracks" in result or len(train) < 2:
        return result
    path = job_dir(out, result["learner"], result["map"], result["seed"]) / "test_episodes.csv"
    if not path.is_file():
        return result
    import csv

    with path.open(newline="", encoding="utf-8") as f:
        rows = [row for row in csv.DictReader(f) if row.get("track") in train]
    tracks = {}
    for name in train:
        scores = [float(row["score"]) for row in rows if row["track"] == name]
        if scores:
            tracks[name] = {"mean_score": statistics.fmean(scores)}
    return {**result, "tracks": tracks}


def r_train(runs: list[dict]) -> set[str]:
    return {name for r in runs for name in r.get("train", [r["map"]])}


def bar_columns(table, results, maps, heldout, baseline):
    """The columns of the bar figures: each training label, then each held-out track (its
    values from the runs' tests there), with the wall follower's value for each; a rotating
    list's label gets the wall follower's mean over the list's tracks."""
    table, baseline = dict(table), dict(baseline or {})
    for m in maps:
        train = sorted(r_train([r for r in results if r["map"] == m]))
        if m not in baseline and train and all(t in baseline for t in train):
            baseline[m] = {key: statistics.fmean(baseline[t][key] for t in train)
                           for key in ("mean_score", "success_rate", "crash_rate")}  # fmt: skip
    columns = list(maps)
    for t in heldout or []:
        column = f"{t} (held out)"
        columns.append(column)
        for learner in LEARNERS:
            runs = [r for r in results if r["learner"] == learner and t in r["cross"]]
            table[(learner, column)] = {key: _mean_sd([r["cross"][t][key] for r in runs])
                                        for key in MEASURES}  # fmt: skip
        if t in baseline:
            baseline[column] = baseline[t]
    return columns, table, baseline


def _bars(table, maps, key, path: Path, ylabel: str, title: str, baseline=None,
          ceiling: float | None = None, unit_range: bool = False) -> Path:  # fmt: skip
    fig, ax = plt.subplots(figsize=(max(6.0, 1.3 * len(maps) + 2), 3.8))
    x = np.arange(len(maps))
    for k, learner in enumerate(LEARNERS):
        means = np.array([table[(learner, m)][key][0] for m in maps])
        sds = np.array([table[(learner, m)][key][1] for m in maps])
        lo = np.clip(means - sds, 0, 1) if unit_range else means - sds
        hi = np.clip(means + sds, 0, 1) if unit_range else means + sds
        ax.bar(x + (k - 0.5) * 0.38, means, 0.38, yerr=[means - lo, hi - means], capsize=3,
               label=f"{LABEL[learner]} (mean ± sd over seeds)", color=COLOR[learner])  # fmt: skip
    if baseline:
        ys = [baseline[m][key] if m in baseline else np.nan for m in maps]
        ax.scatter(x, ys, marker="_", s=900, color="black", zorder=3, label="wall follower")
    if ceiling is not None:
        ax.axhline(ceiling, color="tab:red", linestyle="--", linewidth=1, label="ceiling")
    ax.set_xticks(x, maps, rotation=20, ha="right")
    ax.set(ylabel=ylabel, title=title)
    if unit_range:
        ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(axis="y", alpha=0.3)
    return save_figure(fig, path)


def _learning_curves(out: Path, results, maps, path: Path) -> Path:
    cols = min(3, len(maps))
    rows = (len(maps) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.3 * cols, 3.3 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, m in zip(axes.flat, maps):
        ax.axis("on")
        for r in results:
            if r["map"] == m:
                xs, ys = _curve(job_dir(out, r["learner"], m, r["seed"]), r["learner"])
                ax.plot(xs, ys, color=COLOR[r["learner"]], alpha=0.7, linewidth=1)
        ax.axhline(1.0, color="tab:red", linestyle="--", linewidth=1)
        ax.set(title=m, xlabel="environment steps", ylabel="score")
        ax.xaxis.set_major_formatter(plt.FuncFormatter(_si))
        ax.grid(alpha=0.3)
    handles = [
        plt.Line2D([], [], color=COLOR["neat"], label="NEAT: validation score of each champion"),
        plt.Line2D([], [], color=COLOR["qlearn"], label="Q-learning: training episodes' score "
                   "(moving mean of 100, exploring)"),
        plt.Line2D([], [], color="tab:red", linestyle="--", label="ceiling"),
    ]  # fmt: skip
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8,
               bbox_to_anchor=(0.5, -0.02))  # fmt: skip
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return save_figure(fig, path)


def _si(value: float, _pos=None) -> str:
    for unit, scale in (("M", 1e6), ("k", 1e3)):
        if abs(value) >= scale:
            return f"{value / scale:g}{unit}"
    return f"{value:g}"


def _curve(run_dir: Path, learner: str) -> tuple[list[int], list[float]]:
    """Score during training against environment steps spent so far."""
    xs, ys, spent = [], [], 0
    if learner == "neat":
        path = run_dir / "generations.json"
        for g in json.loads(path.read_text()) if path.is_file() else []:
            spent += g["env_steps"]
            xs.append(spent)
            ys.append(g.get("validation_score", np.nan))
        return xs, ys
    path = run_dir / "train.json"
    rates = []
    for e in json.loads(path.read_text()) if path.is_file() else []:
        spent += e["length"]
        xs.append(spent)
        rates.append((e.get("progress") or 0.0) / (TOP_SPEED * max(1, e["length"])))
    kernel = np.ones(min(100, max(1, len(rates)))) / min(100, max(1, len(rates)))
    smooth = np.convolve(rates, kernel, mode="same") if rates else []
    return xs, list(smooth)


def _heatmaps(results, train_maps, test_maps, path: Path) -> Path:
    # side by side while the panels are about square; stacked when there are few training rows
    stacked = len(test_maps) > 2 * len(train_maps) + 4
    width = 2 + 0.8 * len(test_maps) * (1 if stacked else 2)
    height = (2.2 + 0.6 * len(train_maps)) * (2 if stacked else 1)
    fig, axes = plt.subplots(2 if stacked else 1, 1 if stacked else 2, figsize=(width, height),
                             sharey=True, constrained_layout=True, squeeze=False)  # fmt: skip
    axes = axes.ravel()
    grids = [generalisation_matrix(results, train_maps, test_maps, k) for k in LEARNERS]
    im = None
    for ax, learner, grid in zip(axes, LEARNERS, grids):
        im = ax.imshow(grid, vmin=0, vmax=1, cmap="viridis", aspect="auto")
        for (i, j), v in np.ndenumerate(grid):
            ax.text(j, i, "" if np.isnan(v) else f"{v:.2f}", ha="center", va="center",
                    color="white" if v < 0.5 else "black", fontsize=8)  # fmt: skip
        ax.set_xticks(range(len(test_maps)), test_maps, rotation=45, ha="right", fontsize=8)
        ax.set_yticks(range(len(train_maps)), train_maps, fontsize=8)
        ax.set(xlabel="test track", title=f"{LABEL[learner]}: mean score")
    axes[0].set_ylabel("trained on")
    fig.colorbar(im, ax=axes, shrink=0.8, label="score (1 = the ceiling)")
    return save_figure(fig, path)


MIN_SEEDS = 3
"""Fewer seeds than this give no interval worth stating: the report says so instead."""


def reading_of(result: dict, reading: str = "validated") -> dict | None:
    """A run's result as one reading of its final agent (``study.anytime.READINGS``): the top
    level holds the validated one, ``result["last"]`` the last one's tests (None if the run
    has no such reading)."""
    if reading == "validated":
        return result
    other = result.get(reading)
    return None if other is None else {**result, **other}


def score_arrays(
    results: list[dict], tracks: list[str], key: str = "mean_score", part: str = "test",
    reading: str = "validated",
) -> dict[str, np.ndarray]:  # fmt: skip
    """``{learner: (seeds, tracks)}`` arrays of one test measure: ``part="test"`` reads each
    run's own training map(s) (``tracks`` are training-map labels), ``"cross"`` its tests on
    other tracks; ``reading`` says which final agent's tests (``reading_of``). Only seeds with
    a value on every track are kept."""
    results = [x for x in (reading_of(r, reading) for r in results) if x is not None]
    out = {}
    for learner in LEARNERS:
        by_seed: dict[int, dict[str, float]] = {}
        for r in results:
            if r["learner"] != learner:
                continue
            if part == "test" and r["map"] in tracks:
                by_seed.setdefault(r["seed"], {})[r["map"]] = r["test"][key]
            elif part == "cross":
                for name, summary in r["cross"].items():
                    if name in tracks:
                        by_seed.setdefault(r["seed"], {})[name] = summary[key]
        rows = [[v[t] for t in tracks] for _, v in sorted(by_seed.items())
                if all(t in v and v[t] is not None for t in tracks)]  # fmt: skip
        out[learner] = np.array(rows, dtype=float).reshape(len(rows), len(tracks))
    return out


def training_phrase(maps: list[str], results: list[dict] | None) -> str:
    """What the runs trained on, in words: "the 6 training maps", or, for runs on a rotating
    list (``--train-on rotate``), "the rotating list of 6 training tracks"."""
    if maps == ["rotate"]:
        train = next((r.get("train", []) for r in results or [] if r["map"] == "rotate"), [])
        return f"the rotating list of {len(train)} training tracks"
    return f"the {len(maps)} training maps"


def interval_lines(scores: dict[str, np.ndarray], where: str, budget: str) -> list[str]:
    """The sentences the intervals support for one set of tracks: IQM and mean with CIs, the
    verdict on the difference of means, and P(NEAT > Q-learning)."""
    from study import stats

    n = min(len(v) for v in scores.values())
    if n < MIN_SEEDS:
        return [f"With {n} seed(s) per learner {where}, no confidence interval is stated (at "
                f"least {MIN_SEEDS} are needed); the tables give the raw numbers."]  # fmt: skip
    columns = scores["neat"].shape[1]
    tracks = f" x {columns} tracks" if columns > 1 else ""
    agg = stats.aggregates(scores)
    diff = stats.mean_difference(scores["neat"], scores["qlearn"])
    p = stats.improvement(scores["neat"], scores["qlearn"])
    return [
        stats.verdict(diff, "NEAT", "Q-learning", where, budget),
        f"Score {where} ({n} seeds{tracks}, 95 % stratified-bootstrap "
        f"CIs): IQM NEAT {agg['neat']['iqm'].fmt(3)}, Q-learning {agg['qlearn']['iqm'].fmt(3)}; "
        f"mean NEAT {agg['neat']['mean'].fmt(3)}, Q-learning {agg['qlearn']['mean'].fmt(3)}; "
        f"P(NEAT > Q-learning) = {p.fmt(2)}.",
    ]


def conclusion(table, maps, preset, baseline=None, results=None, heldout=None) -> list[str]:
    """The conclusion, as sentences computed from the measurements: winners only where the
    confidence interval of the difference excludes 0 (``study.stats.verdict``)."""
    budget = f"{preset.step_budget:,} environment steps per run"
    lines = []
    if results is not None:
        scores = score_arrays(results, maps)
        lines += interval_lines(scores, f"over {training_phrase(maps, results)}", budget)
        if len(maps) > 1 and min(len(v) for v in scores.values()) >= MIN_SEEDS:
            from study import stats

            for j, m in enumerate(maps):
                diff = stats.mean_difference(scores["neat"][:, j], scores["qlearn"][:, j])
                lines.append(stats.verdict(diff, "NEAT", "Q-learning", f"on {m}", budget))
        if heldout:
            lines += interval_lines(score_arrays(results, heldout, part="cross"),
                                    f"on the {len(heldout)} held-out tracks", budget)  # fmt: skip
    for learner in LEARNERS:
        score = statistics.fmean(table[(learner, m)]["mean_score"][0] for m in maps)
        success = statistics.fmean(table[(learner, m)]["success_rate"][0] for m in maps)
        crash = statistics.fmean(table[(learner, m)]["crash_rate"][0] for m in maps)
        lines.append(
            f"{LABEL[learner]}: score {score:.3f} of the ceiling on average over the training "
            f"maps, {success:.2f} of test episodes finished all {preset.laps} laps, crash rate "
            f"{crash:.2f} ({preset.seeds} seeds, {budget})."
        )
    trained = r_train(results) if results else set(maps)
    own = [baseline[m] for m in baseline or {} if m in trained]
    if own:
        score = statistics.fmean(b["mean_score"] for b in own)
        success = statistics.fmean(b["success_rate"] for b in own)
        lines.append(
            f"Yardstick: the hand-written wall follower (`sim.baselines.follow_walls`) scored "
            f"{score:.3f} with success rate {success:.2f} on the training tracks' test episodes."
        )
    far = [baseline[m] for m in heldout or [] if m in (baseline or {})]
    if far:
        lines.append(
            f"On the held-out tracks the wall follower scored "
            f"{statistics.fmean(b['mean_score'] for b in far):.3f}, success rate "
            f"{statistics.fmean(b['success_rate'] for b in far):.2f}."
        )
    for learner in LEARNERS:
        cross = [v for m in maps for v in table[(learner, m)]["cross_score"]]
        if cross:
            lines.append(
                f"Generalisation, {LABEL[learner]}: on tracks it was not trained on, score "
                f"{statistics.fmean(cross):.3f} ({len(cross)} agent x track pairs)."
            )
    return lines


def _profiles(results, maps, path: Path) -> Path:
    """Performance profiles of the test score: the fraction of runs above each threshold."""
    from study import stats

    scores = score_arrays(results, maps)
    tau = np.linspace(0.0, 1.1, 45)
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    if min(len(v) for v in scores.values()) >= 1:
        for learner, (prof, low, high) in stats.performance_profile(scores, tau).items():
            ax.plot(tau, prof, color=COLOR[learner], label=LABEL[learner])
            ax.fill_between(tau, low, high, color=COLOR[learner], alpha=0.2)
    ax.axvline(1.0, color="tab:red", linestyle="--", linewidth=1, label="ceiling")
    ax.set(xlabel="score threshold τ", ylabel="fraction of runs with score > τ",
           title="Performance profiles (95 % CIs, rliable)", ylim=(0, 1.02))  # fmt: skip
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def _pct(fraction: float) -> str:
    """A fraction as the report writes percentages: ``0.1`` -> ``"10 %"``."""
    return f"{100 * fraction:.3g} %"


def reading_lines(results: list[dict], maps: list[str], preset) -> list[str]:
    """The section on the two readings of the final agents: how each is chosen, a table of
    both readings' scores (IQM and mean with 95 % CIs, ``study.stats.aggregates``) and whether
    the conclusion changes with the last reading."""
    from study import stats
    from study.anytime import READINGS

    if not any("last" in r for r in results):
        return []
    budget = f"{preset.step_budget:,} environment steps per run"
    lines = [
        "Both learners choose their final agent the same way: the candidate with the best mean "
        f"score on {preset.validation_episodes} held-out start poses per training track "
        "(jittered starts from a seed no test uses): for NEAT every generation's champion, for "
        f"Q-learning the greedy table at each of the {preset.curve_points} budget points below "
        "(kept as `qtable_best.npz`). The **validated** reading tests that agent (the numbers "
        "above); the **last** reading tests NEAT's last generation's champion and Q-learning's "
        "last table, on the same test episodes (`test_episodes.csv`, column `reading`).",
        "",
    ]
    for learner in LEARNERS:
        taken = [r["final_env_steps"] / r["env_steps"] for r in results
                 if r["learner"] == learner and r.get("final_env_steps") is not None
                 and r["env_steps"]]  # fmt: skip
        if taken:
            lines.append(
                f"{LABEL[learner]}'s validated agent was taken after {_pct(min(taken))} to "
                f"{_pct(max(taken))} of its run's environment steps (median "
                f"{_pct(statistics.median(taken))})."
            )
    lines += [
        "",
        "| learner | reading | seeds | IQM score [95 % CI] | mean score [95 % CI] | success rate |",
        "|---|---|---|---|---|---|",
    ]
    where = f"over {training_phrase(maps, results)}"
    verdicts = {}
    for reading in READINGS:
        scores = score_arrays(results, maps, reading=reading)
        success = score_arrays(results, maps, "success_rate", reading=reading)
        n = min(len(v) for v in scores.values())
        agg = stats.aggregates(scores) if n >= MIN_SEEDS else None
        for learner in LEARNERS:
            x = scores[learner]
            iqm = agg[learner]["iqm"].fmt(3) if agg else "n/a"
            mean = agg[learner]["mean"].fmt(3) if agg else (
                f"{np.mean(x):.3f}" if x.size else "n/a")  # fmt: skip
            rate = f"{np.mean(success[learner]):.2f}" if success[learner].size else "n/a"
            lines.append(f"| {LABEL[learner]} | {reading} | {len(x)} | {iqm} | {mean} | {rate} |")
        if n >= MIN_SEEDS:
            verdicts[reading] = stats.mean_difference(scores["neat"], scores["qlearn"])
    lines.append("")
    if len(verdicts) < len(READINGS):
        lines.append(f"With fewer than {MIN_SEEDS} seeds per learner no interval is stated, and "
                     "whether the conclusion changes is not judged.")  # fmt: skip
        return lines
    last = stats.verdict(verdicts["last"], "NEAT", "Q-learning", f"{where} (last reading)",
                         budget)  # fmt: skip
    same = verdicts["validated"].sign() == verdicts["last"].sign()
    lines.append(
        ("The conclusion does not change with the last reading: " if same
         else "**The conclusion changes with the last reading:** ") + last
    )  # fmt: skip
    return lines


def anytime_scores(source: Path, results: list[dict], reading: str = "validated"):
    """``{(learner, map label): {seed: {budget: score}}}``: each run's mean test score at each
    budget point (over its curve episodes and training tracks), read from its ``curve.csv``."""
    from study.anytime import CURVE_FILE, read_curve

    out: dict[tuple[str, str], dict[int, dict[int, float]]] = {}
    for r in results:
        rows = read_curve(job_dir(source, r["learner"], r["map"], r["seed"]) / CURVE_FILE)
        by_budget: dict[int, list[float]] = {}
        for row in rows:
            if row["reading"] == reading:
                by_budget.setdefault(row["budget"], []).append(row["score"])
        if by_budget:
            out.setdefault((r["learner"], r["map"]), {})[r["seed"]] = {
                b: statistics.fmean(v) for b, v in by_budget.items()
            }
    return out


def panel_scores(curves: dict, learner: str, labels: list[str]) -> tuple[list[int], np.ndarray]:
    """The budgets every seed of ``learner`` has on every map of ``labels``, and their scores
    as a ``(budgets, seeds, maps)`` array (seeds with a curve on every map only)."""
    per_map = [curves.get((learner, m), {}) for m in labels]
    if not all(per_map):
        return [], np.zeros((0, 0, len(labels)))
    seeds = sorted(set.intersection(*[set(d) for d in per_map]))
    budgets = sorted(set.intersection(*[set(d[s]) for d in per_map for s in seeds]) if seeds
                     else set())  # fmt: skip
    x = np.array([[[d[s][b] for d in per_map] for s in seeds] for b in budgets], dtype=float)
    return budgets, x.reshape(len(budgets), len(seeds), len(labels))


def log_steps_axis(ax, budgets: list[int]) -> None:
    """Log x axis of environment steps labelled 10k / 100k / 1M (1-2-5 steps within one
    decade), so tick labels never crowd one another."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    low, high = min(budgets) / 1.3, max(budgets) * 1.3
    ax.set_xscale("log")
    ax.set_xlim(low, high)
    decades = [
        10.0**k for k in range(int(np.floor(np.log10(low))), int(np.ceil(np.log10(high))) + 1)
    ]
    ticks = [t for t in decades if low <= t <= high]
    if len(ticks) < 2:
        ticks = [t * m for t in decades for m in (1, 2, 5) if low <= t * m <= high]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(FuncFormatter(_si))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _anytime_figure(source: Path, results, maps, baseline, path: Path) -> Path | None:
    """Score against environment steps at the budget points: per training map (shared y
    scale) and over all maps, the IQM over seeds with its 95 % bootstrap band
    (``study.stats.iqm_intervals``) of the validated reading, the last reading's IQM dotted,
    the ceiling and the wall follower."""
    from study import stats

    curves = {
        reading: anytime_scores(source, results, reading) for reading in ("validated", "last")
    }
    if not curves["validated"]:
        return None
    panels = list(maps) + (["all maps"] if len(maps) > 1 else [])
    cols = min(3, len(panels))
    rows = (len(panels) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.3 * cols, 3.4 * rows), squeeze=False,
                             sharey=True)  # fmt: skip
    for ax in axes.flat[len(panels) :]:
        ax.axis("off")
    banded = False
    for ax, panel in zip(axes.flat, panels):
        labels = maps if panel == "all maps" else [panel]
        budgets_seen: list[int] = []
        for learner in LEARNERS:
            for reading, style in (("validated", "-"), ("last", ":")):
                budgets, x = panel_scores(curves[reading], learner, labels)
                if not budgets or x.shape[1] == 0:
                    continue
                budgets_seen = budgets
                if reading == "validated" and x.shape[1] >= MIN_SEEDS:
                    band = stats.iqm_intervals(x, reps=1000)
                    iqm = [b.value for b in band]
                    ax.fill_between(budgets, [b.low for b in band], [b.high for b in band],
                                    color=COLOR[learner], alpha=0.2, linewidth=0)  # fmt: skip
                    banded = True
                else:
                    iqm = stats.iqm(x.reshape(len(budgets), -1), axis=1).tolist()
                solid = reading == "validated"
                ax.plot(budgets, iqm, style, color=COLOR[learner], marker="." if solid else None,
                        linewidth=1.6 if solid else 1.2)  # fmt: skip
        ax.axhline(1.0, color="tab:red", linestyle="--", linewidth=1)
        walls = [baseline[m]["mean_score"] for m in labels if m in (baseline or {})]
        if walls:
            ax.axhline(statistics.fmean(walls), color="black", linestyle="-.", linewidth=1)
        if budgets_seen:
            log_steps_axis(ax, budgets_seen)
        ax.set(title=panel, xlabel="environment steps (log scale)")
        ax.grid(alpha=0.3, which="major")
    for ax in axes[:, 0]:
        ax.set_ylabel("test score (1 = ceiling)")
    handles = [
        plt.Line2D([], [], color=COLOR[k], marker=".", label=f"{LABEL[k]}, validated: IQM over "
                   "seeds" + (", 95 % CI band" if banded else "")) for k in LEARNERS
    ] + [
        plt.Line2D([], [], color=COLOR[k], linestyle=":", label=f"{LABEL[k]}, last: IQM")
        for k in LEARNERS
    ] + [
        plt.Line2D([], [], color="tab:red", linestyle="--", label="ceiling"),
        plt.Line2D([], [], color="black", linestyle="-.", label="wall follower"),
    ]  # fmt: skip
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8,
               bbox_to_anchor=(0.5, -0.02))  # fmt: skip
    fig.tight_layout(rect=(0, 0.1 if rows == 1 else 0.06, 1, 1))
    return save_figure(fig, path)


def anytime_lines(preset) -> list[str]:
    """What a point of the budget-point curves is, in words."""
    return [
        f"At {preset.curve_points} budget points, log-spaced from {_pct(preset.curve_first)} to "
        f"100 % of the {preset.step_budget:,}-step budget, each run stopped at its first "
        "boundary (a Q-learning episode, a NEAT generation) at or after the point and tested "
        f"both readings of its agent on {preset.curve_episodes} test starts per training track "
        "(`curve.csv` in each run folder). A point at budget B is the agent after B environment "
        "steps of a run whose schedules were set for the full budget (Q-learning's epsilon and "
        "alpha decay, NEAT's budget-limited last generation), not a separate run with budget "
        "B. Solid: the validated reading's IQM over seeds, with its 95 % bootstrap band when "
        f"there are at least {MIN_SEEDS} seeds; dotted: the last reading's IQM. A NEAT point "
        "before its first generation has ended shows the first generation's champion.",
    ]


def schedule_lines(preset) -> list[str]:
    """How Q-learning's schedules are tied to the step budget."""
    from study.q_run import budget_decay_steps

    p = preset
    table_i = (p.q_epsilon_start, p.q_epsilon_end, p.q_alpha_start, p.q_alpha_end) == (
        0.8,
        0.001,
        0.8,
        0.4,
    )
    values = (
        f"Q-learning's epsilon ({p.q_epsilon_start:g} -> {p.q_epsilon_end:g}) and alpha "
        f"({p.q_alpha_start:g} -> {p.q_alpha_end:g}), "
        + ("Table I's values, " if table_i else "not Table I's values (0.8 -> 0.001, 0.8 -> 0.4), ")
    )
    if p.q_decay_over == "episodes":
        return [
            values + f"decay by episodes and reach their floors at {_pct(p.q_decay_fraction)} of "
            f"the {p.q_episodes:,} episodes, then stay there (exponential form, set at the start "
            "of each episode), as in `study qlearn`.",
        ]
    return [
        values + f"decay by environment steps and reach their floors at "
        f"{_pct(p.q_decay_fraction)} of the step budget "
        f"({budget_decay_steps(p.step_budget, p.q_decay_fraction):,} steps), then stay there "
        "(exponential form, set at the start of each episode); `study qlearn` keeps the "
        "study's episode-based schedule (floors at half of its 30,000 episodes).",
    ]


def readings_lines(preset) -> list[str]:
    """Where the study can be read two ways: what it says, what this report ran, and the
    ``--config`` key that runs the other reading (the study, Tables I-II and "Car
    Configuration")."""
    from sim.actions import action_set

    actions = action_set(preset.actions)
    pure_turns = [a for a in actions if a.turn and not a.accel]
    turn = (
        "turns on the spot"
        if pure_turns and not any(a.moves for a in pure_turns)
        else "moves its speed in px along the new heading"
        if pure_turns
        else "no pure turn in the set"
    )
    rows = [
        (
            "Table I: 10,000 test episodes; the text: 100",
            f"{preset.test_episodes:,}",
            "`test_episodes`",
        ),
        (
            "epsilon's floor: Table I 0.001; the text 0.01",
            f"{preset.q_epsilon_end:g}",
            "`q_epsilon_end`",
        ),
        (
            "six actions listed; the Q-table's shape names 3",
            f"{len(actions)} (`{preset.actions}`)",
            '`actions = "three"`',
        ),
        (
            "a pure turn covers no distance",
            f"a pure turn {turn}",
            '`actions = "study_in_place"` (or `"three_in_place"`)',
        ),
        ("no top speed named", f"{TOP_SPEED} px per step", "`sim.CarParams.max_speed`"),
    ]
    return [
        "Where the study can be read two ways, this report ran the reading below; the key "
        "runs the other one (`study compare --config`):",
        "",
        "| the study | this report | key |",
        "|---|---|---|",
        *[f"| {said} | {ran} | {key} |" for said, ran, key in rows],
    ]


def saturation_lines(results: list[dict], preset) -> list[str]:
    """When NEAT's best fitness reached the fitness ceiling, and how the final agent was
    chosen."""
    neat = [r for r in results if r["learner"] == "neat" and r.get("fitness_ceiling")]
    if not neat:
        return []
    hit = sorted(r["ceiling_generation"] for r in neat if r["ceiling_generation"] is not None)
    lines = [
        f"NEAT's fitness (`{preset.neat_fitness}`) has a ceiling of "
        f"{neat[0]['fitness_ceiling']:.4g} per generation. The best genome reached it (within "
        f"0.1 %) in {len(hit)} of {len(neat)} runs"
        + (
            f", first at generation {hit[0]}, median {statistics.median(hit):g}; after that, "
            "fitness can no longer tell better drivers from worse ones"
            if hit
            else ""
        )
        + "."
    ]
    finals = [r["final_generation"] for r in neat if r.get("final_generation") is not None]
    if finals:
        lines.append(
            "The final NEAT agent is the generation champion with the best mean score on "
            f"{preset.validation_episodes} held-out start poses per training track (jittered "
            "starts from a seed no test uses), not the first genome to reach the fitness cap; "
            f"it came from generation {min(finals)} to {max(finals)} (median "
            f"{statistics.median(finals):g})."
        )
    return lines


def wall_time_phrase(seconds: float, invocations: int) -> str:
    """The report's statement of the study's wall time (every invocation of a resumed one)."""
    if invocations > 1:
        return f", {seconds:.0f} s of wall time over {invocations} invocations (resumed)"
    return f", {seconds:.0f} s of wall time"


def how_it_was_made(config_toml: str) -> list[str]:
    """The report's last section: the study's ``compare.toml`` (the command that started it,
    in its first lines, and every setting, resolved), quoted whole."""
    return [
        "## How this report was made",
        "",
        "The study's folder holds `compare.toml`: the command that started the study and every "
        "setting it ran with, resolved (command-line options over the `--config` file over the "
        "preset). `study compare --config compare.toml --out NEW` runs the same comparison "
        "again; `study report RUN_DIR` rebuilds this report without training.",
        "",
        "```toml",
        config_toml.rstrip("\n"),
        "```",
        "",
    ]


def aspects_section(out: Path, comparisons: list) -> list[str]:
    """The report's "Aspects" section (``study.aspects``): each learner's score against each
    aspect of the training tracks (``fig_aspects.png``) and one sentence per aspect on whether
    it separates the learners; nothing when no aspect takes two values."""
    if not comparisons:
        return []
    from study.aspects import aspect_lines
    from study.figures import aspect_trends

    figure = aspect_trends(comparisons, out / "fig_aspects.png")
    held = all(c.held for c in comparisons)
    intro = (
        "The training tracks vary one aspect at a time (`sim.trackgen.aspects`): each aspect's "
        "trend uses the base track and the two tracks that move it, the other four held."
        if held
        else "The training tracks' aspects (as measured, `sim.trackgen.measure`) vary together, "
        "so a trend against one aspect also carries the others' effects: read it as a "
        "description of these tracks, not as the effect of the aspect alone (the `aspects` "
        "track set, `study compare --tracks aspects`, holds the other four)."
    )
    return [
        "## Aspects",
        "",
        intro + " Each run is a point (its test score on its training track); the line is the "
        "least-squares fit to the runs, its band and the slopes' intervals a 95 % bootstrap "
        "that resamples seeds within each track. An aspect separates the learners when the "
        "interval of the difference of their slopes excludes 0. The intervals count the "
        "seeds' variation only: with one track per value, whatever else makes a track easy "
        "or hard is read as the aspect's effect.",
        "",
        *[f"- {s}" for s in aspect_lines(comparisons)],
        "",
        f"![score against each aspect]({figure.name})",
        "",
    ]


def write_report(
    out: Path,
    results: list[dict],
    preset,
    maps: list[str],
    seconds: float,
    command: str = "",
    baseline: dict[str, dict] | None = None,
    heldout: list[str] | None = None,
    planned: int | None = None,
    runs_from: Path | None = None,
    invocations: int = 1,
    config_toml: str | None = None,
) -> Path:
    """Write ``report.md`` and its ``fig_*.png`` figures into ``out``.

    ``maps`` are the training maps' labels (``results[i]["map"]``); ``heldout`` the tracks no
    run trained on; ``baseline`` (track -> test summary of the wall follower) the yardstick;
    ``seconds`` the study's wall time over its ``invocations`` (a resumed study counts every
    invocation: ``study.runs.StudyClock``; None when unknown); ``planned`` how many
    runs the study has in all (a partial study says how many are missing); ``runs_from`` the
    comparison's folder, whose ``runs/`` the learning curves are read from (default ``out``);
    ``config_toml`` the study's resolved ``compare.toml``, quoted in "How this report was made".
    """
    source = Path(runs_from) if runs_from is not None else out
    results = [with_track_summaries(source, r) for r in results]
    trained = sum(r["train_seconds"] for r in results)
    missing = (planned or len(results)) - len(results)
    heldout = heldout or []
    table = aggregate(results, maps)
    aspects = compare_aspects(results)
    tested = list(dict.fromkeys([t for r in results for t in r.get("train", [r["map"]])]
                                + [t for r in results for t in r["cross"]]))  # fmt: skip
    columns, bar_table, bar_baseline = bar_columns(table, results, maps, heldout, baseline)
    figs = {
        "score": _bars(bar_table, columns, "mean_score", out / "fig_score.png",
                       "score (progress per step / top speed)",
                       "Test score of the final agents", bar_baseline, ceiling=1.0),
        "success": _bars(bar_table, columns, "success_rate", out / "fig_success.png",
                         f"episodes finishing {preset.laps} laps", "Success rate", bar_baseline,
                         ceiling=1.0, unit_range=True),
        "crash": _bars(bar_table, columns, "crash_rate", out / "fig_crash.png", "crash rate",
                       "Crash rate over test episodes", bar_baseline, unit_range=True),
        "curves": _learning_curves(source, results, maps, out / "fig_learning.png"),
        "general": _heatmaps(results, maps, tested, out / "fig_generalisation.png"),
        "profiles": _profiles(results, maps, out / "fig_profiles.png"),
        "anytime": _anytime_figure(source, results, maps, bar_baseline, out / "fig_anytime.png"),
    }  # fmt: skip
    readings = reading_lines(results, maps, preset)  # none for runs made before the readings
    lines = [
        "# Q-learning vs NEAT: the comparison the study did not write",
        "",
        f"Generated from {len(results)} runs ({training_phrase(maps, results)} x "
        f"{preset.seeds} seeds x 2 learners; {trained:.0f} s of training summed over the runs"
        + (wall_time_phrase(seconds, invocations) if seconds is not None else "")
        + ")"
        + (f" made with `{command}`" if command else "")
        + "."
        + (f" **Partial study: {missing} of {planned} runs have not finished.**" if missing else "")
        + (
            " The command that started it and every setting it ran with are quoted at the end, "
            "in *How this report was made*."
            if config_toml
            else ""
        ),
        "",
        "## Conclusion",
        "",
        *[f"- {s}" for s in conclusion(table, maps, preset, baseline, results, heldout)],
        *[f"- {s}" for s in saturation_lines(results, preset)],
        *[f"- {s}" for s in separation_summary(aspects)],
        "",
        "## The task and its measures",
        "",
        f"A test episode asks the car to drive {preset.laps} laps as fast as it can, from the "
        "track's start pose (the first episode) or from a pose jittered by up to "
        f"{preset.jitter:g} px and ±15°. It ends on success, on a crash, or at the time limit "
        "(3 times the ceiling's time). The **score** is the car's signed progress along the "
        "centre line per step, relative to the ceiling: the centre line driven at top speed "
        "(score 1). A crashed or slow car is charged the whole time limit, so only a perfect "
        "drive scores 1. Laps count only forwards, after every checkpoint in order "
        "(`sim.laps`); the crash test sweeps the car's body over each step (`sim.footprint`).",
        "",
        "## Settings",
        "",
        "| setting | value |",
        "|---|---|",
        *[f"| {k} | {v} |" for k, v in asdict(preset).items()],
        "",
        "Both learners get the same number of environment steps: for NEAT every step of every "
        "car of every generation counts, for Q-learning every step of every training episode. "
        "Choosing either learner's final agent on validation poses, and the tests at the budget "
        "points, are not charged to the budgets. Wall times depend on the machine and its load.",
        "",
        *schedule_lines(preset),
        "",
        *readings_lines(preset),
        "",
        "## Results per training map (mean ± sd over seeds)",
        "",
        "| map | learner | "
        + " | ".join(t for t, _ in MEASURES.values())
        + " | steps to first lap | runs that lapped | env steps | train s |",
        "|---|---|" + "---|" * (len(MEASURES) + 4),
    ]
    for m in maps:
        for learner in LEARNERS:
            t = table[(learner, m)]
            cells = [_fmt(*t[key], digits) for key, (_, digits) in MEASURES.items()]
            lines.append(
                f"| {m} | {LABEL[learner]} | "
                + " | ".join(cells)
                + f" | {_fmt(*t['first_lap_steps'], 0)} | {t['lapped_seeds']}/{t['seeds']} | "
                f"{_fmt(*t['env_steps'], 0)} | {_fmt(*t['train_seconds'], 1)} |"
            )
    if baseline:
        lines += [
            "",
            "The wall follower (no training, one rule) on the same test episodes, per track:",
            "",
            "| track | " + " | ".join(t for t, _ in MEASURES.values()) + " |",
            "|---|" + "---|" * len(MEASURES),
        ]
        for name, b in baseline.items():
            cells = ["n/a" if b[k] is None else f"{b[k]:.{d}f}" for k, (_, d) in MEASURES.items()]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += [
        "",
        f"![score]({figs['score'].name})",
        "",
        f"![success rate]({figs['success'].name})",
        "",
        f"![crash rate]({figs['crash'].name})",
        "",
        f"![performance profiles]({figs['profiles'].name})",
        "",
        *(["## The final agents: validated and last", "", *readings, ""] if readings else []),
        *(
            [
                "## Learning at fixed budget points",
                "",
                *anytime_lines(preset),
                "",
                f"![score at budget points]({figs['anytime'].name})",
                "",
            ]
            if figs["anytime"]
            else []
        ),  # runs made before the budget points have no curve.csv
        "## Learning against environment steps",
        "",
        "During training: NEAT's champion of each generation on the validation poses, "
        "Q-learning's exploring training episodes.",
        "",
        f"![learning curves]({figs['curves'].name})",
        "",
        "## Generalisation to tracks not trained on",
        "",
        "Each trained agent was also tested on every other track of the comparison "
        f"({preset.cross_episodes} episodes each)"
        + (f", including {len(heldout)} held-out tracks no run trained on" if heldout else "")
        + ". Rows: what it was trained on.",
        "",
        f"![generalisation]({figs['general'].name})",
        "",
    ]
    lines += aspects_section(out, aspects)
    if config_toml:
        lines += how_it_was_made(config_toml)
    return write_atomic(out / "report.md", "\n".join(lines) + "\n")
