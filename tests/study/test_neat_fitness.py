"""``study.neat_fitness.NeatDriver``: the population's fitness equals one car's drive per genome,
accumulated by hand on ``RaceEnv`` with ``genome_policy``."""

import numpy as np
import pytest

import sim
from neatlite.config import Config
from neatlite.genome import Genome
from neatlite.population import Population
from study.neat_fitness import NeatDriver, genome_policy, network_inputs
from study.presets import preset_neat_config

MAX_STEPS = 200


def hand_drive(track, genome, config, max_steps=MAX_STEPS):
    """One car on RaceEnv: sum of distance * speed * 1e-6 over every step it takes (the step
    that crashes included: the car was alive when it took it), and the steps taken."""
    env = sim.RaceEnv(track, max_steps=max_steps)
    act = genome_policy(genome, config)
    obs, info = env.reset()
    fitness, terminated, truncated = 0.0, False, False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(act(obs))
        fitness += info["distance"] * info["speed"] * 1e-6
    return fitness, info


@pytest.fixture(scope="module")
def setup(neat_run):
    """Ten fresh genomes plus the evolved best genome of the session's NEAT run."""
    config = Config.from_file(neat_run / "config.ini")
    genomes = list(Population(config, seed=11).population.items())
    best = Genome.load(neat_run / "best_genome.json")
    genomes.append((10_000, best))
    return sim.load_track("map1_loop"), config, genomes


def test_fitness_is_the_hand_accumulated_drive(setup):
    track, config, genomes = setup
    driver = NeatDriver(track, max_steps=MAX_STEPS)
    driver(genomes, config)
    drives = [hand_drive(track, g, config) for _, g in genomes]
    assert [g.fitness for _, g in genomes] == [f for f, _ in drives]
    assert max(f for f, _ in drives) > 0  # somebody drove: the comparison is not 0 == 0


def test_generation_drive_counts_every_cars_steps(setup):
    track, config, genomes = setup
    driver = NeatDriver(track, max_steps=MAX_STEPS)
    driver(genomes, config)
    infos = [info for _, info in (hand_drive(track, g, config) for _, g in genomes)]
    drive = driver.generations[-1]
    assert drive.env_steps == sum(i["steps"] for i in infos)
    assert drive.steps == max(i["steps"] for i in infos)
    assert drive.max_laps == max(i["laps"] for i in infos)
    assert drive.best_distance == max(i["distance"] for i in infos)


def test_distance_fitness_is_distance_in_thousands_of_px(setup):
    track, config, genomes = setup
    driver = NeatDriver(track, max_steps=MAX_STEPS, fitness="distance")
    driver(genomes, config)
    for _, genome in genomes:
        _, info = hand_drive(track, genome, config)
        assert genome.fitness == pytest.approx(info["distance"] / 1000.0)


def test_network_inputs_are_int_d_over_30():
    obs = np.array([0.0, 29.9, 30.0, 299.0, 300.0], dtype=np.float32)
    assert network_inputs(obs).tolist() == [0.0, 0.0, 1.0, 9.0, 10.0]


def test_unknown_fitness_is_rejected_with_the_known_ones():
    with pytest.raises(ValueError, match="study"):
        NeatDriver(sim.load_track("map1_loop"), fitness="speed")


def test_paper_preset_is_table_ii():
    config = preset_neat_config("paper")
    assert config.neat.pop_size == 200
    assert config.genome.activation_default == "tanh"
    assert config.genome.activation_mutate_rate == 0.02
    assert (config.genome.node_add_prob, config.genome.node_delete_prob) == (0.2, 0.2)
    assert (config.genome.conn_add_prob, config.genome.conn_delete_prob) == (0.5, 0.5)
    assert config.stagnation.max_stagnation == 10
    assert config.stagnation.species_elitism == 1
    assert config.stagnation.species_fitness_func == "max"
    assert config.reproduction.elitism == 2


@pytest.mark.slow
def test_a_kept_env_is_found_by_its_tracks_identity_not_its_id(monkeypatch):
    """Python reuses an object's ``id`` once the object is gone, so a cache keyed by
    ``id(track)`` could hand a new track another track's env. Here every ``id`` in
    ``study.neat_fitness`` is the same number, as a reused one would be: the driver must
    still give each track its own env, and the same env again for the same track."""
    import study.neat_fitness

    monkeypatch.setattr(study.neat_fitness, "id", lambda obj: 0, raising=False)
    loop, curves = sim.load_track("map1_loop"), sim.load_track("map2_curves")
    driver = NeatDriver([loop, curves], max_steps=MAX_STEPS)
    first = driver.env(4)
    assert first.track is loop
    assert driver.env(4, curves).track is curves
    assert driver.env(4, loop) is first and driver.env(4, "map1_loop") is first
    assert driver.env(5, loop) is not first and driver.env(5, loop).n_cars == 5
