"""Reproduction steps: adjusted fitness, spawn counts, parent selection, elitism."""

import numpy as np
import pytest
from core_helpers import make_genome, small_config

from neatlite.config import Config, NeatSection, ReproductionSection, SpeciesSetSection
from neatlite.innovation import InnovationTracker
from neatlite.reproduction import Reproduction, adjusted_fitness, select_parents, spawn_counts
from neatlite.species import Species, SpeciesSet


def _species(key, fitnesses, start_key):
    members = {}
    for i, f in enumerate(fitnesses):
        members[start_key + i] = make_genome(start_key + i, [(0, 0.0)], [], fitness=f)
    return Species(key, 0, 0, next(iter(members.values())), members)


def test_adjusted_fitness_is_shifted_mean():
    a = _species(1, [1.0, 3.0], 1)  # mean 2
    b = _species(2, [5.0], 10)  # mean 5
    # population range 1..5 -> (2 - 1) / 4 and (5 - 1) / 4
    assert adjusted_fitness([a, b]) == [pytest.approx(0.25), pytest.approx(1.0)]
    assert a.adjusted_fitness == pytest.approx(0.25)
    c = _species(3, [0.2, 0.4], 20)  # range 0.2 < 1: divided by 1
    assert adjusted_fitness([c]) == [pytest.approx(0.1)]


def test_spawn_counts_by_hand():
    # 2 each first; 14 free places shared 1 : 3 -> 3.5 and 10.5; remainders tie -> first
    assert spawn_counts([0.25, 0.75], 18, 2) == [6, 12]
    assert spawn_counts([0.0, 0.0, 0.0], 10, 1) == [4, 3, 3]
    # too many species for the minima: only the best pop_size // minimum reproduce
    assert spawn_counts([1.0, 2.0], 3, 2) == [0, 3]
    assert spawn_counts([0.5, 0.1, 0.9, 0.2], 7, 2) == [2, 0, 3, 2]
    assert spawn_counts([0.5, 0.7], 1, 2) == [0, 2]
    counts = spawn_counts([0.3, 0.1, 0.6, 0.0], 150, 2)
    assert sum(counts) == 150 and min(counts) == 2


def test_select_parents_only_from_the_best_fraction():
    ranked = [make_genome(k, [(0, 0.0)], [], fitness=10 - k) for k in range(10)]
    rng = np.random.default_rng(0)
    chosen = {p.key for _ in range(500) for p in select_parents(ranked, 0.3, rng)}
    assert chosen == {0, 1, 2}  # ceil(0.3 * 10) = 3
    assert {p.key for _ in range(50) for p in select_parents(ranked[:1], 0.3, rng)} == {0}
    assert {p.key for _ in range(200) for p in select_parents(ranked, 0.01, rng)} == {0, 1}


def _run_one_reproduction(elitism, pop_size=20):
    config = Config(
        neat=NeatSection(pop_size=pop_size),
        genome=small_config().genome,
        species_set=SpeciesSetSection(compatibility_threshold=3.0),
        reproduction=ReproductionSection(elitism=elitism, min_species_size=1),
    )
    rng = np.random.default_rng(4)
    tracker = InnovationTracker(0, 2)
    repro = Reproduction(config)
    pop = repro.create_new(pop_size, rng, tracker)
    for i, g in enumerate(pop.values()):
        g.fitness = float(i)
    species = SpeciesSet(config.species_set)
    species.speciate(pop, 0, config.genome)
    return pop, species, repro.reproduce(species, 0, rng, tracker), config


def test_new_generation_has_pop_size_and_keeps_elites_unchanged():
    old, species, new, config = _run_one_reproduction(elitism=2)
    assert len(new) == 20
    for s in species.species.values():
        best = sorted(s.members.values(), key=lambda g: -g.fitness)[:2]
        for g in best:
            assert new[g.key] is g  # same genome, same id, unchanged
    children = [g for k, g in new.items() if k not in old]
    assert children and all(g.fitness is None for g in children)
    assert min(k for k in new if k not in old) == 21
    for g in new.values():
        g.validate(config.genome)


def test_without_elitism_everyone_is_new():
    old, _, new, _ = _run_one_reproduction(elitism=0)
    assert not set(old) & set(new)
