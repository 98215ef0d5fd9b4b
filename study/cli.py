"""The ``study`` command line: ``qlearn``, ``neat``, ``compare``, ``play``, ``maps``.

Every command has ``--help``, writes into its own run folder (``--out``, default
``runs/<command>-<map>-s<seed>-<time>``), never overwrites an existing folder, and can continue
an interrupted run with ``--resume DIR``. Ctrl-C stops cleanly: what was saved stays saved.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import sim
from sim import MAX_STEPS
from sim.rewards import REWARDS as REWARD_NAMES
from study.compare_config import TRACK_SETS
from study.presets import DEFAULT_PRESET, NEAT_TEST_EPISODES, PRESET_NAMES
from study.q_run import SAVE_EVERY
from study.runs import apply_resume, draws_figures


def positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def non_negative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text}")
    return value


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=non_negative_int, default=None, help="seed of the run (0)")
    p.add_argument(
        "--preset",
        choices=PRESET_NAMES,
        default=None,
        help="paper: the study's tables exactly; quick: a small budget "
        f"(default: {DEFAULT_PRESET})",
    )
    p.add_argument("--out", type=Path, default=None, help="run folder to create")
    p.add_argument("--resume", type=Path, default=None, metavar="DIR", help="continue this run")


def _add_figures_switch(p: argparse.ArgumentParser, flag: str, what: str) -> None:
    """``flag`` sets ``figures`` to False (None when not given, so that ``--resume`` keeps
    the run's own choice; ``draws_figures`` reads it)."""
    p.add_argument(flag, dest="figures", action="store_const", const=False, default=None,
                   help=f"do not draw {what}; every other file is the same")  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="study",
        description="Q-learning vs NEAT self-driving cars: the comparative study, reproduced.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    q = sub.add_parser("qlearn", help="train and test the study's Q-learner on one map")
    q.add_argument("--map", default=None, help="bundled map name or track .json (map1_loop)")
    q.add_argument("--episodes", type=positive_int, default=None, help="training episodes")
    q.add_argument("--test-episodes", type=positive_int, default=None, help="inference episodes")
    q.add_argument("--max-steps", type=positive_int, default=None, help="steps per episode")
    q.add_argument(
        "--reward", default=None, choices=sorted(REWARD_NAMES),
        help="training reward (study with --preset paper, else progress)",
    )  # fmt: skip
    q.add_argument(
        "--save-every", type=positive_int, default=None, metavar="N",
        help=f"save the table and the training log every N episodes ({SAVE_EVERY})",
    )  # fmt: skip
    q.add_argument(
        "--seeds", type=positive_int, default=None, metavar="N",
        help="train N seeds (--seed .. --seed + N - 1) at once with the fused trainer "
        "(numba); one run folder each, s<seed>/ inside the run folder",
    )  # fmt: skip
    _add_figures_switch(q, "--no-figures", "the two reward figures")
    _add_common(q)
    q.set_defaults(func=cmd_qlearn)

    n = sub.add_parser("neat", help="evolve NEAT drivers on one map")
    n.add_argument("--map", default=None, help="bundled map name or track .json (map1_loop)")
    n.add_argument("--generations", type=positive_int, default=None, help="generations to run")
    n.add_argument("--pop", type=positive_int, default=None, help="population (overrides INI)")
    n.add_argument("--config", type=Path, default=None, help="a neat-python-format INI file")
    n.add_argument("--max-steps", type=positive_int, default=None, help="steps per generation")
    n.add_argument(
        "--fitness", default=None,
        help="fitness: study (eq. 2; the default with --preset paper), progress (the default "
        "otherwise), distance",
    )  # fmt: skip
    n.add_argument(
        "--test-episodes", type=non_negative_int, default=None,
        help=f"test drives of the best genome ({NEAT_TEST_EPISODES}; 0 for none)",
    )  # fmt: skip
    _add_figures_switch(n, "--no-figures", "the fitness, species and network figures")
    _add_common(n)
    n.set_defaults(func=cmd_neat)

    c = sub.add_parser(
        "compare", help="both learners on every map, equal budgets, report",
        description="Every setting is a key of a TOML config file (--config; the README's "
        "'study compare' section lists them); options given here win over the file, which wins "
        "over the preset. The study folder records the result in compare.toml.",
    )  # fmt: skip
    c.add_argument(
        "--config", type=Path, default=None, metavar="FILE",
        help="a TOML file of the comparison's settings (e.g. examples/compare_small.toml)",
    )  # fmt: skip
    c.add_argument("--maps", default=None, help="'all' (default) or comma-separated map names")
    c.add_argument(
        "--tracks", default=None, choices=list(TRACK_SETS),
        help="bundled: the six maps (--maps picks some); challenge: train on the challenge "
        "training tracks, test on its held-out tracks; aspects: the tracks that vary one map "
        "aspect at a time (a run per track)",
    )  # fmt: skip
    c.add_argument(
        "--train-on", default=None, choices=["each", "rotate"],
        help="each: one run per training track; rotate: one run on the rotating list of all "
        "of them (the default for --tracks challenge)",
    )  # fmt: skip
    c.add_argument("--seeds", type=positive_int, default=None, help="seeds per map and learner")
    c.add_argument("--budget", type=positive_int, default=None, help="env steps per run")
    c.add_argument("--test-episodes", type=positive_int, default=None, help="test episodes")
    c.add_argument(
        "--neat-fitness", default=None, help="NEAT fitness (the preset's: progress, or study "
        "with --preset paper)",
    )  # fmt: skip
    c.add_argument(
        "--q-reward", default=None, choices=sorted(REWARD_NAMES),
        help="Q-learning reward (the preset's: progress, or study with --preset paper)",
    )  # fmt: skip
    c.add_argument(
        "--jobs",
        type=positive_int,
        default=None,
        help="parallel worker processes (local), or CPUs of a local Ray instance",
    )
    c.add_argument(
        "--executor",
        choices=["local", "ray"],
        default="local",
        help="where runs execute: local processes, or Ray tasks (pip install '.[ray]')",
    )
    c.add_argument(
        "--ray-address",
        default=None,
        help="Ray cluster address (default: $RAY_ADDRESS, else a local instance)",
    )
    c.add_argument("--report-dir", type=Path, default=None, help="also copy the report here")
    c.add_argument(
        "--reuse", type=Path, default=None, metavar="DIR",
        help="copy DIR's finished runs that this comparison would make the same (a learner's "
        "runs when only the other learner's keys differ) instead of training them again",
    )  # fmt: skip
    _add_figures_switch(
        c,
        "--no-run-figures",
        "each run's own figures (config key run_figures; the report draws its own)",
    )
    _add_common(c)
    c.set_defaults(func=cmd_compare)

    v = sub.add_parser(
        "sensitivity",
        help="does the conclusion depend on tuning? a base comparison and its variants",
    )
    v.add_argument(
        "--config", type=Path, default=None, metavar="FILE",
        help="a design TOML file: [base] and [tuning.<name>] / [ablations.<name>] variants "
        "(default: the shipped study/presets/sensitivity.toml)",
    )  # fmt: skip
    v.add_argument("--out", type=Path, default=None, help="study folder to create")
    v.add_argument("--resume", type=Path, default=None, metavar="DIR", help="continue this study")
    v.add_argument("--jobs", type=positive_int, default=None, help="parallel worker processes")
    v.add_argument("--executor", choices=["local", "ray"], default="local",
                   help="where runs execute: local processes, or Ray tasks")  # fmt: skip
    v.add_argument("--ray-address", default=None, help="Ray cluster address")
    v.add_argument("--report-dir", type=Path, default=None, help="also copy the report here")
    v.set_defaults(func=cmd_sensitivity)

    m = sub.add_parser("summary", help="one conclusion from several study folders")
    m.add_argument("folders", type=Path, nargs="+", help="`study compare`/`sensitivity` folders")
    m.add_argument("--out", type=Path, required=True, help="folder for summary.md and its figure")
    m.set_defaults(func=cmd_summary)

    r = sub.add_parser("report", help="rebuild a comparison's report from its run folder")
    r.add_argument("run_dir", type=Path, help="the folder of a `study compare` run")
    r.add_argument("--out", type=Path, default=None, help="write the report here instead")
    r.set_defaults(func=cmd_report)

    p = sub.add_parser("play", help="watch a saved genome or Q-table drive")
    p.add_argument("--map", default="map1_loop", help="bundled map name or track .json")
    p.add_argument(
        "--agent", type=Path, required=True, help="genome .json, Q-table .npz or run dir"
    )
    p.add_argument("--record", type=Path, default=None, help="write a GIF instead of a window")
    p.add_argument("--max-steps", type=positive_int, default=MAX_STEPS, help="steps to drive")
    p.set_defaults(func=cmd_play)

    r = sub.add_parser("race", help="race several saved agents on one track, one car each")
    r.add_argument("--map", default="map1_loop", help="bundled map name or track .json")
    r.add_argument(
        "--agents", nargs="+", required=True, metavar="AGENT",
        help="genome .json, Q-table .npz, run dir, or 'wall' / 'baseline' (the wall follower)",
    )  # fmt: skip
    r.add_argument("--record", type=Path, default=None, help="write a GIF instead of a window")
    r.add_argument("--max-steps", type=positive_int, default=MAX_STEPS, help="steps to race")
    r.add_argument("--laps", type=positive_int, default=3, help="a car stops after this many")
    r.set_defaults(func=cmd_race)

    m = sub.add_parser("maps", help="list the bundled maps with their five aspects")
    m.add_argument("--preview", type=Path, default=None, help="render a preview sheet PNG here")
    m.set_defaults(func=cmd_maps)
    return parser


def _run_dir(args, command: str, label: str) -> Path:
    """The run folder of ``study qlearn`` or ``neat``: the resumed one, or a new one
    (``study.runs.open_run_folder``)."""
    from study.runs import open_run_folder

    resume = args.resume is not None
    return open_run_folder(command, args.resume if resume else args.out, resume=resume,
                           label=label, seed=args.seed, options=vars(args))  # fmt: skip


def cmd_qlearn(args) -> int:
    from study.q_run import run_qlearning

    args = apply_resume(args)
    track = sim.load_track(args.map)
    if args.seeds is not None:
        return _qlearn_seeds(args, track)
    cfg = _qconfig(args, args.seed, args.resume)
    out = _run_dir(args, "qlearn", track.name)
    print(f"Q-learning on {track.name} -> {out}\n{cfg.table()}")
    summary = run_qlearning(
        track, out, cfg=cfg, resume=args.resume is not None, reward=args.reward,
        save_every=args.save_every or SAVE_EVERY, draw_figures=draws_figures(args),
    )  # fmt: skip
    print(_format_summary(summary))
    print(f"results in {out}")
    return 0


def _qconfig(args, seed: int, run: Path | None):
    """The QConfig of a Q-learning run: the resumed run's (``run``) or the preset's, with the
    command line's overrides."""
    from study.presets import preset_qconfig
    from study.q_run import resumed_qconfig

    overrides = {
        "train_episodes": args.episodes,
        "test_episodes": args.test_episodes,
        "max_steps": args.max_steps,
        "seed": seed,
    }
    saved = run / "qconfig.json" if run is not None else None
    if saved is not None and saved.is_file():
        return resumed_qconfig(saved, **overrides)
    return preset_qconfig(args.preset, **overrides)


def _qlearn_seeds(args, track) -> int:
    """``study qlearn --seeds N``: one run folder per seed (``s<seed>/``, each a complete
    ``study qlearn`` run that ``--resume`` also takes alone), trained together."""
    from study.fastq.runs import train_q_batch
    from study.runs import (
        RunFolderError,
        lock_folder,
        open_run_folder,
        read_run_info,
        write_run_info,
    )

    seeds = list(range(args.seed, args.seed + args.seeds))
    resumed = args.resume is not None
    label = f"{track.name}-seeds{seeds[0]}-{seeds[-1]}"
    out = open_run_folder("qlearn", args.resume if resumed else args.out, resume=resumed,
                          label=label, options=vars(args))  # fmt: skip
    if resumed and read_run_info(out).get("args", {}).get("seeds") is None:
        raise RunFolderError(f"--resume {out}: a single run; resume it without --seeds")
    outs = [out / f"s{seed}" for seed in seeds]
    cfgs = [_qconfig(args, seed, o if resumed else None) for seed, o in zip(seeds, outs)]
    for seed, folder in zip(seeds, outs):
        folder.mkdir(parents=True, exist_ok=True)
        lock_folder(folder, f"seed {seed}")  # a seed resumed alone waits
        if not (folder / "run.json").is_file():  # what a single `study qlearn --seed` records
            single = {**vars(args), "seed": seed, "seeds": None, "out": folder, "resume": None}
            write_run_info(folder, "qlearn", single)
    print(f"Q-learning on {track.name}, seeds {seeds[0]}..{seeds[-1]} -> {out}\n{cfgs[0].table()}")
    summaries = train_q_batch(
        track,
        outs,
        cfgs,
        reward=args.reward,
        resume=resumed,
        save_every=args.save_every or SAVE_EVERY,
        draw_figures=draws_figures(args),
    )
    for seed, folder, summary in zip(seeds, outs, summaries):
        print(f"seed {seed} ({folder}):\n{_format_summary(summary)}")
    print(f"results in {out}")
    return 0


def cmd_neat(args) -> int:
    from study.neat_fitness import fitness_function
    from study.neat_run import resumed_config, run_neat
    from study.presets import NEAT_GENERATIONS, preset_neat_config

    args = apply_resume(args)
    track = sim.load_track(args.map)
    fitness_function(args.fitness)  # before the run folder exists: a typo leaves nothing behind
    config = resumed_config(args.resume, args.pop) if args.resume is not None else None
    if config is None:  # checked before the run folder exists, so a bad setting leaves nothing
        config = preset_neat_config(args.preset, args.config, neat={"pop_size": args.pop})
    check_network_shape(config, args.config)
    out = _run_dir(args, "neat", track.name)
    generations = args.generations or NEAT_GENERATIONS[args.preset]
    print(f"NEAT on {track.name}: population {config.neat.pop_size}, {generations} generations")
    print(f"-> {out}")
    summary = run_neat(
        track,
        out,
        config=config,
        generations=generations,
        seed=args.seed,
        max_steps=args.max_steps or MAX_STEPS,  # per generation
        fitness=args.fitness,
        resume=args.resume is not None,
        test_episodes=NEAT_TEST_EPISODES if args.test_episodes is None else args.test_episodes,
        draw_figures=draws_figures(args),
    )
    print(_format_summary(summary))
    print(f"results in {out}")
    return 0


def check_network_shape(config, source) -> None:
    """The car has 5 radars and 6 actions: a NEAT config must build networks of that shape."""
    from sim.actions import STUDY_ACTIONS

    g = config.genome_config
    want = (len(sim.RADAR_ANGLES), len(STUDY_ACTIONS))
    if (g.num_inputs, g.num_outputs) != want:
        raise ValueError(
            f"{source or 'the NEAT config'}: num_inputs = {g.num_inputs}, num_outputs = "
            f"{g.num_outputs}, but the car needs {want[0]} inputs (radars) and {want[1]} "
            "outputs (actions)"
        )


def run_executor(args):
    """The executor of a command's runs (``study.executors``): ``--executor`` (local by
    default) with ``--jobs`` workers (local default: up to 2) and ``--ray-address``."""
    from study.executors import default_workers, make_executor

    name = getattr(args, "executor", "local") or "local"
    workers = args.jobs or (default_workers() if name == "local" else None)
    return make_executor(name, workers, getattr(args, "ray_address", None))


def this_command(args) -> str:
    """The command line of this invocation (``study.cli.main`` records it in ``args.argv``)."""
    from study.compare_config import command_line

    argv = getattr(args, "argv", None)
    if argv is None:  # run_compare called without study.cli.main
        return " ".join(["study", *sys.argv[1:]]) if sys.argv[1:2] == ["compare"] else ""
    return command_line(argv)


def cmd_compare(args) -> int:
    from study.compare import run_compare
    from study.compare_config import command_config

    config = command_config(args)  # fills in a resumed study's recorded options
    run_compare(
        config,
        args.resume if args.resume is not None else args.out,
        resume=args.resume is not None,
        reuse=args.reuse,
        executor=run_executor(args),
        report_dir=args.report_dir,
        command=this_command(args),
        options=vars(args),
    )
    return 0


def cmd_sensitivity(args) -> int:
    from study.sensitivity import run_sensitivity

    run_sensitivity(
        args.config,
        args.resume if args.resume is not None else args.out,
        resume=args.resume is not None,
        executor=run_executor(args),
        report_dir=args.report_dir,
        command=this_command(args),
        options=vars(args),
    )
    return 0


def cmd_summary(args) -> int:
    from study.summary import write_summary

    print(f"summary: {write_summary(args.folders, args.out, this_command(args))}")
    return 0


def cmd_report(args) -> int:
    from study import compare, sensitivity
    from study.runs import read_run_info

    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
    if read_run_info(args.run_dir).get("command") == "sensitivity":
        print(f"report: {sensitivity.report_from_folder(args.run_dir, args.out)}")
    else:
        print(f"report: {compare.report_from_folder(args.run_dir, args.out)}")
    return 0


def cmd_play(args) -> int:
    from study.play import play

    try:
        return play(args.agent, args.map, record=args.record, max_steps=args.max_steps)
    except KeyboardInterrupt:  # Ctrl-C or the window closed: watching simply stops
        print("stopped")
        return 0


def cmd_race(args) -> int:
    from study.race import race

    try:
        return race(args.agents, args.map, record=args.record, max_steps=args.max_steps,
                    laps=args.laps)  # fmt: skip
    except KeyboardInterrupt:  # Ctrl-C or the window closed: watching simply stops
        print("stopped")
        return 0


def cmd_maps(args) -> int:
    from sim.track import ASPECT_KEYS

    names = sim.list_tracks()
    header = ["map", *ASPECT_KEYS]
    rows = []
    for name in names:
        t = sim.load_track(name)
        rows.append([name, *(str(t.aspects[k]) for k in ASPECT_KEYS)])
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    for r in [header, *rows]:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)))
    if args.preview is not None:
        from study.play import preview_sheet

        print(f"wrote {preview_sheet(names, args.preview)}")
    return 0


def _format_summary(summary: dict) -> str:
    return "\n".join(
        f"  {k}: {v:.4g}" if isinstance(v, float) else f"  {k}: {v}" for k, v in summary.items()
    )


def interrupted_message(command: str, folders: list[Path]) -> str:
    """What a stopped command says: the exact command that continues its run folder (the
    first one it locked: the run's own, not one of its sub-runs)."""
    if not folders:
        return "interrupted: what was saved is kept"
    return (
        f"interrupted: what was saved is kept; continue with: study {command} --resume {folders[0]}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = [str(a) for a in (sys.argv[1:] if argv is None else argv)]  # run.json keeps it
    from study import runlock
    from study.agents import AgentFileError
    from study.runs import RunFolderError

    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"\n{interrupted_message(args.command, runlock.held())}", file=sys.stderr)
        return 130
    except (sim.TrackError, RunFolderError, AgentFileError, ValueError) as exc:
        print(f"study {args.command}: error: {exc}", file=sys.stderr)
        return 2
    finally:  # the run folders this command locked are free again
        runlock.release_all()


if __name__ == "__main__":
    raise SystemExit(main())
