"""``study.neat_fitness`` and ``study.neat_drive_kernel``: the NEAT drive that steps only
running cars (``BatchRace.step_running``) and evaluates only their networks
(``study.neat_fitness.LiveNetworks``) equals the plain drive: the whole population's networks
and ``BatchRace.step`` at every step, fitness accumulated from ``info``.
"""

import numpy as np
import pytest

from neatlite import Population
from neatlite.nn import BatchNetwork
from study.neat_drive_kernel import AVAILABLE
from study.neat_fitness import NeatDriver, fitness_function, network_inputs
from study.presets import preset_neat_config


def plain_drive(driver, env, genomes, config):
    """The drive loop before issue 10, kept as the reference."""
    increment = fitness_function(driver.fitness)
    networks = BatchNetwork.create(genomes, config)
    obs, info = env.reset()
    fitness = np.zeros(len(genomes))
    finish_step = np.full(len(genomes), -1)
    env_steps, first_lap, t = 0, None, 0
    while t < driver.max_steps and env.running.any():
        if driver.step_allowance is not None and env_steps >= driver.step_allowance:
            break
        running = env.running
        actions = np.argmax(networks.activate(network_inputs(obs)), axis=1)
        obs, _, _, _, info = env.step(actions)
        env_steps += int(running.sum())
        fitness += np.where(running, increment(info["distance"], info["speed"]), 0.0)
        if first_lap is None and info["laps"].max() > 0:
            first_lap = env_steps
        t += 1
        finish_step = np.where(running & info["finished"], t, finish_step)
    if driver.fitness == "progress":
        early = np.where(finish_step >= 0, 1.0 - finish_step / driver.max_steps, 0.0)
        fitness = info["progress"] / env.course.lap_length + early
    summary = (env_steps, int(info["laps"].max()), first_lap, float(info["distance"].max()), t,
               float(info["progress"].max()), int(info["finished"].sum()))  # fmt: skip
    return fitness, summary


def assign(fitness):
    """A fitness function for ``Population.run`` that gives each genome its ``fitness`` just
    checked, instead of driving the generation again (``NeatDriver.__call__`` is ``drive``
    and this same assignment)."""

    def evaluate(genomes, config):
        for (_, genome), value in zip(genomes, fitness.tolist(), strict=True):
            genome.fitness = value

    return evaluate


COMPILED = [False, True, "short table"] if AVAILABLE else [False]
"""The Python loop; the compiled loop of the steps whose actions are known; the compiled loop
with a level table that stops short of a full 300 px reading, so that the Python loop takes
the steps where a radar reads past it (the kernel's fallback). The two compiled loops need
numba."""


@pytest.mark.parametrize(
    "fitness, allowance",
    [("study", None), ("progress", None), ("distance", None), ("study", 9_000)],
)
@pytest.mark.slow
def test_the_live_drive_equals_the_plain_drive(oval, fitness, allowance, monkeypatch):
    """Each generation's plain drive is the reference for every loop of ``COMPILED``: one
    population evolves (on the fitness all of them must give), and each loop drives it with
    its own ``NeatDriver``, whose memo carries over from generation to generation as in a run.
    """
    from study import neat_drive_kernel

    full = neat_drive_kernel.level_table
    config = preset_neat_config("paper")
    drivers = {
        compiled: NeatDriver(
            oval,
            max_steps=250,
            fitness=fitness,
            laps=1,
            step_allowance=allowance,
            compiled=compiled,
        )  # fmt: skip
        for compiled in COMPILED
    }
    population = Population(config, seed=5)
    checked = {c: {"stopped": 0, "laps": 0, "finished": 0, "steps": 0, "python steps": 0}
               for c in COMPILED}  # fmt: skip
    for generation in range(3):  # a few generations, so that some networks have hidden nodes
        genomes = list(population.population.items())
        reference = drivers[False]
        expected, summary = plain_drive(reference, reference.env(len(genomes)), genomes, config)
        for compiled, driver in drivers.items():
            where = f"compiled={compiled!r}, generation {generation}"
            books = checked[compiled]
            env = driver.env(len(genomes))
            python_step = env.step_running

            def counted(actions, step=python_step, books=books):
                books["python steps"] += 1
                return step(actions)

            env.step_running = counted  # the steps the Python loop takes
            with monkeypatch.context() as patch:
                if compiled == "short table":
                    patch.setattr(neat_drive_kernel, "level_table",
                                  lambda f, r: full(f, r)[:300])  # fmt: skip
                got, drive = driver.drive(genomes, config)
            del env.step_running
            books["steps"] += drive.steps
            assert np.array_equal(got, expected), where
            assert summary == (drive.env_steps, drive.max_laps, drive.first_lap_step,
                               drive.best_distance, drive.steps, drive.best_progress,
                               drive.finished), where  # fmt: skip
            books["stopped"] += int((~env.running).sum())
            books["laps"] += drive.max_laps
            books["finished"] += drive.finished
        population.run(assign(expected), 1)
    for compiled, books in checked.items():
        # the comparison covered cars that stopped, cars that lapped, and (progress) finishers
        assert books["stopped"] > 0 and books["laps"] > 0, compiled
        assert books["finished"] > 0 or fitness != "progress", compiled
        if compiled is True:  # the compiled loop took every step
            assert books["python steps"] == 0 and books["steps"] > 0, books
        elif compiled:  # ... but those where a radar read past the short table
            assert 0 < books["python steps"] < books["steps"], books
        else:
            assert books["python steps"] == books["steps"], books


def test_kept_actions_follow_a_longer_radar():
    """With a 500 px radar the inputs reach 16: the memo must size itself to 17 levels, or
    different inputs would share an entry and a network would reuse a wrong action."""
    from study.neat_fitness import LiveNetworks, input_levels

    config = preset_neat_config("paper")
    population = Population(config, seed=3)
    genomes = list(population.population.items())
    reference = BatchNetwork.create(genomes, config)
    live = LiveNetworks(genomes, config, levels=input_levels(500))
    assert input_levels(300) == 11 and input_levels(500) == 17
    rng = np.random.default_rng(0)
    running = np.arange(len(genomes))
    for _ in range(40):
        radars = rng.integers(0, 501, size=(len(genomes), 5)).astype(np.float32)
        expected = np.argmax(reference.activate(network_inputs(radars)), axis=1)
        assert np.array_equal(live.actions(running, radars), expected)


def test_the_kernel_computes_every_fitness_the_driver_knows():
    from study.neat_drive_kernel import FITNESS_IDS
    from study.neat_fitness import FITNESS_FUNCTIONS

    assert set(FITNESS_IDS) == set(FITNESS_FUNCTIONS)
    assert sorted(FITNESS_IDS.values()) == list(range(len(FITNESS_IDS)))


@pytest.mark.skipif(not AVAILABLE, reason="numba not installed")
def test_the_kernel_reads_its_arrays_where_kernel_arguments_puts_them(oval):
    """``drive_known`` takes ``BatchRace.kernel_arguments()`` as one tuple and finds the
    arrays it reads itself by their names in ``advance``'s signature."""
    import sim
    from study import neat_drive_kernel as k

    env = sim.BatchRace(oval, 3, compiled=True)
    env.reset()
    arrays = env.kernel_arguments()
    assert len(arrays) == len(k.ADVANCE_ARRAYS)
    assert k.ADVANCE_ARRAYS[:4] == ("real", "whole", "flag", "radars")
    assert arrays[k.AT_RADARS] is env.radars and arrays[k.AT_STILL] is env._still
    assert np.shares_memory(arrays[k.AT_FLAG], env.finished)
    assert np.shares_memory(arrays[k.AT_REAL], env.distance)
