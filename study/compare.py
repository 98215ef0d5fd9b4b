"""``study compare``: both learners on every map, several seeds, equal environment-step budgets.

Each run (learner x map x seed) trains until it has spent the step budget (every step of every
car counts for NEAT; every step of every episode for Q-learning), then its final agent is tested
on its own map (``test_episodes`` episodes, starts jittered, see ``study.evaluate``) and on every
other map (``cross_episodes`` each), which measures what the study claims and never measured:
whether the agents generalise to tracks they were not trained on. Runs go to
``<out>/runs/<learner>-<map>-s<seed>/`` and are skipped on ``--resume`` when complete. The
report (``report.md`` and its figures) is written from the results by ``study.report``.
"""

from __future__ import annotations

import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import sim
from study.runs import Progress, prepare_run_dir, read_run_info, write_json, write_run_info


@dataclass(frozen=True)
class ComparePreset:
    """The budgets of one comparison (a CleanRL-style table of visible settings)."""

    seeds: int  #: seeds per learner and map
    step_budget: int  #: environment steps per run, both learners
    test_episodes: int  #: test episodes on the training map
    cross_episodes: int  #: test episodes on each other map
    jitter: float  #: start-pose jitter of test episodes, px
    max_steps: int  #: steps per episode / per generation
    neat_pop: int  #: NEAT population size
    neat_max_generations: int  #: NEAT generation cap (the budget usually stops it first)
    q_episodes: int  #: Q-learning episode cap (the budget usually stops it first)
    q_decay_fraction: float  #: Q schedules reach their floors at this fraction of q_episodes


COMPARE_PRESETS = {
    "quick": ComparePreset(
        seeds=3, step_budget=300_000, test_episodes=10, cross_episodes=3, jitter=10.0,
        max_steps=2000, neat_pop=50, neat_max_generations=200, q_episodes=3000,
        q_decay_fraction=0.1,
    ),
    "paper": ComparePreset(
        seeds=5, step_budget=20_000_000, test_episodes=100, cross_episodes=10, jitter=10.0,
        max_steps=2000, neat_pop=200, neat_max_generations=100, q_episodes=30_000,
        q_decay_fraction=0.5,
    ),
}  # fmt: skip


def run_one(job: dict[str, Any]) -> dict[str, Any]:
    """Train one learner on one map with one seed, then test it everywhere (a worker task)."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    preset = ComparePreset(**job["preset"])
    out = Path(job["out"])
    done = out / "result.json"
    if done.is_file():
        return json.loads(done.read_text())
    out.mkdir(parents=True, exist_ok=True)
    track = sim.load_track(job["map"])
    if job["learner"] == "neat":
        summary, agent = _train_neat(track, out, preset, job["seed"])
    else:
        summary, agent = _train_q(track, out, preset, job["seed"])
    from study.evaluate import run_episodes, summarize

    own = summarize(
        run_episodes(agent, track, preset.test_episodes, max_steps=preset.max_steps,
                     jitter=preset.jitter, seed=job["seed"])
    )  # fmt: skip
    cross = {}
    for other in job["all_maps"]:
        if other != job["map"]:
            cross[other] = summarize(
                run_episodes(agent, sim.load_track(other), preset.cross_episodes,
                             max_steps=preset.max_steps, jitter=preset.jitter, seed=job["seed"])
            )  # fmt: skip
    result = {
        "learner": job["learner"],
        "map": job["map"],
        "seed": job["seed"],
        "env_steps": summary["env_steps"],
        "train_seconds": summary["train_seconds"],
        "first_lap_env_steps": summary["first_lap_env_steps"],
        "first_lap_seconds": summary.get("first_lap_seconds"),
        "test": own,
        "cross": cross,
    }
    write_json(done, result)
    return result


def _train_neat(track, out: Path, preset: ComparePreset, seed: int):
    from neatlite.config import Config
    from study.agents import neat_agent
    from study.neat_run import preset_config_path, run_neat

    config = Config.from_file(preset_config_path("paper")).replace(
        neat={"pop_size": preset.neat_pop}
    )
    summary = run_neat(
        track, out, config=config, generations=preset.neat_max_generations, seed=seed,
        max_steps=preset.max_steps, progress=False, step_budget=preset.step_budget,
    )  # fmt: skip
    from neatlite.genome import Genome

    return summary, neat_agent(Genome.load(out / "best_genome.json"), config)


def _train_q(track, out: Path, preset: ComparePreset, seed: int):
    from qlearn import QLearner
    from study.agents import q_agent
    from study.q_run import preset_qconfig, run_qlearning

    cfg = preset_qconfig(
        "paper", train_episodes=preset.q_episodes, test_episodes=1, max_steps=preset.max_steps,
        decay_fraction=preset.q_decay_fraction, seed=seed,
    )  # fmt: skip
    summary = run_qlearning(
        track, out, cfg=cfg, seed=seed, step_budget=preset.step_budget, progress=False
    )
    return summary, q_agent(QLearner.load(out / "qtable.npz"), cfg)


def job_dir(out: Path, learner: str, map_name: str, seed: int) -> Path:
    """The folder of one run of a comparison: ``<out>/runs/<learner>-<map>-s<seed>``."""
    return out / "runs" / f"{learner}-{map_name}-s{seed}"


def make_jobs(
    out: Path, maps: list[str], preset: ComparePreset, first_seed: int = 0
) -> list[dict[str, Any]]:
    """One job per map, seed (``first_seed`` .. ``first_seed + seeds - 1``) and learner."""
    jobs = []
    for name in maps:
        for seed in range(first_seed, first_seed + preset.seeds):
            for learner in ("qlearn", "neat"):
                jobs.append(
                    {
                        "learner": learner,
                        "map": name,
                        "seed": seed,
                        "all_maps": maps,
                        "preset": asdict(preset),
                        "out": str(job_dir(out, learner, name, seed)),
                    }
                )
    return jobs


def resolve_maps(spec: str) -> list[str]:
    """``"all"`` or comma-separated names -> the maps, each once, in the order given."""
    names = sim.list_tracks()
    if spec == "all":
        return names
    chosen = list(dict.fromkeys(m.strip() for m in spec.split(",") if m.strip()))
    if not chosen:
        raise ValueError(f"--maps {spec!r} names no map; use 'all' or some of: {', '.join(names)}")
    for m in chosen:
        sim.load_track(m)  # an unknown name raises TrackError listing the bundled ones
    return chosen


def run_compare(args) -> int:
    """The ``study compare`` command."""
    from dataclasses import replace

    from study.cli import apply_resume
    from study.report import write_report
    from study.runs import default_run_dir

    args = apply_resume(args)
    preset = COMPARE_PRESETS[args.preset]
    overrides = {
        "seeds": args.seeds,
        "step_budget": args.budget,
        "test_episodes": args.test_episodes,
    }
    preset = replace(preset, **{k: v for k, v in overrides.items() if v is not None})
    maps = resolve_maps(args.maps)
    if args.resume is not None:
        out = args.resume  # apply_resume has checked that it holds a compare run
        saved = read_run_info(out).get("preset")
        if saved is not None and saved != asdict(preset):
            changed = sorted(k for k, v in asdict(preset).items() if saved.get(k) != v)
            raise ValueError(
                f"--resume {out}: a resumed comparison keeps its settings ({', '.join(changed)} "
                "would change); start a new comparison with --out instead"
            )
    else:
        out = prepare_run_dir(args.out or default_run_dir("compare", args.preset, None))
        write_run_info(out, "compare", vars(args), preset=asdict(preset), maps=maps)
    jobs = make_jobs(out, maps, preset, first_seed=args.seed)
    workers = args.jobs or min(2, os.cpu_count() or 1)
    print(
        f"compare: {len(maps)} maps x {preset.seeds} seeds x 2 learners = {len(jobs)} runs, "
        f"{preset.step_budget:,} env steps each, {workers} workers -> {out}",
        flush=True,
    )
    _warm_radar_tables(maps)
    progress = Progress(len(jobs), "compare")
    results = []
    started = time.perf_counter()
    if workers == 1:
        for i, job in enumerate(jobs):
            results.append(run_one(job))
            progress.update(i + 1, _line(results[-1]))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for i, result in enumerate(pool.map(run_one, jobs)):
                results.append(result)
                progress.update(i + 1, _line(result))
    write_json(out / "results.json", results)
    baseline = baseline_results(maps, preset, args.seed)
    write_json(out / "baseline.json", baseline)
    command = " ".join(["study", *sys.argv[1:]]) if sys.argv[1:2] == ["compare"] else ""
    seconds = time.perf_counter() - started
    report = write_report(out, results, preset, maps, seconds, command, baseline=baseline)
    print(f"report: {report}")
    if args.report_dir is not None:
        import shutil

        target = Path(args.report_dir)
        target.mkdir(parents=True, exist_ok=True)
        for f in [report, *out.glob("fig_*.png")]:
            shutil.copy2(f, target / f.name)
        print(f"report copied to {target}")
    return 0


def baseline_results(maps: list[str], preset: ComparePreset, seed: int) -> dict[str, dict]:
    """The hand-written wall follower (``sim.drivers.follow_walls``, no learning) tested on every
    map exactly as the trained agents are: a yardstick for both learners."""
    from sim.drivers import follow_walls
    from study.agents import Agent
    from study.evaluate import run_episodes, summarize

    agent = Agent("baseline", Path("sim/drivers.py"), lambda obs: int(follow_walls(obs)[0]))
    return {
        m: summarize(
            run_episodes(
                agent,
                sim.load_track(m),
                preset.test_episodes,
                max_steps=preset.max_steps,
                jitter=preset.jitter,
                seed=seed,
            )
        )  # fmt: skip
        for m in maps
    }


def _warm_radar_tables(maps: list[str]) -> None:
    """Build (or load) each map's radar table once, in this process, before workers start,
    so that the disk cache serves every worker."""
    from sim.radar import RadarTable

    for name in maps:
        track = sim.load_track(name)
        RadarTable.for_track(track.wall)


def _line(r: dict) -> str:
    return (
        f"{r['learner']:6s} {r['map']:12s} seed {r['seed']}: laps {r['test']['mean_laps']:.1f}, "
        f"crash rate {r['test']['crash_rate']:.2f}"
    )
