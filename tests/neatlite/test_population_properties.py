"""Property test: any valid configuration runs, and every genome it makes is valid."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from neatlite.config import (
    Config,
    GenomeSection,
    NeatSection,
    ReproductionSection,
    SpeciesSetSection,
    StagnationSection,
)
from neatlite.population import Population

MODES = ["unconnected", "fs_neat_nohidden", "fs_neat_hidden", "full_nodirect", "full_direct",
         "partial_nodirect 0.5", "partial_direct 0.3"]  # fmt: skip


def weight_sum_fitness(genomes, config):
    for _, g in genomes:
        g.fitness = sum(c.weight for c in g.connections.values() if c.enabled) - len(g.nodes)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    mode=st.sampled_from(MODES),
    hidden=st.integers(0, 2),
    feed_forward=st.booleans(),
    single=st.booleans(),
    surer=st.sampled_from(["default", "true", "false"]),
    paper_distance=st.booleans(),
    both=st.booleans(),
    elitism=st.integers(0, 3),
    min_species=st.integers(1, 3),
    threshold=st.floats(0.3, 4.0),
    target=st.sampled_from([None, 2, 5]),
)
@pytest.mark.slow
def test_any_config_runs_and_keeps_genomes_valid(seed, mode, hidden, feed_forward, single,
                                                 surer, paper_distance, both, elitism,
                                                 min_species, threshold, target):  # fmt: skip
    config = Config(
        neat=NeatSection(pop_size=24, fitness_threshold=1e9, reset_on_extinction=True),
        genome=GenomeSection(
            num_inputs=3, num_outputs=2, num_hidden=hidden, initial_connection=mode,
            feed_forward=feed_forward, single_structural_mutation=single,
            structural_mutation_surer=surer, node_add_prob=0.4, node_delete_prob=0.2,
            conn_add_prob=0.6, conn_delete_prob=0.3, enabled_mutate_rate=0.1,
            compatibility_excess_coefficient=1.0 if paper_distance else None,
        ),
        species_set=SpeciesSetSection(compatibility_threshold=threshold,
                                      target_num_species=target),
        stagnation=StagnationSection(max_stagnation=2, species_elitism=1),
        reproduction=ReproductionSection(elitism=elitism, min_species_size=min_species,
                                         crossover_both_if_equal=both),
    )  # fmt: skip
    pop = Population(config, seed=seed)
    pop.run(weight_sum_fitness, 6)
    assert pop.generation == 6
    members = [gid for s in pop.species.species.values() for gid in s.members]
    assert sorted(members) == sorted(pop.population)  # every genome in exactly one species
    for genome in pop.population.values():
        genome.validate(config.genome)
