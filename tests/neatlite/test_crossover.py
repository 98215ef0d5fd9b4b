"""Crossover on hand-built parents whose child is worked out by hand."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from neatlite import mutation as m
from neatlite.crossover import crossover, inherit_connection
from neatlite.genome import Genome
from neatlite.innovation import InnovationTracker

# One draw per decision, in the order they are made: for each gene of the fitter parent a
# pick if it matches (< 0.5: the fitter parent's), then a disable draw if it is disabled in
# either parent (< 0.75: stays disabled); then a pick per matching node.
DRAWS = [
    0.2,  # innovation 1: matching, enabled in both
    0.7, 0.5,  # 2: matching, disabled in parent 1
    0.6,  # 3
    0.4,  # 4
    0.1, 0.8,  # 5: matching, disabled in parent 2
    # 8: disjoint and enabled: no decision, no draw
    0.9, 0.2,  # nodes 0 and 4 (both match)
]  # fmt: skip


def _summary(g):
    conns = {k: (round(c.weight, 12), c.enabled, c.innovation) for k, c in g.connections.items()}
    return conns, {k: n.bias for k, n in g.nodes.items()}


def test_child_worked_out_by_hand(fig4_parents, fixed_draws, small_config):
    p1, p2 = fig4_parents
    draws = fixed_draws(DRAWS)
    child = crossover(p1, p2, 99, draws)
    assert draws.values == []  # exactly one draw per decision
    conns, biases = _summary(child)
    assert conns == {
        (-1, 0): (0.1, True, 1),  # pick 0.2 -> parent 1
        (-2, 0): (1.2, False, 2),  # pick 0.7 -> parent 2; disabled in p1, 0.5 < 0.75: stays off
        (-3, 0): (1.3, True, 3),  # parent 2, enabled in both
        (-2, 4): (0.4, True, 4),  # parent 1
        (4, 0): (0.5, True, 5),  # parent 1; disabled in p2 but 0.8 >= 0.75: re-enabled
        (-1, 4): (0.8, True, 8),  # disjoint: from the fitter parent only
    }
    assert biases == {0: 1.0, 4: 0.4}  # node 0 from parent 2 (0.9), node 4 from parent 1
    assert child.key == 99 and child.fitness is None
    child.validate(small_config(num_outputs=1).genome)


def test_fitter_parent_found_whatever_the_argument_order(fig4_parents, fixed_draws):
    p1, p2 = fig4_parents
    a = crossover(p1, p2, 5, fixed_draws(DRAWS))
    b = crossover(p2, p1, 5, fixed_draws(DRAWS))
    assert _summary(a) == _summary(b)


def test_both_parents_genes_when_fitness_equal_and_asked(fig4_parents):
    p1, p2 = fig4_parents
    p2.fitness = p1.fitness
    child = crossover(p1, p2, 5, np.random.default_rng(0), both_if_equal=True)
    innovations = sorted(c.innovation for c in child.connections.values())
    assert innovations == [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    assert 5 in child.nodes
    plain = crossover(p1, p2, 5, np.random.default_rng(0))
    assert sorted(c.innovation for c in plain.connections.values()) == [1, 2, 3, 4, 5, 8]


def test_disabled_gene_stays_disabled_three_times_in_four(fig4_parents):
    p1, p2 = fig4_parents
    p2.connections[(-2, 0)].enabled = False
    rng = np.random.default_rng(11)
    off = sum(not crossover(p1, p2, 1, rng).connections[(-2, 0)].enabled for _ in range(4000))
    assert off / 4000 == pytest.approx(0.75, abs=0.025)  # not neat-python's 87.5 %


def test_child_genes_are_copies(fig4_parents):
    p1, p2 = fig4_parents
    child = crossover(p1, p2, 3, np.random.default_rng(0))
    child.connections[(-1, 0)].weight = 42.0
    child.nodes[0].bias = 42.0
    assert p1.connections[(-1, 0)].weight == 0.1 and p2.connections[(-1, 0)].weight == 1.1
    assert p1.nodes[0].bias == 0.0 and p2.nodes[0].bias == 1.0


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), steps=st.integers(1, 40), equal=st.booleans())
def test_children_of_mutated_relatives_are_valid(seed, steps, equal, small_config):
    gc = small_config(num_hidden=1, initial_connection="partial_direct 0.7").genome
    tracker = InnovationTracker(0, 3)
    rng = np.random.default_rng(seed)
    a = Genome.create(1, gc, rng, tracker)
    b = a.copy(2)
    for _ in range(steps):
        tracker.start_generation()
        m.mutate(a, gc, rng, tracker)
        m.mutate(b, gc, rng, tracker)
    a.fitness, b.fitness = 1.0, 1.0 if equal else 0.5
    for both in (False, True):
        child = crossover(a, b, 3, rng, both_if_equal=both)
        child.validate(gc)


def test_one_draw_per_decision_and_none_for_genes_without_a_choice(
    fig4_parents, fixed_draws, make_genome
):
    p1, p2 = fig4_parents
    draws = fixed_draws([0.3, 0.6])
    lone = crossover(p1, make_genome(3, [(0, 9.0)], [], fitness=0.0), 4, draws)
    # no gene matches: only innovation 2 (disabled) needs a draw, 0.3 < 0.75 keeps it off;
    # then node 0 matches (0.6: the other parent's), node 4 does not
    assert draws.values == []
    assert [c.enabled for c in lone.connections.values()] == [True, False, True, True, True, True]
    assert (lone.nodes[0].bias, lone.nodes[4].bias) == (9.0, 0.4)
    assert inherit_connection(p1.connections[(-1, 0)], None, fixed_draws([])).weight == 0.1
