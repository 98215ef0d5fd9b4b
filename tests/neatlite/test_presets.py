"""Presets carry the study's Table II and the NEAT paper's sec. 4.1 values."""

from neatlite.config import Config
from neatlite.presets import paper_sec41, study_table2


def test_table2_values():
    c = study_table2()
    assert c.pop_size == 200
    g = c.genome
    assert (g.node_add_prob, g.node_delete_prob, g.conn_add_prob, g.conn_delete_prob) == (
        0.2, 0.2, 0.5, 0.5)  # fmt: skip
    assert g.activation_mutate_rate == 0.02 and g.activation_default == "tanh"
    assert len(g.activation_options) > 1  # else the activation mutation could change nothing
    assert c.neat.no_fitness_termination  # a run lasts its generation budget
    assert c.stagnation.max_stagnation == 10 and c.stagnation.species_elitism == 1
    assert c.stagnation.species_fitness_func == "max" and c.reproduction.elitism == 2
    assert Config.from_string(c.to_ini()) == c


def test_paper_values_and_overrides():
    c = paper_sec41(neat={"pop_size": 50})
    g = c.genome
    assert c.pop_size == 50 and c.species_set.compatibility_threshold == 3.0
    assert (g.compatibility_excess_coefficient, g.compatibility_disjoint_coefficient,
            g.compatibility_weight_coefficient) == (1.0, 1.0, 0.4)  # fmt: skip
    assert (g.node_add_prob, g.conn_add_prob) == (0.03, 0.05)
    assert g.activation_default == "neat_sigmoid" and c.stagnation.max_stagnation == 15
    rc = c.reproduction
    assert (rc.mutate_only_fraction, rc.interspecies_mating_rate) == (0.25, 0.001)
    assert c.species_set.species_assignment == "first"  # sec. 3.3's rule
    assert study_table2().species_set.species_assignment == "closest"  # neat-python's rule
    assert Config.from_string(c.to_ini()) == c
