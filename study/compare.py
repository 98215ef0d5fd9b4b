"""``study compare``: both learners on every map, several seeds, equal environment-step budgets.

Each run (learner x map x seed) trains until it has spent the step budget (every step of every
car counts for NEAT; every step of every episode for Q-learning), then its final agent is tested
on its own map (``test_episodes`` episodes, starts jittered, see ``study.evaluate``) and on every
other map (``cross_episodes`` each), which measures what the study claims and never measured:
whether the agents generalise to tracks they were not trained on. Both learners choose their
final agent alike, on held-out validation poses (``study.anytime``), and both readings are
tested on the same episodes: ``validated`` (the best-validated NEAT champion or Q-table; the
report's main numbers) and ``last`` (the last generation's champion, the last table). At
``curve_points`` budget points during training both readings are also tested (``curve.csv``).
Q-learning's epsilon and alpha decay by environment steps, reaching their floors at
``q_decay_fraction`` of the step budget. Runs go to
``<out>/runs/<learner>-<map>-s<seed>/`` and are skipped on ``--resume`` when complete. The
report (``report.md`` and its figures) is written from the results by ``study.report``.

The settings come from the preset, a ``--config`` TOML file and the command line's options, in
rising precedence (``study.compare_config``); the study records them, resolved, in
``<out>/compare.toml``, which ``--resume`` keeps and the report quotes.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Mapping
from dataclasses import MISSING, asdict, dataclass, fields
from pathlib import Path
from typing import Any

import sim
from study.anytime import CurvePlan, budget_points
from study.compare_config import CompareConfig
from study.executors import Executor, LocalExecutor, RayExecutor, default_workers
from study.presets import ComparePreset, learners_of
from study.runs import (
    Progress,
    RunFolderError,
    StudyClock,
    copy_report,
    job_dir,
    open_run_folder,
    read_run_info,
    read_wall_times,
    write_atomic,
    write_csv,
    write_json,
)


def run_one(job: dict[str, Any]) -> dict[str, Any]:
    """Train one learner on its training track(s) with one seed, then test it on them and on
    every other track of the comparison (a worker task)."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    preset = ComparePreset(**job["preset"])
    out = Path(job["out"])
    done = out / "result.json"
    if done.is_file():
        return json.loads(done.read_text())
    out.mkdir(parents=True, exist_ok=True)
    train = [sim.load_track(name) for name in job["train"]]
    plan = curve_plan(train, preset, job["seed"])
    draw = job.get("figures", True)  # a job of an older study has no such key
    if job["learner"] == "neat":
        summary, agents = _train_neat(train, out, preset, job["seed"], plan, draw)
    else:
        summary, agents = _train_q(train, out, preset, job["seed"], plan, draw)
    from study.evaluate import as_rows, run_episodes
    from study.measures import summarize

    rows, readings = [], {}
    for reading, agent in agents.items():  # both readings on the same test episodes
        own, tracks, cross = [], {}, {}
        for name in dict.fromkeys(job["train"] + job["test"]):
            episodes = preset.test_episodes if name in job["train"] else preset.cross_episodes
            results = run_episodes(agent, sim.load_track(name), episodes, laps=preset.laps,
                                   jitter=preset.jitter, seed=job["seed"])  # fmt: skip
            rows += [{"reading": reading, "track": name, **row} for row in as_rows(results)]
            if name in job["train"]:
                own += results
                tracks[name] = summarize(results)
            else:
                cross[name] = summarize(results)
        readings[reading] = {"test": summarize(own), "tracks": tracks, "cross": cross}
    write_csv(out / "test_episodes.csv", rows)
    validated = readings["validated"]
    result = {
        "learner": job["learner"],
        "map": job["map"],
        "train": job["train"],
        "seed": job["seed"],
        "env_steps": summary["env_steps"],
        "train_seconds": summary["train_seconds"],
        "first_lap_env_steps": summary["first_lap_env_steps"],
        "first_lap_seconds": summary.get("first_lap_seconds"),
        "fitness_ceiling": summary.get("fitness_ceiling"),
        "ceiling_generation": summary.get("ceiling_generation"),
        "final_generation": summary.get("final_generation"),
        "final_env_steps": summary.get("final_env_steps"),  # when the validated agent was taken
        # the validated reading (the report's main numbers)
        "test": validated["test"],
        "tracks": validated["tracks"],  # the test summary per training track
        "cross": validated["cross"],
        "last": readings["last"],  # the same tests of the last reading
    }
    write_json(done, result)
    return result


def curve_plan(tracks, preset: ComparePreset, seed: int) -> CurvePlan:
    """The budget points of a run and its tests there (``study.anytime``), on the preset's
    action set (``sim.actions.ACTION_SETS``), which the run trains and is tested on."""
    from sim.actions import action_set

    points = budget_points(preset.step_budget, preset.curve_points, preset.curve_first)
    return CurvePlan(points=tuple(points), tracks=tuple(tracks), episodes=preset.curve_episodes,
                     validation_episodes=preset.validation_episodes, jitter=preset.jitter,
                     laps=preset.laps, seed=seed, actions=action_set(preset.actions))  # fmt: skip


def _train_neat(tracks, out: Path, preset: ComparePreset, seed: int, plan: CurvePlan,
                draw_figures: bool = True):  # fmt: skip
    """Evolve; the agents of both readings: the best-validated champion and the last one.
    The networks have one output per action of the plan's set."""
    from study.agents import neat_agent
    from study.neat_run import run_neat
    from study.presets import preset_neat_config

    config = preset_neat_config(
        "paper",
        neat={"pop_size": preset.neat_pop},
        genome={
            "num_outputs": len(plan.actions),
            "node_add_prob": preset.neat_node_prob, "node_delete_prob": preset.neat_node_prob,
            "conn_add_prob": preset.neat_conn_prob, "conn_delete_prob": preset.neat_conn_prob,
        },
    )  # fmt: skip
    summary = run_neat(
        tracks, out, config=config, generations=preset.neat_max_generations, seed=seed,
        max_steps=preset.max_steps, progress=False, step_budget=preset.step_budget,
        fitness=preset.neat_fitness, laps=preset.laps,
        validation_episodes=preset.validation_episodes, curve=plan, actions=plan.actions,
        draw_figures=draw_figures,
    )  # fmt: skip
    from neatlite.genome import Genome

    return summary, {
        reading: neat_agent(Genome.load(out / name), config, actions=plan.actions)
        for reading, name in (("validated", "best_genome.json"), ("last", "last_genome.json"))
    }


def _train_q(tracks, out: Path, preset: ComparePreset, seed: int, plan: CurvePlan,
             draw_figures: bool = True):  # fmt: skip
    """Train; the agents of both readings: the best-validated table and the last one. The
    schedules run by environment steps, reaching their floors at ``q_decay_fraction`` of the
    step budget (``study.q_run.budget_decay_steps``), or, with ``q_decay_over = "episodes"``,
    by episodes, at that fraction of the ``q_episodes`` cap (Table I's reading). The table
    has one column per action of the plan's set."""
    from qlearn import QLearner
    from study.agents import q_agent
    from study.anytime import BEST_TABLE
    from study.presets import preset_qconfig
    from study.q_run import budget_decay_steps, run_qlearning

    by_budget = preset.q_decay_over == "budget"  # else over q_episodes (decay_steps 0)
    decay_steps = (
        budget_decay_steps(preset.step_budget, preset.q_decay_fraction) if by_budget else 0
    )
    cfg = preset_qconfig(
        "paper", train_episodes=preset.q_episodes, test_episodes=1, max_steps=preset.max_steps,
        decay_steps=decay_steps, decay_fraction=None if by_budget else preset.q_decay_fraction,
        seed=seed,
        epsilon_start=preset.q_epsilon_start, epsilon_end=preset.q_epsilon_end,
        alpha_start=preset.q_alpha_start, alpha_end=preset.q_alpha_end,
    )  # fmt: skip
    if len(tracks) == 1:  # the fused trainer (numba; the reference path without it)
        from study.fastq.runs import train_q_batch

        (summary,) = train_q_batch(
            tracks[0],
            [out],
            [cfg],
            reward=preset.q_reward,
            step_budget=preset.step_budget,
            progress=False,
            threads=1,
            curves=[plan],
            actions=plan.actions,
            draw_figures=draw_figures,
        )
    else:  # a rotating list of tracks: the reference trainer
        summary = run_qlearning(
            tracks, out, cfg=cfg, step_budget=preset.step_budget, progress=False,
            reward=preset.q_reward, curve=plan, actions=plan.actions, draw_figures=draw_figures,
        )  # fmt: skip
    return summary, {
        reading: q_agent(QLearner.load(out / name), actions=plan.actions)
        for reading, name in (("validated", BEST_TABLE), ("last", "qtable.npz"))
    }


def make_jobs(
    out: Path, maps: list[str], preset: ComparePreset, first_seed: int = 0,
    heldout: list[str] | None = None, rotate: bool = False, draw_figures: bool = True,
) -> list[dict[str, Any]]:  # fmt: skip
    """One job per training map (or, with ``rotate``, one for the rotating list of all of
    them), seed (``first_seed`` .. ``first_seed + seeds - 1``) and learner. Each job is tested on
    its training map(s), on the other training maps, and on the ``heldout`` tracks; its run
    draws its own figures unless not ``draw_figures`` (the report draws its own either way)."""
    heldout = heldout or []
    plans = [("rotate", maps)] if rotate else [(name, [name]) for name in maps]
    jobs = []
    for label, train in plans:
        test = [m for m in maps if m not in train] + heldout
        for seed in range(first_seed, first_seed + preset.seeds):
            for learner in ("qlearn", "neat"):
                jobs.append(
                    {
                        "learner": learner,
                        "map": label,
                        "train": train,
                        "test": test,
                        "seed": seed,
                        "preset": asdict(preset),
                        "out": str(job_dir(out, learner, label, seed)),
                        "figures": draw_figures,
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


def training_tracks(
    tracks: str, maps: str, train_on: str | None
) -> tuple[list[str], list[str], bool]:
    """A track set's training tracks, its held-out tracks, and whether the runs rotate
    through the training tracks (one run on all of them) instead of training on each."""
    if tracks == "challenge":
        return (sim.list_tracks("challenge-train"), sim.list_tracks("challenge-test"),
                (train_on or "rotate") == "rotate")  # fmt: skip
    if tracks == "aspects":  # one aspect varied at a time: a run per track, by default
        return sim.list_tracks("aspects"), [], train_on == "rotate"
    return resolve_maps(maps), [], train_on == "rotate"


def run_compare(
    config: CompareConfig,
    out: Path | None = None,
    *,
    resume: bool = False,
    reuse: Path | None = None,
    executor: Executor | None = None,
    report_dir: Path | None = None,
    command: str = "",
    options: Mapping[str, Any] | None = None,
) -> Path:
    """Run the comparison ``config`` into the study folder ``out`` and write its report;
    returns the report's path. ``study compare`` calls it with the config its command line
    resolves (``study.compare_config.command_config``); a script can pass any
    ``CompareConfig`` (``resolve_config``).

    Args:
        config: every setting of the comparison.
        out: the study folder: a new one (``runs/compare-<preset>-<time>`` when None), or
            with ``resume`` the folder to continue, whose recorded settings must equal
            ``config``'s (more runs, never other ones).
        reuse: a finished comparison whose runs this one would make the same are copied, not
            trained (``reuse_runs``).
        executor: where the runs execute (``study.executors``): up to 2 local processes by
            default.
        report_dir: the report and its figures are also copied there.
        command: the command line the report quotes.
        options: the command's options, recorded in ``run.json`` (``study.runs.apply_resume``
            reads them back); the config's settings by default.

    Raises:
        RunFolderError: ``out`` cannot be used (not empty, not a compare folder, locked).
        ValueError: resuming with settings other than the folder's.
    """
    from study.compare_config import CONFIG_NAME, with_tracks
    from study.report import write_report

    preset, settings = config.preset, config.settings
    maps_option = settings.maps if isinstance(settings.maps, str) else ",".join(settings.maps)
    maps, heldout, rotate = training_tracks(settings.tracks, maps_option, settings.train_on)
    config = with_tracks(config, maps, rotate)
    recorded = {**(options or {}), **asdict(settings), "maps": maps_option}
    where = {"preset": asdict(preset), "maps": maps, "heldout": heldout, "rotate": rotate}
    out = open_run_folder(
        "compare", out, resume=resume, label=settings.preset, options=recorded, **where
    )
    if resume:
        refuse_changed_settings(out, config)
    else:
        write_atomic(out / CONFIG_NAME, config.to_toml(started_with(out)))
    jobs = make_jobs(out, maps, preset, first_seed=settings.seed, heldout=heldout, rotate=rotate,
                     draw_figures=settings.run_figures)  # fmt: skip
    if reuse is not None:
        reused = reuse_runs(jobs, Path(reuse))
        print(f"compare: {len(reused)} finished runs reused from {reuse}", flush=True)
    executor = executor or LocalExecutor(default_workers())
    print(
        f"compare: {len(maps)} training maps{' (rotating)' if rotate else ''}"
        f"{f' + {len(heldout)} held-out' if heldout else ''}, {preset.seeds} seeds, "
        f"2 learners = {len(jobs)} runs, "
        f"{preset.step_budget:,} env steps each, {executor.workers} workers "
        f"({executor_name(executor)}) -> {out}",
        flush=True,
    )
    results, clock = execute_runs(executor, jobs, out, "compare", maps + heldout)
    write_json(out / "results.json", results)
    baseline = baseline_results(maps + heldout, preset, settings.seed)
    write_json(out / "baseline.json", baseline)
    clock.save()
    labels = list(dict.fromkeys(job["map"] for job in jobs))
    report = write_report(out, results, preset, labels, clock.total, command,
                          baseline=baseline, heldout=heldout, planned=len(jobs),
                          invocations=clock.invocations,
                          config_toml=read_config_text(out))  # fmt: skip
    print(f"report: {report}")
    if report_dir is not None:
        print(f"report copied to {copy_report(report, report_dir)}")
    return report


def executor_name(executor: Executor) -> str:
    """``local`` or ``ray``: the ``--executor`` word of an executor."""
    return "ray" if isinstance(executor, RayExecutor) else "local"


def refuse_changed_settings(out: Path, config: CompareConfig) -> None:
    """Refuse to resume the study ``out`` with settings other than those it was started with:
    its ``compare.toml``, or for a folder made before that file, the preset in its
    ``run.json``.

    Raises:
        ValueError: naming what would change.
    """
    from study.compare_config import CONFIG_NAME, resolve_config

    saved = out / CONFIG_NAME
    if saved.is_file():
        refuse_changed_config(out, resolve_config({}, saved=saved), config)
        return
    recorded = read_run_info(out).get("preset")
    if recorded is None:
        return
    recorded = {**preset_defaults(), **recorded}  # a field added since the folder was made
    now = asdict(config.preset)
    if recorded != now:
        changed = sorted(k for k, v in now.items() if recorded.get(k) != v)
        raise ValueError(
            f"--resume {out}: a resumed comparison keeps its settings ({', '.join(changed)} "
            "would change); start a new comparison with --out instead"
        )


def reuse_runs(jobs: list[dict[str, Any]], source: Path) -> list[str]:
    """Copy into their folders the finished runs of the comparison ``source`` that ``jobs``
    would make the same, and return the run folders so filled.

    A run is the same when its learner, training map, seed, training and test tracks are, and
    its settings differ from the job's only in keys the learner does not read
    (``study.presets.learners_of``: ``q_*`` keys are Q-learning's, ``neat_*`` NEAT's; the
    number of seeds changes no run). Runs are deterministic given their settings and seed, so
    a reused run is the run this comparison would train. Each is copied to a temporary folder,
    then renamed into place: an interrupted copy leaves no half run behind.

    Raises:
        RunFolderError: ``source`` is not a ``study compare`` folder.
    """
    info = read_run_info(source)
    if info.get("command") != "compare":
        raise RunFolderError(f"--reuse {source}: not a `study compare` folder")
    theirs = {**preset_defaults(), **info.get("preset", {})}
    reused = []
    for job in jobs:
        target = Path(job["out"])
        found = job_dir(source, job["learner"], job["map"], job["seed"])
        if target.exists() or not (found / "result.json").is_file():
            continue
        changed = [k for k, v in job["preset"].items() if k != "seeds" and theirs.get(k) != v]
        result = json.loads((found / "result.json").read_text(encoding="utf-8"))
        same_tracks = result.get("train") == job["train"] and set(result.get("cross", {})) == set(
            job["test"]
        )
        if job["learner"] in learners_of(changed) or not same_tracks:
            continue
        partial = target.with_name(target.name + ".reusing")
        shutil.rmtree(partial, ignore_errors=True)
        shutil.copytree(found, partial)
        os.replace(partial, target)
        reused.append(str(target))
    return reused


def execute_runs(
    executor, jobs: list[dict[str, Any]], out: Path, label: str, tracks: list[str], line=None
) -> tuple[list[dict[str, Any]], StudyClock]:
    """Every job through ``run_one`` on ``executor`` (a finished run is read back, not
    retrained), after warming the ``tracks``' disk caches; a progress line per finished run
    (``line(job, result)``, else ``result_line``) and the study's wall time saved after each
    (``StudyClock``). The results come back in the jobs' order."""
    warm_radar_tables(tracks)
    progress = Progress(len(jobs), label)
    complete = {i for i, job in enumerate(jobs) if (Path(job["out"]) / "result.json").is_file()}
    progress.expect_done(len(complete))
    results: list[dict[str, Any]] = [{} for _ in jobs]
    clock = StudyClock(out)
    for count, (i, result) in enumerate(executor.run(run_one, jobs), start=1):
        results[i] = result
        clock.save()
        message = line(jobs[i], result) if line else result_line(result)
        progress.update(count, message, done=i in complete)
    return results, clock


@dataclass(frozen=True)
class StudyFolder:
    """A ``study compare`` folder read back: its recorded settings, its planned runs and the
    results of those that finished."""

    out: Path
    info: dict[str, Any]  #: its run.json
    preset: ComparePreset
    maps: list[str]  #: the training tracks
    heldout: list[str]
    jobs: list[dict[str, Any]]  #: every planned run (``make_jobs``)
    results: list[dict[str, Any]]  #: the finished runs' ``result.json``, in the jobs' order

    @property
    def name(self) -> str:
        return self.out.name

    @property
    def labels(self) -> list[str]:
        """The runs' training labels: the maps, or ``["rotate"]``."""
        return list(dict.fromkeys(job["map"] for job in self.jobs))

    @property
    def command(self) -> str:
        """The command line that started the study."""
        return " ".join(["study", *self.info.get("argv", [])])


def read_study_folder(out: Path, what: str = "read") -> StudyFolder:
    """A comparison's folder, its finished runs' results read from their ``result.json``.

    Raises:
        RunFolderError: ``out`` is not a ``study compare`` folder, or no run has finished
            (nothing to ``what``).
    """
    from study.runs import RunFolderError

    out = Path(out)
    info = read_run_info(out)
    if info.get("command") != "compare":
        raise RunFolderError(f"{out}: not a `study compare` run (run.json says "
                             f"{info.get('command')!r})")  # fmt: skip
    preset = ComparePreset(**info["preset"])
    maps, heldout = info.get("maps", []), info.get("heldout", [])
    jobs = make_jobs(out, maps, preset, info.get("args", {}).get("seed") or 0, heldout=heldout,
                     rotate=info.get("rotate", False))  # fmt: skip
    results = [
        json.loads((Path(job["out"]) / "result.json").read_text())
        for job in jobs
        if (Path(job["out"]) / "result.json").is_file()
    ]
    if not results:
        raise RunFolderError(f"{out}: no run has finished yet: there is nothing to {what}")
    return StudyFolder(out, info, preset, maps, heldout, jobs, results)


def report_from_folder(out: Path, target: Path | None = None) -> Path:
    """Rebuild the report of a comparison from its run folder, without training: from
    ``results.json``, or, for a partial study, from every finished run's ``result.json``.
    The wall follower's yardstick is read from ``baseline.json`` or measured again."""
    from study.report import write_report

    study = read_study_folder(out, "report")
    out, preset, jobs = study.out, study.preset, study.jobs
    baseline_path = out / "baseline.json"
    if baseline_path.is_file():
        baseline = json.loads(baseline_path.read_text())
    else:
        baseline = baseline_results(study.maps + study.heldout, preset, jobs[0]["seed"])
        write_json(baseline_path, baseline)
    times = read_wall_times(out)
    report = write_report(target or out, study.results, preset, study.labels,
                          sum(times) if times else None, study.command, baseline=baseline,
                          heldout=study.heldout, planned=len(jobs), runs_from=out,
                          invocations=len(times), config_toml=read_config_text(out))  # fmt: skip
    return report


def preset_defaults() -> dict[str, Any]:
    """The ``ComparePreset`` fields that have a default, with it: what a run folder made
    before such a field was added ran with."""
    return {f.name: f.default for f in fields(ComparePreset) if f.default is not MISSING}


def refuse_changed_config(out: Path, saved, config) -> None:
    """Refuse to resume ``out`` with a config other than its ``compare.toml``, naming the
    first key that would change."""
    from study.compare_config import CONFIG_NAME, first_difference

    difference = first_difference(saved, config)
    if difference is not None:
        key, old, new = difference
        raise ValueError(
            f"--resume {out}: a resumed comparison keeps its settings ({out / CONFIG_NAME}): "
            f"{key} would change from {old!r} to {new!r}; start a new comparison with --out "
            "instead"
        )


def started_with(out: Path) -> str:
    """The command line that started the study in ``out`` (from its ``run.json``)."""
    from study.compare_config import command_line

    return command_line(read_run_info(out).get("argv", []))


def read_config_text(out: Path) -> str | None:
    """The study's resolved ``compare.toml`` as written, or None (a study made before it)."""
    from study.compare_config import CONFIG_NAME

    path = Path(out) / CONFIG_NAME
    return path.read_text(encoding="utf-8") if path.is_file() else None


def baseline_results(maps: list[str], preset: ComparePreset, seed: int) -> dict[str, dict]:
    """The hand-written wall follower (``sim.baselines.follow_walls``, no learning) tested on every
    map exactly as the trained agents are: a yardstick for both learners. It drives the study's
    six actions whatever the preset's ``actions``: a fixed yardstick."""
    from study.agents import wall_follower_agent
    from study.evaluate import run_episodes
    from study.measures import summarize

    agent = wall_follower_agent()
    return {
        m: summarize(run_episodes(agent, sim.load_track(m), preset.test_episodes,
                                  laps=preset.laps, jitter=preset.jitter, seed=seed))
        for m in maps
    }  # fmt: skip


def warm_radar_tables(maps: list[str]) -> None:
    """Put each map's cached tables in the disk cache before workers start, as many maps at a
    time as the study has local workers (``sim.course.warm_tables``), so that the cache serves
    every worker."""
    from sim.course import warm_tables

    warm_tables(maps, jobs=default_workers())


def result_line(r: dict) -> str:
    """One line of progress: a finished run and its test summary."""
    return (
        f"{r['learner']:6s} {r['map']:12s} seed {r['seed']}: score {r['test']['mean_score']:.2f}, "
        f"success {r['test']['success_rate']:.2f}, crash rate {r['test']['crash_rate']:.2f}"
    )
