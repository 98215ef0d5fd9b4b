"""The NEAT drive that steps only running cars (``BatchRace.step_running``) and evaluates only
their networks (``study.neat_fitness.LiveNetworks``) equals the plain drive: the whole
population's networks and ``BatchRace.step`` at every step, fitness accumulated from ``info``.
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


NEEDS_NUMBA = pytest.mark.skipif(not AVAILABLE, reason="numba not installed")
COMPILED = [False, pytest.param(True, marks=NEEDS_NUMBA),
            pytest.param("short table", marks=NEEDS_NUMBA)]  # fmt: skip
"""The Python loop; the compiled loop of the steps whose actions are known; the compiled loop
with a level table that stops short of a full 300 px reading, so that the Python loop takes
the steps where a radar reads past it (the kernel's fallback)."""


@pytest.mark.parametrize("compiled", COMPILED)
@pytest.mark.parametrize(
    "fitness, allowance",
    [("study", None), ("progress", None), ("distance", None), ("study", 9_000)],
)
@pytest.mark.slow
def test_the_live_drive_equals_the_plain_drive(oval, fitness, allowance, compiled, monkeypatch):
    if compiled == "short table":
        from study import neat_drive_kernel

        full = neat_drive_kernel.level_table
        monkeypatch.setattr(neat_drive_kernel, "level_table", lambda f, r: full(f, r)[:300])
    config = preset_neat_config("paper")
    driver = NeatDriver(oval, max_steps=250, fitness=fitness, laps=1, step_allowance=allowance,
                        compiled=compiled)  # fmt: skip
    population = Population(config, seed=5)
    checked = {"stopped": 0, "laps": 0, "finished": 0, "steps": 0, "python steps": 0}
    for _ in range(3):  # a few generations, so that some networks have hidden nodes
        genomes = list(population.population.items())
        expected, summary = plain_drive(driver, driver.env(len(genomes)), genomes, config)
        env = driver.env(len(genomes))
        python_step = env.step_running

        def counted(actions, step=python_step):
            checked["python steps"] += 1
            return step(actions)

        env.step_running = counted  # the steps the Python loop takes
        got, drive = driver.drive(genomes, config)
        del env.step_running
        checked["steps"] += drive.steps
        assert np.array_equal(got, expected)
        assert summary == (drive.env_steps, drive.max_laps, drive.first_lap_step,
                           drive.best_distance, drive.steps, drive.best_progress,
                           drive.finished)  # fmt: skip
        checked["stopped"] += int((~env.running).sum())
        checked["laps"] += drive.max_laps
        checked["finished"] += drive.finished
        population.run(driver, 1)
    # the comparison covered cars that stopped, cars that lapped, and (progress) finishers
    assert checked["stopped"] > 0 and checked["laps"] > 0
    assert checked["finished"] > 0 or fitness != "progress"
    if compiled is True:  # the compiled loop took every step
        assert checked["python steps"] == 0 and checked["steps"] > 0
    elif compiled:  # ... but those where a radar read past the short table
        assert 0 < checked["python steps"] < checked["steps"]
    else:
        assert checked["python steps"] == checked["steps"]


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
