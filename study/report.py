"""The comparison report: tables, figures and the conclusion the study never wrote, all computed
from ``results.json`` of ``study compare`` (nothing in the text is typed in by hand)."""

from __future__ import annotations

import json
import statistics
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from study.compare import job_dir
from study.figures import plt, save_figure
from study.runs import write_atomic

LEARNERS = ("neat", "qlearn")
LABEL = {"neat": "NEAT", "qlearn": "Q-learning"}
COLOR = {"neat": "tab:green", "qlearn": "tab:blue"}


def _mean_sd(values: list[float]) -> tuple[float, float]:
    if not values:
        return float("nan"), float("nan")
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return statistics.fmean(values), sd


def _fmt(mean: float, sd: float, digits: int = 2) -> str:
    if mean != mean:
        return "n/a"
    return f"{mean:.{digits}f} ± {sd:.{digits}f}"


def aggregate(results: list[dict], maps: list[str]) -> dict[tuple[str, str], dict[str, Any]]:
    """Per (learner, map): the seeds' test metrics, first-lap costs and budgets."""
    table = {}
    for learner in LEARNERS:
        for m in maps:
            runs = [r for r in results if r["learner"] == learner and r["map"] == m]
            lapped = [r for r in runs if r["first_lap_env_steps"] is not None]
            table[(learner, m)] = {
                "seeds": len(runs),
                "laps": _mean_sd([r["test"]["mean_laps"] for r in runs]),
                "crash": _mean_sd([r["test"]["crash_rate"] for r in runs]),
                "distance": _mean_sd([r["test"]["mean_distance"] for r in runs]),
                "first_lap_steps": _mean_sd([r["first_lap_env_steps"] for r in lapped]),
                "first_lap_seconds": _mean_sd(
                    [r["first_lap_seconds"] for r in lapped if r["first_lap_seconds"] is not None]
                ),
                "lapped_seeds": len(lapped),
                "env_steps": _mean_sd([r["env_steps"] for r in runs]),
                "train_seconds": _mean_sd([r["train_seconds"] for r in runs]),
                "cross_laps": [
                    c["mean_laps"] for r in runs for k, c in r["cross"].items() if k != m
                ],
                "cross_crash": [
                    c["crash_rate"] for r in runs for k, c in r["cross"].items() if k != m
                ],
            }
    return table


def generalisation_matrix(results: list[dict], maps: list[str], learner: str) -> np.ndarray:
    """Mean test laps with rows = training map, columns = test map (diagonal: own map)."""
    grid = np.full((len(maps), len(maps)), np.nan)
    for i, train_map in enumerate(maps):
        runs = [r for r in results if r["learner"] == learner and r["map"] == train_map]
        if not runs:
            continue
        for j, test_map in enumerate(maps):
            if i == j:
                vals = [r["test"]["mean_laps"] for r in runs]
            else:
                vals = [r["cross"][test_map]["mean_laps"] for r in runs if test_map in r["cross"]]
            grid[i, j] = statistics.fmean(vals) if vals else np.nan
    return grid


def _bars(table, maps, key, path: Path, ylabel: str, title: str, log=False) -> Path:
    fig, ax = plt.subplots(figsize=(8, 3.6))
    x = np.arange(len(maps))
    for k, learner in enumerate(LEARNERS):
        means = [table[(learner, m)][key][0] for m in maps]
        sds = [table[(learner, m)][key][1] for m in maps]
        ax.bar(x + (k - 0.5) * 0.38, means, 0.38, yerr=sds, capsize=3,
               label=LABEL[learner], color=COLOR[learner])  # fmt: skip
    ax.set_xticks(x, maps, rotation=20)
    ax.set(ylabel=ylabel, title=title)
    if log:
        ax.set_yscale("log")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    return save_figure(fig, path)


def _learning_curves(out: Path, results, maps, path: Path) -> Path:
    cols = 3
    rows = (len(maps) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(12, 3.2 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, m in zip(axes.flat, maps):
        ax.axis("on")
        for r in results:
            if r["map"] != m:
                continue
            xs, ys = _curve(job_dir(out, r["learner"], m, r["seed"]), r["learner"])
            ax.plot(xs, ys, color=COLOR[r["learner"]], alpha=0.6, linewidth=1)
        ax.set(title=m, xlabel="environment steps", ylabel="laps (best car / episode)")
        ax.grid(alpha=0.3)
    handles = [plt.Line2D([], [], color=COLOR[k], label=LABEL[k]) for k in LEARNERS]
    fig.legend(handles=handles, loc="upper right")
    fig.tight_layout()
    return save_figure(fig, path)


def _curve(run_dir: Path, learner: str) -> tuple[list[int], list[float]]:
    """Laps during training against environment steps spent so far."""
    xs, ys, spent = [], [], 0
    if learner == "neat":
        path = run_dir / "generations.json"
        for g in json.loads(path.read_text()) if path.is_file() else []:
            spent += g["env_steps"]
            xs.append(spent)
            ys.append(g["max_laps"])
    else:
        path = run_dir / "train.json"
        for e in json.loads(path.read_text()) if path.is_file() else []:
            spent += e["length"]
            xs.append(spent)
            ys.append(e.get("laps") or 0)
    return xs, ys


def _heatmaps(results, maps, path: Path) -> Path:
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True, constrained_layout=True)
    grids = [generalisation_matrix(results, maps, learner) for learner in LEARNERS]
    vmax = max(1.0, float(np.nanmax([np.nanmax(g) for g in grids])))
    for ax, learner, grid in zip(axes, LEARNERS, grids):
        im = ax.imshow(grid, vmin=0, vmax=vmax, cmap="viridis")
        for (i, j), v in np.ndenumerate(grid):
            ax.text(j, i, "" if v != v else f"{v:.1f}", ha="center", va="center",
                    color="white" if v < vmax / 2 else "black", fontsize=8)  # fmt: skip
        ax.set_xticks(range(len(maps)), maps, rotation=45, ha="right", fontsize=8)
        ax.set_yticks(range(len(maps)), maps, fontsize=8)
        ax.set(xlabel="test map", title=f"{LABEL[learner]}: mean laps")
    axes[0].set_ylabel("training map")
    fig.colorbar(im, ax=axes, shrink=0.8)
    return save_figure(fig, path)


def conclusion(table, maps, preset) -> list[str]:
    """The conclusion, as sentences computed from the aggregated numbers."""
    lines = []
    wins = {"neat": [], "qlearn": [], "tie": []}
    for m in maps:
        n, q = table[("neat", m)]["laps"][0], table[("qlearn", m)]["laps"][0]
        wins["neat" if n > q else "qlearn" if q > n else "tie"].append(m)
    lines.append(
        f"At an equal budget of {preset.step_budget:,} environment steps per run "
        f"({preset.seeds} seeds per map and learner), NEAT's final agents completed more test "
        f"laps than Q-learning's on {len(wins['neat'])} of {len(maps)} maps"
        + (f" ({', '.join(wins['neat'])})" if wins["neat"] else "")
        + f", fewer on {len(wins['qlearn'])}"
        + (f" ({', '.join(wins['qlearn'])})" if wins["qlearn"] else "")
        + f" and as many on {len(wins['tie'])}."
    )
    for learner in LEARNERS:
        laps = [table[(learner, m)]["laps"][0] for m in maps]
        crash = [table[(learner, m)]["crash"][0] for m in maps]
        lapped = sum(table[(learner, m)]["lapped_seeds"] for m in maps)
        runs = sum(table[(learner, m)]["seeds"] for m in maps)
        lines.append(
            f"{LABEL[learner]}: {statistics.fmean(laps):.2f} laps per test episode on average "
            f"over the maps, crash rate {statistics.fmean(crash):.2f}; {lapped} of {runs} runs "
            "completed a lap during training."
        )
    lines += _speed_sentences(table, maps)
    lines += _generalisation_sentences(table, maps)
    return lines


def _speed_sentences(table, maps) -> list[str]:
    out = []
    both = [
        m for m in maps
        if table[("neat", m)]["lapped_seeds"] and table[("qlearn", m)]["lapped_seeds"]
    ]  # fmt: skip
    if both:
        ratio = [
            table[("qlearn", m)]["first_lap_steps"][0] / table[("neat", m)]["first_lap_steps"][0]
            for m in both
        ]
        out.append(
            f"Sample cost of the first lap: on the {len(both)} maps where both learners lapped, "
            f"Q-learning needed {statistics.median(ratio):.2f} times NEAT's environment steps "
            "(median over maps of the ratio of seed means; above 1 means NEAT needed fewer)."
        )
    n_sec = statistics.fmean([table[("neat", m)]["train_seconds"][0] for m in maps])
    q_sec = statistics.fmean([table[("qlearn", m)]["train_seconds"][0] for m in maps])
    out.append(
        f"Wall time for the same budget: a NEAT run took {n_sec:.1f} s and a Q-learning run "
        f"{q_sec:.1f} s on average (NEAT steps its whole population at once with numpy; "
        "Q-learning steps one car at a time)."
    )
    return out


def _generalisation_sentences(table, maps) -> list[str]:
    out = []
    for learner in LEARNERS:
        laps = [v for m in maps for v in table[(learner, m)]["cross_laps"]]
        crash = [v for m in maps for v in table[(learner, m)]["cross_crash"]]
        if laps:
            out.append(
                f"Generalisation, {LABEL[learner]}: on maps it was not trained on, "
                f"{statistics.fmean(laps):.2f} laps per episode and crash rate "
                f"{statistics.fmean(crash):.2f} ({len(laps)} agent x map pairs)."
            )
    return out


def _baseline_sentence(baseline, maps) -> list[str]:
    if not baseline:
        return []
    laps = statistics.fmean(baseline[m]["mean_laps"] for m in maps)
    crash = statistics.fmean(baseline[m]["crash_rate"] for m in maps)
    return [
        f"- Yardstick: the hand-written wall follower (`sim.drivers.follow_walls`, no learning), "
        f"tested the same way, drove {laps:.2f} laps per test episode on average over the maps, "
        f"crash rate {crash:.2f}."
    ]


def _baseline_table(baseline, maps) -> list[str]:
    if not baseline:
        return []
    rows = [
        "",
        "The hand-written wall follower on the same test episodes (no training, one rule):",
        "",
        "| map | laps / test episode | crash rate | distance (px) |",
        "|---|---|---|---|",
    ]
    for m in maps:
        b = baseline[m]
        rows.append(
            f"| {m} | {b['mean_laps']:.2f} | {b['crash_rate']:.2f} | {b['mean_distance']:.0f} |"
        )
    return rows


def write_report(
    out: Path,
    results: list[dict],
    preset,
    maps: list[str],
    seconds: float,
    command: str = "",
    baseline: dict[str, dict] | None = None,
) -> Path:
    """Write ``report.md`` and its ``fig_*.png`` figures into ``out``.

    ``baseline`` (map -> test summary of the hand-written driver) adds a yardstick table.
    """
    table = aggregate(results, maps)
    figs = {
        "laps": _bars(table, maps, "laps", out / "fig_laps.png", "laps per test episode",
                      "Laps of the final agents (mean ± sd over seeds)"),
        "crash": _bars(table, maps, "crash", out / "fig_crash.png", "crash rate",
                       "Crash rate of the final agents over test episodes"),
        "first": _bars(table, maps, "first_lap_steps", out / "fig_first_lap.png",
                       "environment steps", "Steps until the first full lap", log=True),
        "curves": _learning_curves(out, results, maps, out / "fig_learning.png"),
        "general": _heatmaps(results, maps, out / "fig_generalisation.png"),
    }  # fmt: skip
    lines = [
        "# Q-learning vs NEAT: the comparison the study did not write",
        "",
        f"Generated by `study compare` from {len(results)} runs in {seconds:.0f} s "
        f"({len(maps)} maps x {preset.seeds} seeds x 2 learners)"
        + (f" with `{command}`" if command else "")
        + ".",
        "",
        "## Conclusion",
        "",
        *[f"- {s}" for s in conclusion(table, maps, preset)],
        *_baseline_sentence(baseline, maps),
        "",
        "## Settings",
        "",
        "| setting | value |",
        "|---|---|",
        *[f"| {k} | {v} |" for k, v in asdict(preset).items()],
        "",
        "Both learners get the same number of environment steps: for NEAT every step of every "
        "car of every generation counts, for Q-learning every step of every training episode. "
        "Test episodes start from the track's start pose (the first) and from poses jittered by "
        f"up to {preset.jitter:g} px and ±15°, so that a crash rate measures robustness rather "
        'than repeating one deterministic drive. "Steps to first lap" counts environment '
        'steps until some car first completed a lap during training; "seconds to first lap" '
        "is wall time until the end of the episode (Q-learning) or generation (NEAT) in which "
        "that happened. Wall times depend on the machine and its load.",
        "",
        "## Results per map (mean ± sd over seeds)",
        "",
        "| map | learner | laps / test episode | crash rate | distance (px) | "
        "steps to first lap | seconds to first lap | runs that lapped | env steps | train s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for m in maps:
        for learner in LEARNERS:
            t = table[(learner, m)]
            lines.append(
                f"| {m} | {LABEL[learner]} | {_fmt(*t['laps'])} | {_fmt(*t['crash'])} | "
                f"{_fmt(*t['distance'], 0)} | {_fmt(*t['first_lap_steps'], 0)} | "
                f"{_fmt(*t['first_lap_seconds'], 1)} | {t['lapped_seeds']}/{t['seeds']} | "
                f"{_fmt(*t['env_steps'], 0)} | {_fmt(*t['train_seconds'], 1)} |"
            )
    lines += _baseline_table(baseline, maps)
    lines += [
        "",
        f"![laps]({figs['laps'].name})",
        "",
        f"![crash rate]({figs['crash'].name})",
        "",
        f"![first lap]({figs['first'].name})",
        "",
        "## Learning against environment steps",
        "",
        f"![learning curves]({figs['curves'].name})",
        "",
        "## Generalisation to unseen maps",
        "",
        "Each trained agent was also tested on every other map "
        f"({preset.cross_episodes} episodes each). Rows: the map it was trained on.",
        "",
        f"![generalisation]({figs['general'].name})",
        "",
    ]
    return write_atomic(out / "report.md", "\n".join(lines) + "\n")
