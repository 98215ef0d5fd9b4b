"""Compatibility distance on hand-built genomes, worked out by hand."""

import pytest

from neatlite.distance import compatibility_distance, neat_python_distance, paper_distance


def test_paper_eq1_by_hand(fig4_parents):
    p1, p2 = fig4_parents
    # matching 1-5 (|dw| = 1 each, W = 1.0); p1's 8 and p2's 6, 7 are disjoint (D = 3);
    # p2's 9, 10 lie beyond p1's highest innovation 8: excess (E = 2). 9 genes < 20: N = 1.
    assert paper_distance(p1, p2, 1.0, 1.0, 0.4) == pytest.approx(2 + 3 + 0.4)
    assert paper_distance(p1, p2, 2.0, 0.5, 1.0) == pytest.approx(4 + 1.5 + 1.0)
    # normalised by the larger genome (9 genes) when N = 1 is switched off:
    assert paper_distance(p1, p2, 1.0, 1.0, 0.4, small_genome_size=0) == pytest.approx(5 / 9 + 0.4)
    assert paper_distance(p2, p1, 1.0, 1.0, 0.4) == pytest.approx(5.4)  # symmetric


def test_neat_python_variant_by_hand(fig4_parents):
    p1, p2 = fig4_parents
    # nodes: 0 and 4 match, |dbias| = 1 + 1 = 2; node 5 unmatched; 3 nodes at most.
    # conns by key: 5 match, |dw| = 5 and two enable bits differ: 7; 1 + 4 unmatched; 9 at most.
    cd, cw = 1.0, 0.5
    expected = (cw * 2 + cd * 1) / 3 + (cw * 7 + cd * 5) / 9
    assert neat_python_distance(p1, p2, cd, cw) == pytest.approx(expected)
    assert neat_python_distance(p2, p1, cd, cw) == pytest.approx(expected)


def test_activation_and_aggregation_differences_count_in_neat_python_variant(make_genome):
    a = make_genome(1, [(0, 0.0)], [])
    b = make_genome(2, [(0, 0.0)], [])
    b.nodes[0].activation, b.nodes[0].aggregation = "tanh", "max"
    assert neat_python_distance(a, b, 1.0, 0.5) == pytest.approx(0.5 * 2 / 1)


def test_identical_genomes_are_at_distance_zero(fig4_parents, make_genome):
    p1, _ = fig4_parents
    assert paper_distance(p1, p1.copy(), 1, 1, 0.4) == 0.0
    assert neat_python_distance(p1, p1.copy(), 1, 0.5) == 0.0
    empty = make_genome(3, [(0, 0.0)], [])
    assert paper_distance(empty, empty, 1, 1, 1) == 0.0


def test_the_config_rule_picks_the_formula(fig4_parents, small_config):
    p1, p2 = fig4_parents
    neat_python = small_config(num_outputs=1).genome
    paper = small_config(num_outputs=1, compatibility_excess_coefficient=1.0,
                         compatibility_weight_coefficient=0.4).genome  # fmt: skip
    assert compatibility_distance(p1, p2, neat_python) == pytest.approx(
        neat_python_distance(p1, p2, 1.0, 0.5)
    )
    assert compatibility_distance(p1, p2, paper) == pytest.approx(5.4)


def test_neat_python_variant_matches_neat_python_itself(fig4_parents, small_config):
    neat = pytest.importorskip("neat")
    from neat.genome import DefaultGenome

    p1, p2 = fig4_parents
    ours = small_config(num_outputs=1, num_inputs=3).genome
    params = {k: " ".join(v) if isinstance(v, tuple) else str(v)
              for k, v in ours.__dict__.items() if v is not None}  # fmt: skip
    params["node_gene_type"] = neat.genes.DefaultNodeGene
    params["connection_gene_type"] = neat.genes.DefaultConnectionGene
    config = neat.genome.DefaultGenomeConfig(params)
    theirs = []
    for ours_genome in (p1, p2):
        g = DefaultGenome(ours_genome.key)
        for k, n in ours_genome.nodes.items():
            node = neat.genes.DefaultNodeGene(k)
            node.bias, node.response = n.bias, n.response
            node.activation, node.aggregation = n.activation, n.aggregation
            node.time_constant = 1.0
            g.nodes[k] = node
        for key, c in ours_genome.connections.items():
            conn = neat.genes.DefaultConnectionGene(key, innovation=c.innovation)
            conn.weight, conn.enabled = c.weight, c.enabled
            g.connections[key] = conn
        theirs.append(g)
    assert theirs[0].distance(theirs[1], config) == pytest.approx(
        neat_python_distance(p1, p2, 1.0, 0.5)
    )
