"""``study neat``: neatlite on BatchRace with the study's Table II settings.

Writes into its run folder: ``config.ini`` (the exact NEAT config used), ``generations.json`` and
``generations.csv`` (per generation: best, mean and stdev fitness, species sizes and fitness,
environment steps, laps), ``best_genome.json`` (the best-validated champion),
``last_genome.json`` (the last generation's), ``curve.csv`` with a budget-point plan
(``study.anytime``), checkpoints (``checkpoint-<g>``, the last two
kept), and the study's figures: best fitness, best and mean fitness, mean fitness, species
fitness, species diversity (stackplot of species sizes), and a drawing of the best network.

Implements: the study, NEAT experiments (Table II, Figs. of best/mean/species fitness and
species diversity).
"""

from __future__ import annotations

import json
import math
import re
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from neatlite.checkpoint import Checkpointer, restore_checkpoint
from neatlite.config import Config
from neatlite.genome import Genome
from neatlite.population import Population
from neatlite.reporting import BaseReporter, GenerationSummary
from sim import MAX_STEPS, STUDY_ACTIONS, Action, Track
from sim.actions import action_set_name
from study import figures
from study.agents import ACTION_SET_KEY
from study.anytime import (
    BestChampion,
    CurvePlan,
    champion_scores,
    validation_poses,
)
from study.budget import StepBudget
from study.evaluate import TEST_JITTER
from study.measures import summarize
from study.neat_fitness import GenerationDrive, NeatDriver, fitness_ceiling
from study.presets import DEFAULT_LAPS, VALIDATION_EPISODES
from study.runs import Progress, write_atomic, write_csv, write_json


class GenerationRecorder(BaseReporter):
    """Keeps one record per generation (the data of the study's NEAT figures) and writes it to
    the run folder after every generation.

    The fitness and species numbers of a record are a ``neatlite.StatisticsReporter``'s
    (``statistics``, fed every hook call; on resume restored from the records so far, so it
    spans the whole run); the recorder adds the study's own: the generation's drive
    (``study.neat_fitness.GenerationDrive``), ``best_ever_fitness``, ``seconds``, and each
    generation's champion (``champions.jsonl``).
    """

    def __init__(
        self,
        out: Path,
        driver: NeatDriver,
        records: list[dict] | None = None,
        champions: list[dict] | None = None,
        species_fitness_func: str = "max",
    ):
        self.out, self.driver = out, driver
        self.records: list[dict[str, Any]] = records or []
        self.champions: list[dict] = champions or []  # each generation's fittest genome
        self.statistics = figures.neat_statistics(self.records, species_fitness_func)
        self._written: int | None = None  # champions already in champions.jsonl
        self.started = time.perf_counter()
        self.generation = 0

    def start_generation(self, generation: int) -> None:
        self.generation = generation
        self.started = time.perf_counter()
        self.statistics.start_generation(generation)

    def post_evaluate(self, config, population, species_set, best_genome) -> None:
        self.statistics.post_evaluate(config, population, species_set, best_genome)
        self.champions.append(best_genome.to_dict())
        before = self.records[-1]["best_ever_fitness"] if self.records else -math.inf
        best_ever = max(before, best_genome.fitness)  # over the run so far, resumes included
        record = generation_record(self.statistics.summaries[-1], best_ever)
        self.records.append({**record, **asdict(self.driver.generations[-1])})

    def end_generation(self, config, population, species_set) -> None:
        self.records[-1]["seconds"] = time.perf_counter() - self.started
        self.write()

    def _append_champions(self) -> None:
        """``champions.jsonl``: one line per generation, appended (rewriting the whole list
        every generation would cost the square of the run's length). On resume, lines past the
        checkpoint's generation, or a torn last line, are dropped (``_read_champions``)."""
        path = self.out / "champions.jsonl"
        if self._written is None:  # this process's first write (a new or resumed run): the
            # file becomes exactly its list, atomically, dropping lines past the checkpoint's
            # generation and any line a kill tore in half (appending after it would corrupt)
            write_atomic(path, "".join(json.dumps(c) + "\n" for c in self.champions))
        else:
            with open(path, "a", encoding="utf-8") as f:
                f.writelines(json.dumps(c) + "\n" for c in self.champions[self._written :])
        self._written = len(self.champions)

    def write(self) -> None:
        self._append_champions()
        write_json(self.out / "generations.json", self.records)
        flat = [
            {k: v for k, v in r.items() if k not in ("species_sizes", "species_fitness")}
            for r in self.records
        ]
        write_csv(self.out / "generations.csv", flat)


def generation_record(summary: GenerationSummary, best_ever_fitness: float) -> dict[str, Any]:
    """A ``generations.json`` record's fitness and species fields, from the generation's
    ``neatlite`` summary (species ids as strings, as JSON keys are)."""
    return {
        "generation": summary.generation,
        "best_fitness": summary.best,
        "mean_fitness": summary.mean,
        "stdev_fitness": summary.stdev,
        "best_ever_fitness": best_ever_fitness,
        "n_species": len(summary.species_sizes),
        "species_sizes": {str(sid): n for sid, n in summary.species_sizes.items()},
        "species_fitness": {str(sid): f for sid, f in summary.species_fitness.items()},
    }


# What a resume reads back from every record: the statistics' fields and the drive's measures.
RECORD_KEYS = (
    "generation",
    "best_fitness",
    "mean_fitness",
    "stdev_fitness",
    "species_sizes",
    "species_fitness",
    "env_steps",
    "max_laps",
    "first_lap_step",
    "best_distance",
    "steps",
)


class ProgressReporter(BaseReporter):
    def __init__(self, total: int, recorder: GenerationRecorder):
        self.progress, self.recorder = Progress(total, "neat"), recorder
        self.progress.resumed_at(len(recorder.records))  # generations of a resumed run

    def end_generation(self, config, population, species_set) -> None:
        r = self.recorder.records[-1]
        self.progress.update(
            r["generation"] + 1,
            f"best {r['best_fitness']:.3f} mean {r['mean_fitness']:.3f} "
            f"species {r['n_species']} laps {r['max_laps']}",
        )


def checkpoints(out: Path) -> list[Path]:
    """The ``checkpoint-<g>`` files in ``out`` (``g`` digits only: a stray ``checkpoint-20.bak``
    is not one), oldest generation first."""
    found = [p for p in out.glob("checkpoint-*") if re.fullmatch(r"checkpoint-[0-9]+", p.name)]
    return sorted(found, key=lambda p: int(p.name.split("-", 1)[1]))


def latest_checkpoint(out: Path) -> Path | None:
    found = checkpoints(out)
    return found[-1] if found else None


def config_differences(theirs: Config, ours: Config) -> list[str]:
    """``[section] key: theirs != ours`` for every INI key in which two configs differ."""
    from dataclasses import fields

    sections = {
        "NEAT": "neat",
        "DefaultGenome": "genome",
        "DefaultSpeciesSet": "species_set",
        "DefaultStagnation": "stagnation",
        "DefaultReproduction": "reproduction",
    }
    out = []
    for section, attribute in sections.items():
        a, b = getattr(theirs, attribute), getattr(ours, attribute)
        out += [
            f"[{section}] {f.name} = {getattr(a, f.name)!r} (config.ini: {getattr(b, f.name)!r})"
            for f in fields(b)
            if getattr(a, f.name) != getattr(b, f.name)
        ]
    return out


def check_belongs(found: Config, run: Config, checkpoint: Path, source: Path) -> None:
    """Refuse a checkpoint whose NEAT config is not the run's (``config.ini``).

    Raises:
        RunFolderError: naming the checkpoint and the keys that differ.
    """
    from study.runs import RunFolderError

    differences = config_differences(found, run)
    if differences:
        raise RunFolderError(
            f"{checkpoint}: not a checkpoint of this run: its config differs from {source} in "
            + "; ".join(differences[:5])
        )


class PruningCheckpointer(Checkpointer):
    """A Checkpointer that keeps only the newest ``keep`` files."""

    def __init__(self, out: Path, keep: int = 2):
        super().__init__(1, filename_prefix=str(out / "checkpoint-"))
        self.out, self.keep = out, keep

    def end_generation(self, config, population, species_set) -> None:
        super().end_generation(config, population, species_set)
        for old in checkpoints(self.out)[: -self.keep]:
            old.unlink(missing_ok=True)


def resumed_config(out: Path, pop: int | None = None) -> Config | None:
    """The NEAT config of the run being resumed in ``out`` (its ``config.ini``; None when the
    run was killed before writing it, so it starts from its preset). A resumed run keeps its
    population: ``pop``, when given, must be the run's.

    Raises:
        ValueError: ``pop`` is not the run's population size.
    """
    path = Path(out) / "config.ini"
    if not path.is_file():
        return None
    config = Config.from_file(path)
    if pop is not None and pop != config.neat.pop_size:
        raise ValueError(
            f"--resume {out}: the run's population is {config.neat.pop_size}; "
            "--pop cannot change it (start a new run instead)"
        )
    return config


def run_neat(
    track: Track | list[Track],
    out: Path,
    *,
    config: Config,
    generations: int,
    seed: int,
    max_steps: int = MAX_STEPS,
    fitness: str = "study",
    laps: int = DEFAULT_LAPS,
    resume: bool = False,
    progress: bool = True,
    step_budget: int | None = None,
    test_episodes: int = 0,
    test_jitter: float = TEST_JITTER,
    validation_episodes: int = VALIDATION_EPISODES,
    start_jitter: float | None = None,
    curve: CurvePlan | None = None,
    actions: tuple[Action, ...] = STUDY_ACTIONS,
    draw_figures: bool = True,
) -> dict[str, Any]:
    """Evolve drivers for ``track`` (or a rotating list of tracks, one per generation); returns
    a summary and leaves all files in ``out``.

    The final agent (``best_genome.json``) is the generation champion with the best test score
    on ``validation_episodes`` held-out start poses per training track (jittered like test
    starts, from a seed no test uses; ``select_final``), not the first genome to reach the
    fitness cap; the fittest genome ever is kept as ``champion_genome.json``, and the last
    generation's champion as ``last_genome.json`` (the "last" reading). With the
    ``progress`` fitness, each generation starts from a new jittered pose (``start_jitter``,
    default ``test_jitter``; see ``NeatDriver``); the study's fitness keeps its fixed start.

    With ``test_episodes``, the final agent then drives that many test episodes (from the start
    pose, then from starts jittered by up to ``test_jitter`` px and 15 degrees, as
    ``study.evaluate`` does) into ``test.csv``.

    With ``curve`` (``study.anytime``), after the first generation at or after each of its
    budget points, the best-validated champion so far and the last champion are tested into
    ``curve.csv``.

    With ``step_budget``, evolution also stops after the generation in which the environment
    steps spent (every car's every step) reach the budget. Reaching the config's
    ``fitness_threshold`` (when ``no_fitness_termination`` is false) ends the run as in
    neat-python; the summary's ``stop_reason`` says which limit ended it.

    The cars drive ``actions`` (the study's six by default; ``curve`` drives the same): the
    config's ``num_outputs`` must be their number, one output per action.

    ``draw_figures`` false leaves out the figures (the PNGs of the records and of the final
    network); every other file is the same.

    Raises:
        ValueError: the config's outputs are not one per action, or ``curve`` drives others.
    """
    tracks = list(track) if isinstance(track, list | tuple) else [track]
    actions = tuple(actions)
    if curve is not None and curve.actions != actions:
        raise ValueError("the budget-point plan drives other actions than the run")
    if config.genome_config.num_outputs != len(actions):
        raise ValueError(
            f"the NEAT config has {config.genome_config.num_outputs} outputs, the car "
            f"{len(actions)} actions: num_outputs must be {len(actions)}"
        )
    if start_jitter is None:  # the study's fitness from its fixed start; ours from varied ones
        start_jitter = 0.0 if fitness == "study" else test_jitter
    driver = NeatDriver(tracks, max_steps=max_steps, fitness=fitness, laps=laps,
                        start_jitter=start_jitter, seed=seed, actions=actions)  # fmt: skip
    records: list[dict] = []
    champions: list[dict] = []
    checkpoint = latest_checkpoint(out) if resume else None
    if checkpoint is not None:
        population = restore_checkpoint(checkpoint)
        check_belongs(population.config, config, checkpoint, out / "config.ini")
        records = [r for r in _read_records(out) if r["generation"] < population.generation]
        champions = _read_champions(out)[: len(records)]
        driver.generations = [GenerationDrive(**_drive_fields(r)) for r in records]
    else:
        population = Population(config, seed=seed)
        write_atomic(out / "config.ini", config.to_ini())
    func = config.stagnation.species_fitness_func
    recorder = GenerationRecorder(out, driver, records, champions, species_fitness_func=func)
    population.add_reporter(recorder)
    population.add_reporter(PruningCheckpointer(out))
    if progress:
        population.add_reporter(ProgressReporter(generations, recorder))
    budget = StepBudget(step_budget, spent=sum(r["env_steps"] for r in records))
    keeper = None if curve is None else BestChampion(out, curve, config, budget.spent)

    def test_points(final: bool = False) -> None:
        if keeper is not None:
            ends = np.cumsum([r["env_steps"] for r in recorder.records]).tolist()
            keeper.after(recorder.champions, ends, final)

    test_points()  # a resumed run: a point its last generation reached, if not yet tested
    stop_reason = "generations"
    while population.generation < generations:
        if budget.reached:
            stop_reason = "step_budget"
            break
        driver.step_allowance = budget.left  # the last generation ends with the budget
        before = population.generation
        population.run(driver, 1)
        budget.spend(recorder.records[-1]["env_steps"])
        test_points()
        if population.generation == before:  # run() stopped at the fitness threshold
            recorder.records[-1].setdefault("seconds", time.perf_counter() - recorder.started)
            recorder.write()
            stop_reason = "fitness_threshold"
            break
    config = population.config
    test_points(final=True)
    cache = None if keeper is None else keeper.scores
    final, scores = select_final(recorder.champions, config, tracks, validation_episodes, seed,
                                 cache, actions)  # fmt: skip
    yardstick = validation_yardstick(tracks, validation_episodes, seed)
    for record, score in zip(recorder.records, scores):
        record["validation_score"] = score
    recorder.write()
    final.save(out / "best_genome.json")
    Genome.from_dict(recorder.champions[-1]).save(out / "last_genome.json")
    population.best_genome.save(out / "champion_genome.json")
    ceiling = fitness_ceiling(fitness, max_steps, laps=laps)
    summary = {
        "generations": len(recorder.records),
        "stop_reason": stop_reason,
        "best_fitness": population.best_genome.fitness,
        "fitness_ceiling": ceiling,
        "ceiling_generation": ceiling_generation(recorder.records, ceiling),
        "final_generation": int(np.argmax(scores)) if scores else None,
        "final_validation_score": max(scores) if scores else None,
        "final_env_steps": (
            sum(r["env_steps"] for r in recorder.records[: int(np.argmax(scores)) + 1])
            if scores
            else None
        ),
        "wall_follower_validation_score": yardstick,
        "env_steps": sum(r["env_steps"] for r in recorder.records),
        "first_lap_env_steps": first_lap_env_steps(recorder.records),
        "first_lap_seconds": first_lap_seconds(recorder.records),
        "train_seconds": sum(r.get("seconds", 0.0) for r in recorder.records),
        "nodes": len(final.nodes),
        "enabled_connections": sum(c.enabled for c in final.connections.values()),
        ACTION_SET_KEY: action_set_name(actions),  # the genomes' outputs are these actions
    }
    if test_episodes:
        summary.update(
            _test_best(final, config, tracks[0], test_episodes, test_jitter, seed, out, actions)
        )
    write_json(out / "summary.json", summary)
    if draw_figures:
        figures.neat_figures(recorder.records, out, yardstick=yardstick, species_fitness_func=func)
        figures.draw_network(config, final, out / "best_network.png")
    return summary


def select_final(champions: list[dict], config, tracks, episodes: int, seed: int,
                 cache: dict[str, float] | None = None,
                 actions: tuple[Action, ...] = STUDY_ACTIONS):  # fmt: skip
    """The final agent: of every generation's champion, the one with the best mean test score
    (``study.measures``, driving ``actions``) on ``episodes`` held-out start poses per training
    track; ties go to the
    earlier generation. Returns the genome and every champion's score (``champion_scores``;
    ``cache`` holds the scores already known)."""
    from neatlite.genome import Genome

    every = [Genome.from_dict(c, source="champions.jsonl") for c in champions]
    if not every:
        raise ValueError("no generation was evaluated: nothing to select a final agent from")
    if episodes <= 0:
        return every[-1], [0.0] * len(every)
    all_scores = champion_scores(champions, config, tracks, episodes, seed, cache, actions)
    best = int(np.argmax(all_scores))
    return every[best], all_scores


def validation_yardstick(tracks, episodes: int, seed: int) -> float | None:
    """The wall follower's mean score on the validation poses ``select_final`` uses (on the
    study's six actions, whatever set the run drives: a fixed yardstick)."""
    from sim.baselines import follow_walls
    from study.evaluate import drive

    if episodes <= 0:
        return None
    scores = []
    for track in tracks:
        scores += [
            r.score for r in drive(follow_walls, track, validation_poses(track, episodes, seed))
        ]
    return float(np.mean(scores))


def ceiling_generation(records: list[dict], ceiling: float, tol: float = 1e-3) -> int | None:
    """The first generation whose best fitness reached ``(1 - tol)`` of the fitness ceiling."""
    for r in records:
        if r["best_fitness"] >= (1.0 - tol) * ceiling:
            return r["generation"]
    return None


def _test_best(best, config, track, episodes, jitter, seed, out, actions=STUDY_ACTIONS) -> dict:
    """Drive the final agent's test episodes (on ``actions``); write test.csv; return their
    means."""
    from study.agents import neat_agent
    from study.evaluate import as_rows, run_episodes

    agent = neat_agent(best, config, actions=actions)
    results = run_episodes(agent, track, episodes, jitter=jitter, seed=seed)
    write_csv(out / "test.csv", as_rows(results))
    stats = summarize(results)
    return {
        "test_success_rate": stats["success_rate"],
        "test_mean_score": stats["mean_score"],
        "test_mean_laps": stats["mean_laps"],
        "test_crash_rate": stats["crash_rate"],
        "test_mean_distance": stats["mean_distance"],
    }


def first_lap_env_steps(records: list[dict]) -> int | None:
    """Environment steps spent until some car first completed a lap (None if none did)."""
    spent = 0
    for r in records:
        if r["first_lap_step"] is not None:
            return spent + r["first_lap_step"]
        spent += r["env_steps"]
    return None


def first_lap_seconds(records: list[dict]) -> float | None:
    """Wall time until the end of the generation in which a car first completed a lap."""
    spent = 0.0
    for r in records:
        spent += r.get("seconds", 0.0)
        if r["first_lap_step"] is not None:
            return spent
    return None


def _read_records(out: Path) -> list[dict]:
    """The generation records of ``out/generations.json`` (none if there is no file).

    Raises:
        RunFolderError: naming the file, when it is not a JSON list of records, or naming the
            record and the keys it lacks (a resume rebuilds the statistics from them).
    """
    from study.runs import RunFolderError, read_json_file

    path = out / "generations.json"
    records = read_json_file(path, "the generation records", missing=[])
    if not isinstance(records, list) or not all(isinstance(r, dict) for r in records):
        raise RunFolderError(f"{path}: must be a JSON list of generation records")
    for i, record in enumerate(records):
        missing = [k for k in RECORD_KEYS if k not in record]
        if missing:
            raise RunFolderError(
                f"{path}: record {i} (generation {record.get('generation', '?')}) lacks "
                f"{', '.join(missing)}; delete the run folder to start the run again"
            )
    return records


def _read_champions(out: Path) -> list[dict]:
    path = out / "champions.jsonl"
    if not path.is_file():
        return []
    champions = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            champions.append(json.loads(line))
        except json.JSONDecodeError:
            break  # a line torn by a kill: the checkpoint's generation is before it
    return champions


def _drive_fields(record: dict) -> dict:
    names = GenerationDrive.__dataclass_fields__
    return {k: record[k] for k in names if k in record}
