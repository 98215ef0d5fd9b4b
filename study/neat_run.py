"""``study neat``: neatlite on BatchRace with the study's Table II settings.

Writes into its run folder: ``config.ini`` (the exact NEAT config used), ``generations.json`` and
``generations.csv`` (per generation: best, mean and stdev fitness, species sizes and fitness,
environment steps, laps), ``best_genome.json``, checkpoints (``checkpoint-<g>``, the last two
kept), and the study's figures: best fitness, best and mean fitness, mean fitness, species
fitness, species diversity (stackplot of species sizes), and a drawing of the best network.

Implements: the study, NEAT experiments (Table II, Figs. of best/mean/species fitness and
species diversity).
"""

from __future__ import annotations

import json
import statistics
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

from neatlite.checkpoint import Checkpointer, restore_checkpoint
from neatlite.config import Config
from neatlite.population import Population
from neatlite.reporting import BaseReporter
from sim import Track
from study import figures
from study.neat_driver import NeatDriver
from study.runs import Progress, write_atomic, write_csv, write_json

PRESETS_DIR = Path(__file__).resolve().parent / "presets"
NEAT_PRESETS = {"paper": "neat_paper.ini", "quick": "neat_quick.ini"}
NEAT_GENERATIONS = {"paper": 100, "quick": 20}


def preset_config_path(preset: str) -> Path:
    if preset not in NEAT_PRESETS:
        raise ValueError(f"unknown NEAT preset {preset!r}; known: {', '.join(NEAT_PRESETS)}")
    return PRESETS_DIR / NEAT_PRESETS[preset]


class GenerationRecorder(BaseReporter):
    """Keeps one record per generation (the data of the study's NEAT figures) and writes it to
    the run folder after every generation."""

    def __init__(self, out: Path, driver: NeatDriver, records: list[dict] | None = None):
        self.out, self.driver = out, driver
        self.records: list[dict[str, Any]] = records or []
        self.started = time.perf_counter()
        self.generation = 0

    def start_generation(self, generation: int) -> None:
        self.generation = generation
        self.started = time.perf_counter()

    def post_evaluate(self, config, population, species_set, best_genome) -> None:
        fits = [g.fitness for g in population.values()]
        species = {
            int(sid): (len(s.members), max(m.fitness for m in s.members.values()))
            for sid, s in species_set.species.items()
        }
        drive = self.driver.generations[-1]
        self.records.append(
            {
                "generation": self.generation,
                "best_fitness": max(fits),
                "mean_fitness": statistics.fmean(fits),
                "stdev_fitness": statistics.pstdev(fits),
                "best_ever_fitness": best_genome.fitness,
                "n_species": len(species),
                "species_sizes": {str(k): v[0] for k, v in species.items()},
                "species_fitness": {str(k): v[1] for k, v in species.items()},
                **asdict(drive),
            }
        )

    def end_generation(self, config, population, species_set) -> None:
        self.records[-1]["seconds"] = time.perf_counter() - self.started
        write_json(self.out / "generations.json", self.records)
        flat = [
            {k: v for k, v in r.items() if k not in ("species_sizes", "species_fitness")}
            for r in self.records
        ]
        write_csv(self.out / "generations.csv", flat)


class ProgressReporter(BaseReporter):
    def __init__(self, total: int, recorder: GenerationRecorder):
        self.progress, self.recorder = Progress(total, "neat"), recorder

    def end_generation(self, config, population, species_set) -> None:
        r = self.recorder.records[-1]
        self.progress.update(
            r["generation"] + 1,
            f"best {r['best_fitness']:.3f} mean {r['mean_fitness']:.3f} "
            f"species {r['n_species']} laps {r['max_laps']}",
        )


def checkpoints(out: Path) -> list[Path]:
    """The ``checkpoint-<g>`` files in ``out``, oldest generation first."""
    return sorted(out.glob("checkpoint-*"), key=lambda p: int(p.name.rsplit("-", 1)[1]))


def latest_checkpoint(out: Path) -> Path | None:
    found = checkpoints(out)
    return found[-1] if found else None


class PruningCheckpointer(Checkpointer):
    """A Checkpointer that keeps only the newest ``keep`` files."""

    def __init__(self, out: Path, keep: int = 2):
        super().__init__(1, filename_prefix=str(out / "checkpoint-"))
        self.out, self.keep = out, keep

    def end_generation(self, config, population, species_set) -> None:
        super().end_generation(config, population, species_set)
        for old in checkpoints(self.out)[: -self.keep]:
            old.unlink(missing_ok=True)


def run_neat(
    track: Track,
    out: Path,
    *,
    config: Config,
    generations: int,
    seed: int,
    max_steps: int = 2000,
    fitness: str = "study",
    resume: bool = False,
    progress: bool = True,
    step_budget: int | None = None,
    test_episodes: int = 0,
    test_jitter: float = 10.0,
) -> dict[str, Any]:
    """Evolve drivers for ``track``; returns a summary and leaves all files in ``out``.

    With ``test_episodes``, the best genome then drives that many test episodes (from the start
    pose, then from starts jittered by up to ``test_jitter`` px and 15 degrees, as
    ``study.evaluate`` does) into ``test.csv``.

    With ``step_budget``, evolution also stops after the generation in which the environment
    steps spent (every car's every step) reach the budget.
    """
    driver = NeatDriver(track, max_steps=max_steps, fitness=fitness)
    records: list[dict] = []
    checkpoint = latest_checkpoint(out) if resume else None
    if checkpoint is not None:
        population = restore_checkpoint(checkpoint)
        records = [r for r in _read_records(out) if r["generation"] < population.generation]
    else:
        population = Population(config, seed=seed)
        write_atomic(out / "config.ini", config.to_ini())
    recorder = GenerationRecorder(out, driver, records)
    population.add_reporter(recorder)
    population.add_reporter(PruningCheckpointer(out))
    if progress:
        population.add_reporter(ProgressReporter(generations, recorder))
    spent = sum(r["env_steps"] for r in records)
    while population.generation < generations and (step_budget is None or spent < step_budget):
        if step_budget is not None:
            driver.step_allowance = step_budget - spent
        population.run(driver, 1)
        spent += recorder.records[-1]["env_steps"]
    best = population.best_genome
    best.save(out / "best_genome.json")
    summary = {
        "generations": len(recorder.records),
        "best_fitness": best.fitness,
        "env_steps": sum(r["env_steps"] for r in recorder.records),
        "first_lap_env_steps": first_lap_env_steps(recorder.records),
        "first_lap_seconds": first_lap_seconds(recorder.records),
        "train_seconds": sum(r.get("seconds", 0.0) for r in recorder.records),
        "nodes": len(best.nodes),
        "enabled_connections": sum(c.enabled for c in best.connections.values()),
    }
    if test_episodes:
        summary.update(
            _test_best(best, config, track, test_episodes, max_steps, test_jitter, seed, out)
        )
    write_json(out / "summary.json", summary)
    figures.neat_figures(recorder.records, out)
    figures.draw_network(config, best, out / "best_network.png")
    return summary


def _test_best(best, config, track, episodes, max_steps, jitter, seed, out) -> dict:
    """Drive the best genome's test episodes; write test.csv; return their means."""
    from study.agents import neat_agent
    from study.evaluate import as_rows, run_episodes, summarize

    results = run_episodes(
        neat_agent(best, config), track, episodes, max_steps=max_steps, jitter=jitter, seed=seed
    )
    write_csv(out / "test.csv", as_rows(results))
    stats = summarize(results)
    return {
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
    path = out / "generations.json"
    return json.loads(path.read_text()) if path.is_file() else []
