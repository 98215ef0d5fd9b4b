"""InnovationTracker: the same structural mutation in one generation gets the same numbers."""

import numpy as np

from neatlite.genome import Genome
from neatlite.innovation import InnovationTracker
from neatlite.mutation import add_connection, add_node


def test_same_pair_same_generation_same_number():
    t = InnovationTracker(10, 5)
    assert t.connection_innovation(-1, 0) == 10
    assert t.connection_innovation(-2, 0) == 11
    assert t.connection_innovation(-1, 0) == 10
    t.start_generation()
    assert t.connection_innovation(-1, 0) == 12  # a later generation: a new innovation


def test_split_reuses_node_id_and_both_innovations():
    t = InnovationTracker(0, 3)
    assert t.split_innovation(-1, 0) == (3, 0, 1)
    assert t.split_innovation(-1, 0) == (3, 0, 1)
    assert t.split_innovation(-2, 0) == (4, 2, 3)
    t.start_generation()
    assert t.split_innovation(-1, 0) == (5, 4, 5)


def test_two_genomes_splitting_the_same_connection_get_identical_genes(small_config):
    config = small_config(num_inputs=1, num_outputs=1, initial_connection="full")
    gc = config.genome
    tracker = InnovationTracker(0, 1)
    rng = np.random.default_rng(0)
    a = Genome.create(1, gc, rng, tracker)
    b = Genome.create(2, gc, rng, tracker)
    tracker.start_generation()
    assert add_node(a, gc, rng, tracker) and add_node(b, gc, rng, tracker)
    assert set(a.nodes) == set(b.nodes) == {0, 1}
    innovations = lambda g: {k: c.innovation for k, c in g.connections.items()}  # noqa: E731
    assert innovations(a) == innovations(b) == {(-1, 0): 0, (-1, 1): 1, (1, 0): 2}


def test_two_genomes_adding_the_same_connection_share_its_number(small_config):
    config = small_config(num_inputs=1, num_outputs=1, initial_connection="unconnected")
    gc = config.genome
    tracker = InnovationTracker(0, 1)
    rng = np.random.default_rng(0)
    a, b = Genome.create(1, gc, rng, tracker), Genome.create(2, gc, rng, tracker)
    while not add_connection(a, gc, rng, tracker):
        pass
    while not add_connection(b, gc, rng, tracker):
        pass
    assert a.connections[(-1, 0)].innovation == b.connections[(-1, 0)].innovation == 0
    assert tracker.next_innovation == 1


def test_state_round_trip():
    t = InnovationTracker(0, 2)
    t.split_innovation(-1, 0)
    t.connection_innovation(-2, 1)
    u = InnovationTracker.from_dict(t.to_dict())
    assert u.split_innovation(-1, 0) == t.split_innovation(-1, 0)
    assert u.connection_innovation(-3, 1) == t.connection_innovation(-3, 1)
