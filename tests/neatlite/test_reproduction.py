"""Reproduction steps: adjusted fitness, spawn counts, parent selection, elitism."""

import numpy as np
import pytest

from neatlite.config import Config, NeatSection, ReproductionSection, SpeciesSetSection
from neatlite.errors import ConfigError
from neatlite.innovation import InnovationTracker
from neatlite.reproduction import (
    Reproduction,
    adjusted_fitness,
    choose_parents,
    mutate_copy,
    select_parents,
    spawn_counts,
)
from neatlite.species import Species, SpeciesSet


@pytest.fixture
def make_species(make_genome):
    """``make_species(key, fitnesses, start_key)``: a species of one-node genomes of those
    fitnesses, keyed from ``start_key``; the first is its representative."""

    def make(key, fitnesses, start_key):
        members = {}
        for i, f in enumerate(fitnesses):
            members[start_key + i] = make_genome(start_key + i, [(0, 0.0)], [], fitness=f)
        return Species(key, 0, 0, next(iter(members.values())), members)

    return make


def test_adjusted_fitness_is_shifted_mean(make_species):
    a = make_species(1, [1.0, 3.0], 1)  # mean 2
    b = make_species(2, [5.0], 10)  # mean 5
    # population range 1..5 -> (2 - 1) / 4 and (5 - 1) / 4
    assert adjusted_fitness([a, b]) == [pytest.approx(0.25), pytest.approx(1.0)]
    assert a.adjusted_fitness == pytest.approx(0.25)
    c = make_species(3, [0.2, 0.4], 20)  # range 0.2 < 1: divided by 1
    assert adjusted_fitness([c]) == [pytest.approx(0.1)]


def test_spawn_counts_by_hand():
    # 2 each first; 14 free places shared 1 : 3 -> 3.5 and 10.5; remainders tie -> first
    assert spawn_counts([0.25, 0.75], 18, 2) == [6, 12]
    assert spawn_counts([0.0, 0.0, 0.0], 10, 1) == [4, 3, 3]
    # too many species for the minima: only the best pop_size // minimum reproduce
    assert spawn_counts([1.0, 2.0], 3, 2) == [0, 3]
    assert spawn_counts([0.5, 0.1, 0.9, 0.2], 7, 2) == [2, 0, 3, 2]
    with pytest.raises(ValueError, match="minimum of 2 does not fit in pop_size 1"):
        spawn_counts([0.5, 0.7], 1, 2)
    counts = spawn_counts([0.3, 0.1, 0.6, 0.0], 150, 2)
    assert sum(counts) == 150 and min(counts) == 2


def test_select_parents_only_from_the_best_fraction(make_genome):
    ranked = [make_genome(k, [(0, 0.0)], [], fitness=10 - k) for k in range(10)]
    rng = np.random.default_rng(0)
    chosen = {p.key for _ in range(500) for p in select_parents(ranked, 0.3, rng)}
    assert chosen == {0, 1, 2}  # ceil(0.3 * 10) = 3
    assert {p.key for _ in range(50) for p in select_parents(ranked[:1], 0.3, rng)} == {0}
    assert {p.key for _ in range(200) for p in select_parents(ranked, 0.01, rng)} == {0, 1}


@pytest.fixture
def run_one_reproduction(small_config):
    """``run_one_reproduction(elitism, pop_size=20, threshold=3.0, **reproduction)``: a new
    population, speciated, and one reproduction of it; returns the old population, its
    species, the new population and the config."""

    def run(elitism, pop_size=20, threshold=3.0, **reproduction):
        config = Config(
            neat=NeatSection(pop_size=pop_size),
            genome=small_config().genome,
            species_set=SpeciesSetSection(compatibility_threshold=threshold),
            reproduction=ReproductionSection(elitism=elitism, min_species_size=1, **reproduction),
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

    return run


def test_new_generation_has_pop_size_and_keeps_elites_unchanged(run_one_reproduction):
    old, species, new, config = run_one_reproduction(elitism=2)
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


def test_elites_only_from_species_large_enough_when_asked(run_one_reproduction):
    """The paper copies the champion only of species of more than five networks (sec. 4.1)."""
    old, species, new, _ = run_one_reproduction(
        elitism=1, pop_size=40, threshold=1.0, elitism_min_species_size=6
    )
    sizes = [len(s.members) for s in species.species.values()]
    assert min(sizes) < 6 <= max(sizes)  # the premise: small and large species both exist
    for s in species.species.values():
        champion = max(s.members.values(), key=lambda g: g.fitness)
        assert (champion.key in new) == (len(s.members) >= 6)
    _, _, everyone_new, _ = run_one_reproduction(elitism=1, elitism_min_species_size=21)
    assert all(g.fitness is None for g in everyone_new.values())


def test_without_elitism_everyone_is_new(run_one_reproduction):
    old, _, new, _ = run_one_reproduction(elitism=0)
    assert not set(old) & set(new)


@pytest.fixture
def ranked_genomes(make_genome):
    """``ranked_genomes(start_key, weight, innovation, n=4)``: ``n`` genomes, best first, each
    with one connection ``-1 -> 0`` of its own weight."""

    def make(start_key, weight, innovation, n=4):
        return [
            make_genome(start_key + i, [(0, 0.0)], [(-1, 0, weight + i, True, innovation)],
                        fitness=10.0 - i)
            for i in range(n)
        ]  # fmt: skip

    return make


def test_choose_parents_defaults_are_two_parents_from_the_own_pool(ranked_genomes):
    rc = ReproductionSection(survival_threshold=0.5)
    ranked, other = ranked_genomes(1, 1.0, 0), ranked_genomes(10, 5.0, 1)
    rng = np.random.default_rng(0)
    draws = [choose_parents(ranked, [other], rc, rng) for _ in range(2000)]
    assert all(len(p) == 2 for p in draws)
    assert {g.key for p in draws for g in p} == {1, 2}  # the best half of species 1 only
    # rates of 0 draw nothing extra: the same draws as select_parents alone
    rng_a, rng_b = np.random.default_rng(3), np.random.default_rng(3)
    for _ in range(50):
        assert choose_parents(ranked, [other], rc, rng_a) == select_parents(ranked, 0.5, rng_b)


@pytest.mark.slow
def test_mutate_only_fraction_is_the_share_of_single_parent_children(ranked_genomes):
    ranked = ranked_genomes(1, 1.0, 0)
    rng = np.random.default_rng(1)
    n = 20_000
    for fraction in (0.25, 1.0):
        rc = ReproductionSection(survival_threshold=0.5, mutate_only_fraction=fraction)
        singles = [
            p for p in (choose_parents(ranked, [], rc, rng) for _ in range(n)) if len(p) == 1
        ]
        sd = (fraction * (1 - fraction) / n) ** 0.5
        assert abs(len(singles) / n - fraction) <= 5 * sd + 1e-12
        assert {p[0].key for p in singles} == {1, 2}  # from the parent pool


@pytest.mark.parametrize("rate, n", [(0.001, 200_000), (0.3, 20_000)])
@pytest.mark.slow
def test_interspecies_mating_rate_picks_a_mate_outside_the_species(rate, n, ranked_genomes):
    ranked = ranked_genomes(1, 1.0, 0)
    others = [ranked_genomes(10, 5.0, 1), ranked_genomes(20, 9.0, 2)]
    rc = ReproductionSection(survival_threshold=0.5, interspecies_mating_rate=rate)
    rng = np.random.default_rng(2)
    seconds = [choose_parents(ranked, others, rc, rng)[1].key for _ in range(n)]
    outside = [k for k in seconds if k >= 10]
    sd = (rate * (1 - rate) / n) ** 0.5
    assert abs(len(outside) / n - rate) <= 5 * sd
    assert set(outside) <= {10, 11, 20, 21}  # each other species' parent pool
    assert {k // 10 for k in outside} == {1, 2}  # both other species are drawn
    lonely = [choose_parents(ranked, [], rc, rng)[1].key for _ in range(2000)]
    assert max(lonely) < 10  # with no other species the mate is from its own


def test_bad_rates_are_config_errors_naming_section_and_key():
    for key in ("mutate_only_fraction", "interspecies_mating_rate"):
        for value in (-0.1, 1.5, float("nan")):
            with pytest.raises(ConfigError) as info:
                ReproductionSection(**{key: value})
            assert info.value.section == "DefaultReproduction" and info.value.key == key
            assert key in str(info.value) and "[0, 1]" in str(info.value)
        with pytest.raises(ConfigError, match=key):
            Config.from_string(f"[DefaultReproduction]\n{key} = 2\n", filename="x.ini")


def test_paper_keys_load_here_and_are_rejected_by_neat_python(tmp_path, complete_ini):
    text = "[DefaultReproduction]\nmutate_only_fraction = 0.25\ninterspecies_mating_rate = 0.001\n"
    rc = Config.from_string(complete_ini(text)).reproduction
    assert (rc.mutate_only_fraction, rc.interspecies_mating_rate) == (0.25, 0.001)
    assert "mutate_only_fraction" not in Config().to_ini()  # default configs stay neat-python's
    used = Config(reproduction=rc)
    assert "interspecies_mating_rate" in used.to_ini()
    assert Config.from_string(used.to_ini()) == used
    neat = pytest.importorskip("neat")
    path = tmp_path / "paper.ini"
    used.save(path)
    with pytest.raises(neat.config.UnknownConfigItemError):
        neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                    neat.DefaultStagnation, str(path))  # fmt: skip


@pytest.fixture
def two_species_reproduction(make_genome, small_config, ranked_genomes):
    """``two_species_reproduction(**reproduction)``: one reproduction of two species with
    distinct genes, all mutation switched off; returns copies of the parents by key, the new
    population and the config."""

    def run(**reproduction):
        quiet = dict(
            num_inputs=1, num_outputs=1, initial_connection="full",
            node_add_prob=0.0, conn_add_prob=0.0, node_delete_prob=0.0, conn_delete_prob=0.0,
            weight_mutate_rate=0.0, weight_replace_rate=0.0, bias_mutate_rate=0.0,
            bias_replace_rate=0.0, enabled_mutate_rate=0.0,
        )  # fmt: skip
        config = Config(
            neat=NeatSection(pop_size=40),
            genome=small_config(**quiet).genome,
            reproduction=ReproductionSection(survival_threshold=0.5, **reproduction),
        )
        a = ranked_genomes(1, 1.0, 0, n=10)  # connection -1 -> 0, innovation 0
        b = [make_genome(100 + i, [(0, 0.0), (1, 0.0)],
                         [(-1, 1, 50.0 + i, True, 1), (1, 0, 70.0 + i, False, 2)],
                         fitness=20.0 - i)
             for i in range(10)]  # fmt: skip
        species_set = SpeciesSet(config.species_set)
        for key, members in ((1, a), (2, b)):
            species_set.species[key] = Species(key, 0, 0, members[0], {g.key: g for g in members})
        snapshot = {g.key: g.copy() for g in a + b}
        repro = Reproduction(config, next_genome_key=1000)
        new = repro.reproduce(species_set, 0, np.random.default_rng(5), InnovationTracker(3, 2))
        return snapshot, new, config

    return run


def _genes(g):
    return (
        {k: (c.weight, c.enabled, c.innovation) for k, c in g.connections.items()},
        {k: (n.bias, n.activation) for k, n in g.nodes.items()},
    )


def test_mutate_only_children_are_copies_of_one_parent(two_species_reproduction):
    parents, new, config = two_species_reproduction(mutate_only_fraction=1.0)
    children = [g for k, g in new.items() if k >= 1000]
    assert len(children) == 40
    parent_genes = [_genes(p) for p in parents.values()]
    for child in children:
        assert _genes(child) in parent_genes and child.fitness is None
        child.validate(config.genome)
    # b's second gene is disabled: crossing a genome with itself would re-enable it 25 % of
    # the time, a copy never does
    assert all(not c.connections[(1, 0)].enabled for c in children if (1, 0) in c.connections)
    # with crossover (the default) some children mix two parents' genes
    _, crossed, _ = two_species_reproduction()
    mixed = [g for k, g in crossed.items() if k >= 1000 and _genes(g) not in parent_genes]
    assert mixed


def test_mutate_copy_leaves_the_parent_untouched(ranked_genomes, small_config):
    parent = ranked_genomes(1, 1.0, 0, n=1)[0]
    before = _genes(parent)
    config = small_config(
        num_inputs=1, num_outputs=1, weight_mutate_rate=1.0, node_add_prob=1.0,
        node_delete_prob=0.0, conn_delete_prob=0.0,
    )  # fmt: skip
    child = mutate_copy(parent, 7, config, np.random.default_rng(0), InnovationTracker(5, 3))
    assert _genes(parent) == before and parent.key == 1 and parent.fitness == 10.0
    assert child.key == 7 and child.fitness is None and 3 in child.nodes
    assert child.connections[(-1, 0)].weight != before[0][(-1, 0)][0]


def test_interspecies_children_of_the_weaker_species_carry_the_fitter_mates_genes(
    two_species_reproduction,
):
    # species 1 (innovation 0 only) is weaker; a child of it with a species-2 mate takes the
    # fitter mate's disjoint genes (innovations 1, 2) and loses innovation 0
    def only_species_1_genes(new):
        return [g for k, g in new.items() if k >= 1000 and set(g.connections) == {(-1, 0)}]

    assert only_species_1_genes(two_species_reproduction()[1])
    assert not only_species_1_genes(two_species_reproduction(interspecies_mating_rate=1.0)[1])
