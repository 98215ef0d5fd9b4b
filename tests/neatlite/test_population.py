"""Population: the run contract, determinism, fitness checks, termination and extinction."""

import math

import numpy as np
import pytest

from neatlite.config import Config, GenomeSection, NeatSection, StagnationSection
from neatlite.errors import CompleteExtinctionError, FitnessError
from neatlite.population import Population
from neatlite.reporting import BaseReporter


def _config(**neat):
    base = dict(pop_size=30, fitness_threshold=3.9)
    base.update(neat)
    return Config(neat=NeatSection(**base), genome=GenomeSection(num_inputs=2, num_outputs=1))


def _fingerprint(pop):
    return [(k, g.to_dict()) for k, g in pop.population.items()], pop.rng.bit_generator.state


@pytest.mark.slow
def test_same_seed_same_run_bit_for_bit(xor_eval_genomes):
    a, b = Population(_config(), seed=5), Population(_config(), seed=5)
    wa, wb = a.run(xor_eval_genomes, 6), b.run(xor_eval_genomes, 6)
    assert wa.to_dict() == wb.to_dict() and _fingerprint(a) == _fingerprint(b)
    c = Population(_config(), seed=6)
    c.run(xor_eval_genomes, 6)
    assert _fingerprint(c) != _fingerprint(a)


def test_two_populations_interleaved_do_not_disturb_each_other(xor_eval_genomes):
    a, b = Population(_config(), seed=1), Population(_config(), seed=1)
    for _ in range(3):
        a.run(xor_eval_genomes, 1)
        Population(_config(), seed=99).run(xor_eval_genomes, 1)
        b.run(xor_eval_genomes, 1)
    assert _fingerprint(a) == _fingerprint(b)


def test_a_generator_can_be_passed_as_seed():
    a = Population(_config(), seed=np.random.default_rng(12))
    b = Population(_config(), seed=12)
    assert _fingerprint(a) == _fingerprint(b)


def test_seed_from_config_when_not_given():
    a = Population(_config(seed=3))
    b = Population(_config(), seed=3)
    assert _fingerprint(a) == _fingerprint(b)


def test_run_contract_and_generation_counter():
    calls = []

    def fitness(genomes, config):
        assert isinstance(genomes, list) and all(isinstance(k, int) for k, _ in genomes)
        calls.append(len(genomes))
        for k, g in genomes:
            g.fitness = float(k % 7)

    pop = Population(_config(fitness_threshold=1e9), seed=0)
    best = pop.run(fitness, 4)
    assert calls == [30] * 4 and pop.generation == 4
    assert best.fitness == 6.0 and pop.best_genome is best


@pytest.mark.parametrize("bad", [None, math.nan, math.inf, "high"])
def test_bad_fitness_names_the_genome(bad):
    def fitness(genomes, config):
        for k, g in genomes:
            g.fitness = bad if k == 7 else 1.0

    with pytest.raises(FitnessError, match="genome 7"):
        Population(_config(), seed=0).run(fitness, 1)


def test_numpy_fitness_values_are_accepted():
    def fitness(genomes, config):
        for k, g in genomes:
            g.fitness = np.float32(k) if k % 2 else np.int64(k)

    best = Population(_config(fitness_threshold=1e9), seed=0).run(fitness, 1)
    assert best.fitness == 30.0 and type(best.fitness) is float


@pytest.mark.parametrize("criterion, stops", [("max", True), ("mean", False), ("min", False)])
def test_fitness_criterion(criterion, stops):
    def fitness(genomes, config):
        for k, g in genomes:
            g.fitness = 10.0 if k == 1 else 0.0

    pop = Population(_config(fitness_criterion=criterion, fitness_threshold=5.0), seed=0)
    pop.run(fitness, 3)
    assert pop.generation == (0 if stops else 3)


def test_no_fitness_termination_runs_all_generations(xor_eval_genomes):
    seen = []

    class Spy(BaseReporter):
        def found_solution(self, config, generation, best):
            seen.append(generation)

    pop = Population(_config(no_fitness_termination=True, fitness_threshold=-1.0), seed=0)
    pop.add_reporter(Spy())
    pop.run(xor_eval_genomes, 3)
    assert pop.generation == 3 and seen == [3]
    with pytest.raises(ValueError, match="generation limit"):
        pop.run(xor_eval_genomes)


def _stagnating_config(reset):
    return Config(
        neat=NeatSection(pop_size=10, fitness_threshold=1e9, reset_on_extinction=reset),
        genome=GenomeSection(num_inputs=2, num_outputs=1),
        stagnation=StagnationSection(max_stagnation=1, species_elitism=0),
    )


def constant_fitness(genomes, config):
    for _, g in genomes:
        g.fitness = 1.0


def test_complete_extinction_raises_or_resets():
    with pytest.raises(CompleteExtinctionError):
        Population(_stagnating_config(False), seed=0).run(constant_fitness, 5)
    events = []

    class Spy(BaseReporter):
        def complete_extinction(self):
            events.append("extinct")

    pop = Population(_stagnating_config(True), seed=0)
    pop.add_reporter(Spy())
    pop.run(constant_fitness, 5)
    assert events and len(pop.population) == 10 and pop.species.species


def test_reporter_hooks_in_order(xor_eval_genomes):
    log = []

    class Spy(BaseReporter):
        def start_generation(self, generation):
            log.append(("start", generation))

        def post_evaluate(self, config, population, species_set, best):
            log.append(("evaluated", len(population)))

        def end_generation(self, config, population, species_set):
            log.append(("end", len(population)))

    pop = Population(_config(fitness_threshold=1e9), seed=0)
    pop.add_reporter(Spy())
    pop.run(xor_eval_genomes, 2)
    assert log == [("start", 0), ("evaluated", 30), ("end", 30),
                   ("start", 1), ("evaluated", 30), ("end", 30)]  # fmt: skip


@pytest.mark.slow
def test_xor_is_solved_with_population_150(xor_eval_genomes):
    config = Config.from_string(XOR_INI)
    solved = 0
    for seed in (0, 1, 2):
        best = Population(config, seed=seed).run(xor_eval_genomes, 150)
        solved += best.fitness >= 3.9
        assert np.isfinite(best.fitness)
    assert solved >= 2


XOR_INI = """
[NEAT]
pop_size = 150
fitness_criterion = max
fitness_threshold = 3.9
reset_on_extinction = False
no_fitness_termination = False
[DefaultGenome]
num_inputs = 2
num_outputs = 1
activation_default = sigmoid
activation_options = sigmoid
[DefaultSpeciesSet]
[DefaultStagnation]
species_fitness_func = max
max_stagnation = 20
species_elitism = 2
[DefaultReproduction]
elitism = 2
survival_threshold = 0.2
min_species_size = 2
"""
