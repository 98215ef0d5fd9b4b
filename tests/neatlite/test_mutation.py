"""Mutation operators, one by one, and property tests on long random mutation sequences."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from neatlite import mutation as m
from neatlite.genome import Genome
from neatlite.graphs import has_cycle
from neatlite.innovation import InnovationTracker


@pytest.fixture
def operands(small_config):
    """``operands(**genome)``: what an operator works with, the genome section of
    ``small_config(**genome)``, a tracker whose next innovation is 100 and next node 10, and
    a generator."""

    def make(**genome):
        gc = small_config(**genome).genome
        tracker = InnovationTracker(100, 10)
        return gc, tracker, np.random.default_rng(0)

    return make


def test_add_node_splits_an_enabled_connection(make_genome, operands):
    gc, tracker, rng = operands(num_inputs=1, num_outputs=1)
    g = make_genome(1, [(0, 0.3)], [(-1, 0, 0.7, True, 5)])
    assert m.add_node(g, gc, rng, tracker)
    assert g.connections[(-1, 0)].enabled is False
    assert g.connections[(-1, 10)].weight == 1.0 and g.connections[(-1, 10)].innovation == 100
    assert g.connections[(10, 0)].weight == 0.7 and g.connections[(10, 0)].innovation == 101
    assert g.nodes[10].kind == "hidden" and g.nodes[10].bias == 0.0
    g.validate(gc)


def test_add_node_splits_a_disabled_connection_too(make_genome, operands):
    # only with the extension key; the default is enabled connections only (next test)
    gc, tracker, rng = operands(num_inputs=1, num_outputs=1, node_add_splits_disabled=True)
    g = make_genome(1, [(0, 0.3)], [(-1, 0, 0.7, False, 5)])
    assert m.add_node(g, gc, rng, tracker)
    assert not g.connections[(-1, 0)].enabled
    assert g.connections[(-1, 10)].enabled and g.connections[(10, 0)].weight == 0.7


def test_add_node_by_default_never_splits_a_disabled_connection(
    make_genome, operands, small_config
):
    gc, tracker, rng = operands(num_inputs=1, num_outputs=1)
    assert gc.node_add_splits_disabled is False
    only_disabled = make_genome(1, [(0, 0.3)], [(-1, 0, 0.7, False, 5)])
    assert not m.add_node(only_disabled, gc, rng, tracker)
    assert list(only_disabled.connections) == [(-1, 0)] and list(only_disabled.nodes) == [0]
    surer = small_config(num_inputs=2, num_outputs=1, structural_mutation_surer="true").genome
    assert m.add_node(only_disabled, surer, rng, tracker)  # no enabled one: add a connection
    assert (-1, 0) in only_disabled.connections and len(only_disabled.nodes) == 1
    split = {True: set(), False: set()}
    for seed in range(40):
        for splits_disabled in (True, False):
            gc_seed = small_config(
                num_inputs=2, num_outputs=1, node_add_splits_disabled=splits_disabled
            ).genome
            conns = [(-1, 0, 0.7, False, 5), (-2, 0, -0.4, True, 6)]
            g = make_genome(1, [(0, 0.3)], conns)
            tracker = InnovationTracker(100, 10)
            assert m.add_node(g, gc_seed, np.random.default_rng(seed), tracker)
            split[splits_disabled] |= {(a, b) for a, b, *_ in conns if (a, 10) in g.connections}
    assert split[False] == {(-2, 0)}
    assert split[True] == {(-1, 0), (-2, 0)}


def test_add_node_without_connections(make_genome, operands, small_config):
    gc, tracker, rng = operands(num_inputs=1, num_outputs=1)
    g = make_genome(1, [(0, 0.3)], [])
    assert not m.add_node(g, gc, rng, tracker) and g.connections == {}
    surer = small_config(num_inputs=1, num_outputs=1, structural_mutation_surer="true").genome
    assert m.add_node(g, surer, rng, tracker)  # falls back to add connection
    assert list(g.connections) == [(-1, 0)]


def test_add_connection_never_duplicates_or_closes_a_cycle(make_genome, operands):
    gc, tracker, rng = operands(num_inputs=1, num_outputs=1)
    conns = [(-1, 1, 1.0, True, 0), (1, 2, 1.0, True, 1), (2, 0, 1.0, True, 2)]
    g = make_genome(1, [(0, 0), (1, 0), (2, 0)], conns)
    for _ in range(300):
        m.add_connection(g, gc, rng, tracker)
        assert not has_cycle(g.connections)
    assert set(g.connections) == {(-1, 1), (1, 2), (2, 0), (-1, 2), (-1, 0), (1, 0)}


def test_add_connection_refuses_output_to_output(make_genome, operands):
    gc, tracker, rng = operands(num_inputs=1, num_outputs=2, feed_forward=False)
    g = make_genome(1, [(0, 0), (1, 0)], [], num_outputs=2)
    for _ in range(200):
        m.add_connection(g, gc, rng, tracker)
    assert all(not (a >= 0 and b >= 0) for a, b in g.connections)
    assert (-1, 0) in g.connections and (-1, 1) in g.connections


def test_delete_node_removes_its_connections(make_genome, operands):
    gc, tracker, rng = operands(num_inputs=1, num_outputs=1)
    g = make_genome(1, [(0, 0), (5, 0)], [(-1, 5, 1, True, 0), (5, 0, 1, True, 1),
                                          (-1, 0, 1, False, 2)])  # fmt: skip
    assert m.delete_node(g, gc, rng)
    assert set(g.nodes) == {0} and set(g.connections) == {(-1, 0)}
    assert not m.delete_node(g, gc, rng)  # output nodes are never deleted


def test_delete_connection(make_genome, operands):
    gc, tracker, rng = operands(num_inputs=1, num_outputs=1)
    g = make_genome(1, [(0, 0)], [(-1, 0, 1, True, 0)])
    assert m.delete_connection(g, gc, rng) and g.connections == {}
    assert not m.delete_connection(g, gc, rng)


def test_weight_perturbation_and_replacement_rates(make_genome, small_config):
    rng = np.random.default_rng(3)
    perturb = small_config(weight_mutate_rate=1.0, weight_replace_rate=0.0,
                           weight_mutate_power=0.1).genome  # fmt: skip
    g = make_genome(
        1,
        [(0, 0), (1, 0)],
        [(-i, o, 0.0, True, 2 * i + o) for i in (1, 2, 3) for o in (0, 1)],
        num_outputs=2,
    )
    m.mutate_weights(g, perturb, rng)
    w = np.array([c.weight for c in g.connections.values()])
    assert np.all(w != 0.0) and np.all(np.abs(w) < 0.6)
    keep = small_config(weight_mutate_rate=0.0, weight_replace_rate=0.0).genome
    before = [c.weight for c in g.connections.values()]
    m.mutate_weights(g, keep, rng)
    assert [c.weight for c in g.connections.values()] == before
    clamp = small_config(weight_mutate_rate=1.0, weight_mutate_power=100.0, weight_max_value=1.0,
                         weight_min_value=-1.0).genome  # fmt: skip
    m.mutate_weights(g, clamp, rng)
    assert all(abs(c.weight) == 1.0 for c in g.connections.values())


def test_replace_draws_from_the_init_distribution(make_genome, small_config):
    rng = np.random.default_rng(5)
    gc = small_config(bias_mutate_rate=0.0, bias_replace_rate=1.0, bias_init_mean=3.0,
                      bias_init_stdev=0.0).genome  # fmt: skip
    g = make_genome(1, [(0, 0.0), (1, 0.0)], [], num_outputs=2)
    m.mutate_biases(g, gc, rng)
    assert [n.bias for n in g.nodes.values()] == [3.0, 3.0]


def test_activation_and_aggregation_changes(make_genome, small_config):
    rng = np.random.default_rng(0)
    gc = small_config(activation_options=("relu",), activation_default="relu",
                      activation_mutate_rate=1.0, aggregation_options=("max",),
                      aggregation_default="max", aggregation_mutate_rate=1.0).genome  # fmt: skip
    g = make_genome(1, [(0, 0.0), (1, 0.0)], [], num_outputs=2)
    m.mutate_activations(g, gc, rng)
    m.mutate_aggregations(g, gc, rng)
    assert all(n.activation == "relu" and n.aggregation == "max" for n in g.nodes.values())


def test_enable_toggle_rate(make_genome, small_config):
    rng = np.random.default_rng(0)
    gc = small_config(enabled_mutate_rate=1.0).genome
    conns = [(-1, 0, 0.0, True, k) for k in range(1)]
    flips = 0
    for trial in range(2000):
        g = make_genome(trial, [(0, 0)], conns)
        m.mutate_enabled(g, gc, rng)
        flips += not g.connections[(-1, 0)].enabled
    assert 900 < flips < 1100  # the bit is redrawn 50/50


def test_single_structural_mutation_does_at_most_one(small_config):
    gc = small_config(single_structural_mutation=True, node_add_prob=1.0, conn_add_prob=1.0,
                      node_delete_prob=1.0, conn_delete_prob=1.0).genome  # fmt: skip
    tracker = InnovationTracker(100, 10)
    rng = np.random.default_rng(2)
    counts = {"node": 0, "conn": 0}
    for trial in range(400):
        g = Genome.create(trial, gc, rng, tracker)
        n0, c0 = len(g.nodes), len(g.connections)
        m.structural_mutation(g, gc, rng, tracker)
        dn, dc = len(g.nodes) - n0, len(g.connections) - c0
        assert (dn, dc) in {(1, 2), (0, 0), (0, 1), (0, -1)}
        counts["node"] += dn == 1
        counts["conn"] += dc == -1
    assert 70 < counts["node"] < 130 and 70 < counts["conn"] < 130  # ~1/4 each


OPS = st.lists(st.sampled_from(["add_node", "delete_node", "add_conn", "delete_conn", "mutate",
                                "new_gen"]), min_size=1, max_size=120)  # fmt: skip


@settings(max_examples=60, deadline=None)
@given(ops=OPS, seed=st.integers(0, 2**32 - 1), hidden=st.integers(0, 2))
def test_any_mutation_sequence_keeps_the_invariants(ops, seed, hidden, small_config):
    gc = small_config(num_hidden=hidden, initial_connection="partial_direct 0.5",
                      enabled_mutate_rate=0.2).genome  # fmt: skip
    tracker = InnovationTracker(0, gc.num_outputs + gc.num_hidden)
    rng = np.random.default_rng(seed)
    g = Genome.create(1, gc, rng, tracker)
    pair_of_innovation = {c.innovation: c.key for c in g.connections.values()}
    for op in ops:
        if op == "add_node":
            m.add_node(g, gc, rng, tracker)
        elif op == "delete_node":
            m.delete_node(g, gc, rng)
        elif op == "add_conn":
            m.add_connection(g, gc, rng, tracker)
        elif op == "delete_conn":
            m.delete_connection(g, gc, rng)
        elif op == "mutate":
            m.mutate(g, gc, rng, tracker)
        else:
            tracker.start_generation()
        g.validate(gc)  # acyclic, unique innovations, consistent keys, finite values
        for c in g.connections.values():
            assert pair_of_innovation.setdefault(c.innovation, c.key) == c.key


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.slow
def test_ten_thousand_random_mutations_stay_valid(seed, small_config):
    gc = small_config(node_add_prob=0.3, conn_add_prob=0.6, node_delete_prob=0.25,
                      conn_delete_prob=0.5, enabled_mutate_rate=0.05).genome  # fmt: skip
    tracker = InnovationTracker(0, gc.num_outputs)
    rng = np.random.default_rng(seed)
    g = Genome.create(1, gc, rng, tracker)
    for step in range(2500):
        if step % 7 == 0:
            tracker.start_generation()
        m.mutate(g, gc, rng, tracker)
        g.validate(gc)
    assert len(g.nodes) > 2


def test_surer_add_connection_reenables_an_existing_disabled_gene(make_genome, small_config):
    surer = small_config(num_inputs=1, num_outputs=1, structural_mutation_surer="true").genome
    plain = small_config(num_inputs=1, num_outputs=1).genome
    tracker, rng = InnovationTracker(0, 1), np.random.default_rng(1)
    g = make_genome(1, [(0, 0.0)], [(-1, 0, 0.5, False, 0)])
    for _ in range(50):
        m.add_connection(g, plain, rng, tracker)
    assert not g.connections[(-1, 0)].enabled  # without surer: nothing changes
    for _ in range(50):
        m.add_connection(g, surer, rng, tracker)
    assert g.connections[(-1, 0)].enabled and len(g.connections) == 1


def test_independent_structural_mutations_fire_at_their_rates(small_config):
    gc = small_config(node_add_prob=0.2, node_delete_prob=0.0, conn_add_prob=0.0,
                      conn_delete_prob=0.5).genome  # fmt: skip
    tracker = InnovationTracker(100, 10)
    rng = np.random.default_rng(9)
    added = deleted = both = 0
    trials = 3000
    for trial in range(trials):
        g = Genome.create(trial, gc, rng, tracker)  # 6 connections, no hidden node
        m.structural_mutation(g, gc, rng, tracker)
        node_added = len(g.nodes) == 3
        conn_deleted = len(g.connections) == (6 + 2 if node_added else 6) - 1
        added += node_added
        deleted += conn_deleted
        both += node_added and conn_deleted
    assert added / trials == pytest.approx(0.2, abs=0.025)
    assert deleted / trials == pytest.approx(0.5, abs=0.03)
    assert both / trials == pytest.approx(0.1, abs=0.02)  # independent: 0.2 * 0.5


def test_structural_operators_are_probability_operator_pairs_tried_in_order(
    fixed_draws, small_config
):
    gc = small_config(node_add_prob=0.1, node_delete_prob=0.2, conn_add_prob=0.3,
                      conn_delete_prob=0.4).genome  # fmt: skip
    assert m.structural_operators(gc) == [
        (0.1, m.add_node), (0.2, m.delete_node), (0.3, m.add_connection),
        (0.4, m.delete_connection),
    ]  # fmt: skip
    g = Genome.create(1, gc, np.random.default_rng(0), InnovationTracker(0, 2))
    # one draw per operator, in order: only the last (0.35 < 0.4) fires, then it draws its pick
    draws = fixed_draws([0.5, 0.5, 0.5, 0.35, 0.0])
    m.structural_mutation(g, gc, draws, InnovationTracker(10, 2))
    assert draws.values == [] and len(g.connections) == 5 and (-1, 0) not in g.connections
