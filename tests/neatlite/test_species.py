"""Speciation and stagnation on hand-built genomes with known distances."""

import dataclasses
from pathlib import Path

import pytest

from neatlite.checkpoint import restore_checkpoint, save_checkpoint
from neatlite.config import Config, SpeciesSetSection, StagnationSection
from neatlite.population import Population
from neatlite.species import SpeciesSet
from neatlite.stagnation import update_stagnation

XOR_CONFIG = Path(__file__).resolve().parents[2] / "examples" / "xor_config.ini"


@pytest.fixture
def bias_genome(make_genome):
    """``bias_genome(key, bias, fitness=None)``: one output node, no connections. The
    neat-python distance between two such genomes is 0.5 * |bias difference|
    (compatibility_weight_coefficient 0.5)."""

    def make(key, bias, fitness=None):
        return make_genome(key, [(0, bias)], [], fitness=fitness)

    return make


@pytest.fixture
def genome_config(small_config):
    """The genome section of ``small_config(num_outputs=1)``."""
    return small_config(num_outputs=1).genome


def test_genomes_group_by_distance_to_representatives(bias_genome, genome_config):
    species = SpeciesSet(SpeciesSetSection(compatibility_threshold=1.0))
    pop = {k: bias_genome(k, b) for k, b in [(1, 0.0), (2, 1.0), (3, 5.0), (4, 5.5), (5, 1.9)]}
    species.speciate(pop, 0, genome_config)
    groups = sorted(sorted(s.members) for s in species.species.values())
    # 1 founds a species; 2 is 0.5 away; 3 founds; 4 is 0.25 from 3; 5 is 0.95 from 1
    assert groups == [[1, 2, 5], [3, 4]]
    assert species.get_species(4).representative is pop[3]
    assert species.get_species_id(5) == species.get_species_id(1)


def test_closest_species_wins_and_representatives_carry_over(bias_genome, genome_config):
    species = SpeciesSet(SpeciesSetSection(compatibility_threshold=2.0))
    species.speciate({1: bias_genome(1, 0.0), 2: bias_genome(2, 3.0)}, 0, genome_config)
    sid_low, sid_high = species.get_species_id(1), species.get_species_id(2)
    # next generation: 10 is 0.9 from rep 1 and 0.6 from rep 2 -> the closer species
    nxt = {10: bias_genome(10, 1.8), 11: bias_genome(11, 0.1), 12: bias_genome(12, 3.2)}
    species.speciate(nxt, 1, genome_config)
    assert species.get_species_id(11) == sid_low and species.get_species_id(12) == sid_high
    assert species.get_species_id(10) == sid_high
    assert species.species[sid_low].representative is nxt[11]  # closest to the old rep


def test_empty_species_disappear_and_new_ones_get_new_keys(bias_genome, genome_config):
    species = SpeciesSet(SpeciesSetSection(compatibility_threshold=1.0))
    species.speciate({1: bias_genome(1, 0.0), 2: bias_genome(2, 10.0)}, 0, genome_config)
    species.speciate({3: bias_genome(3, 0.2), 4: bias_genome(4, 0.3)}, 1, genome_config)
    assert len(species.species) == 1 and species.next_key == 3
    species.speciate({5: bias_genome(5, 0.2), 6: bias_genome(6, -20.0)}, 2, genome_config)
    assert sorted(species.species) == [1, 3]
    assert species.species[3].created == 2


def test_threshold_adapts_toward_target(bias_genome, genome_config):
    section = SpeciesSetSection(compatibility_threshold=1.0, target_num_species=1,
                                compatibility_threshold_step=0.5)  # fmt: skip
    species = SpeciesSet(section)
    pop = {k: bias_genome(k, 1.5 * k) for k in range(1, 5)}
    species.speciate(pop, 0, genome_config)
    assert len(species.species) > 1 and species.threshold == 1.5
    low = SpeciesSet(SpeciesSetSection(compatibility_threshold=1.0, target_num_species=3,
                                       compatibility_threshold_min=0.8))  # fmt: skip
    low.speciate({1: bias_genome(1, 0.0)}, 0, genome_config)
    assert low.threshold == 0.9
    low.speciate({1: bias_genome(1, 0.0)}, 1, genome_config)
    assert low.threshold == 0.8  # never below the minimum
    assert section.compatibility_threshold == 1.0  # the config is not run state


@pytest.fixture
def make_species_set(bias_genome, genome_config):
    """``make_species_set(fitness_by_species)``: one species per list of member fitnesses."""

    def make(fitness_by_species):
        species = SpeciesSet(SpeciesSetSection(compatibility_threshold=0.1))
        pop, key = {}, 1
        for i, fits in enumerate(fitness_by_species):
            for f in fits:
                pop[key] = bias_genome(key, 10.0 * i, fitness=f)
                key += 1
        species.speciate(pop, 0, genome_config)
        return species

    return make


def test_stagnation_after_max_stagnation_generations(make_species_set):
    species = make_species_set([[1.0, 3.0], [2.0]])
    section = StagnationSection(species_fitness_func="max", max_stagnation=3, species_elitism=0)
    for gen in range(3):
        result = update_stagnation(species.species, gen, section)
        assert not any(stagnant for _, _, stagnant in result)
    result = update_stagnation(species.species, 3, section)
    assert [stagnant for _, _, stagnant in result] == [True, True]
    first = species.species[1]
    assert first.fitness == 3.0 and first.fitness_history == [3.0] * 4 and first.last_improved == 0


def test_improvement_resets_the_clock_and_species_elitism_protects_the_best(make_species_set):
    species = make_species_set([[1.0], [2.0], [5.0]])
    section = StagnationSection(species_fitness_func="mean", max_stagnation=2, species_elitism=1)
    update_stagnation(species.species, 0, section)
    species.species[1].members[1].fitness = 1.5  # species 1 improves in generation 1
    update_stagnation(species.species, 1, section)
    result = update_stagnation(species.species, 2, section)
    stagnant = {sid: flag for sid, _, flag in result}
    assert stagnant == {1: False, 2: True, 3: False}  # 3 is the best species: protected
    assert [sid for sid, _, _ in result] == [1, 2, 3]  # worst first


@pytest.fixture
def three_species(bias_genome, genome_config):
    """``three_species(assignment)``: a species set of three species under that rule.

    Founders 0.0, 10.0 and 4.4: pairwise distances 5.0, 2.2 and 2.8, all >= the threshold 2.0,
    so they found species 1, 2 and 3 in that order.
    """

    def make(assignment):
        section = SpeciesSetSection(compatibility_threshold=2.0, species_assignment=assignment)
        species = SpeciesSet(section)
        founders = {1: bias_genome(1, 0.0), 2: bias_genome(2, 10.0), 3: bias_genome(3, 4.4)}
        species.speciate(founders, 0, genome_config)
        assert [species.get_species_id(k) for k in (1, 2, 3)] == [1, 2, 3]
        return species

    return make


# Genome 10 (bias 3.0) is 1.5 from species 1's representative and 0.7 from species 3's, both
# within 2.0, and 3.5 from species 2's. 11, 12 and 13 keep every species alive.
NEXT = [(10, 3.0), (11, 0.1), (12, 10.1), (13, 4.5)]


def test_first_assignment_joins_the_first_compatible_species_in_key_order(
    bias_genome, genome_config, three_species
):
    species = three_species("first")
    species.speciate({k: bias_genome(k, b) for k, b in NEXT}, 1, genome_config)
    assert species.get_species_id(10) == 1  # paper, sec. 3.3: first compatible, not closest
    assert sorted(species.species[1].members) == [10, 11]
    assert species.species[1].representative.key == 11  # still the member closest to old rep
    assert sorted(species.species[3].members) == [13]


def test_closest_assignment_joins_the_nearest_compatible_species(
    bias_genome, genome_config, three_species
):
    species = three_species("closest")
    species.speciate({k: bias_genome(k, b) for k, b in NEXT}, 1, genome_config)
    assert species.get_species_id(10) == 3
    assert sorted(species.species[1].members) == [11]
    assert sorted(species.species[3].members) == [10, 13]


def test_first_assignment_scans_species_by_key_not_by_dict_order(
    bias_genome, genome_config, three_species
):
    species = three_species("first")
    species.species = dict(reversed(species.species.items()))  # 3, 2, 1
    species.speciate({k: bias_genome(k, b) for k, b in NEXT}, 1, genome_config)
    assert species.get_species_id(10) == 1


def test_first_assignment_sees_species_founded_earlier_in_the_same_generation(
    bias_genome, genome_config
):
    section = SpeciesSetSection(compatibility_threshold=2.0, species_assignment="first")
    first, closest = SpeciesSet(section), SpeciesSet(dataclasses.replace(section,
                                                     species_assignment="closest"))  # fmt: skip
    # 1 founds species 1; 5 (2.1 from it) founds species 2 in the same generation; 4 is 1.9
    # from 1 and 0.2 from 5: the first rule puts it in species 1, the closest rule in 2
    pop = {1: bias_genome(1, 0.0), 5: bias_genome(5, 4.2), 4: bias_genome(4, 3.8)}
    first.speciate(pop, 0, genome_config)
    closest.speciate(pop, 0, genome_config)
    assert first.get_species_id(5) == 2 and first.get_species_id(4) == 1
    assert closest.get_species_id(5) == 2 and closest.get_species_id(4) == 2


@pytest.fixture
def xor_history(xor_eval_genomes):
    """``xor_history(config, seed, checkpoint_at=None, tmp_path=None)``: per generation (best
    fitness, sum of fitnesses) of 6 XOR generations, and the final (species id, size) pairs.

    With ``checkpoint_at``, the run is saved after that many generations, restored from the
    file and finished by the restored population.
    """

    def run(config, seed, checkpoint_at=None, tmp_path=None):
        history = []

        def fitness(genomes, cfg):
            xor_eval_genomes(genomes, cfg)
            best, total = max(g.fitness for _, g in genomes), sum(g.fitness for _, g in genomes)
            history.append((best, total))

        population = Population(config, seed=seed)
        if checkpoint_at is not None:
            population.run(fitness, checkpoint_at)
            save_checkpoint(population, tmp_path / "ck")
            population = restore_checkpoint(tmp_path / "ck")
        population.run(fitness, 6 - population.generation)
        members = sorted(gid for s in population.species.species.values() for gid in s.members)
        assert members == sorted(population.population)  # every genome in exactly one species
        sizes = sorted((sid, len(s.members)) for sid, s in population.species.species.items())
        return history, sizes

    return run


@pytest.mark.slow
def test_both_assignment_rules_give_reproducible_resumable_and_different_runs(
    tmp_path, xor_history
):
    config = Config.from_file(XOR_CONFIG).replace(neat={"no_fitness_termination": True})
    assert config.species_set.species_assignment == "closest"
    first = config.replace(species_set={"species_assignment": "first"})
    runs = {}
    for rule, cfg in (("closest", config), ("first", first)):
        runs[rule] = xor_history(cfg, seed=0)
        assert len(runs[rule][0]) == 6
        assert xor_history(cfg, seed=0) == runs[rule]  # same seed, same run
        assert xor_history(cfg, seed=0, checkpoint_at=3, tmp_path=tmp_path) == runs[rule]
        assert xor_history(cfg, seed=1) != runs[rule]
    assert runs["first"] != runs["closest"]  # the option is live
