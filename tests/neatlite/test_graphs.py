import pytest

from neatlite.graphs import (
    GraphCycleError,
    creates_cycle,
    feed_forward_layers,
    find_cycle,
    has_cycle,
    node_depths,
    required_for_output,
)

INPUTS = [-1, -2]
OUTPUTS = [0]


def test_required_for_output_keeps_nodes_on_a_path_to_an_output():
    # -1 -> 5 -> 0, -2 -> 6 (6 leads nowhere), 7 -> 5 (7 has no inputs but feeds 5)
    edges = [(-1, 5), (5, 0), (-2, 6), (7, 5)]
    assert required_for_output(INPUTS, OUTPUTS, edges) == {0, 5, 7}


def test_required_for_output_includes_unconnected_outputs_and_never_inputs():
    assert required_for_output(INPUTS, [0, 1], [(-1, 0)]) == {0, 1}


def test_required_for_output_follows_long_chains_backwards():
    edges = [(-1, 10), (10, 11), (11, 12), (12, 0), (13, 14)]
    assert required_for_output(INPUTS, OUTPUTS, edges) == {0, 10, 11, 12}


def test_creates_cycle_detects_self_loop_and_back_edges():
    edges = [(-1, 5), (5, 6), (6, 0)]
    assert creates_cycle(edges, (5, 5))
    assert creates_cycle(edges, (0, 5))  # 5 -> 6 -> 0 -> 5
    assert creates_cycle(edges, (6, 5))
    assert not creates_cycle(edges, (5, 0))  # a shortcut is fine
    assert not creates_cycle(edges, (-2, 6))
    assert not creates_cycle([], (-1, 0))


def test_creates_cycle_through_a_branching_graph():
    edges = [(1, 2), (1, 3), (3, 4), (4, 5)]
    assert creates_cycle(edges, (5, 1))
    assert not creates_cycle(edges, (2, 5))


def test_feed_forward_layers_are_longest_path_depths():
    # -1 -> 5 -> 6 -> 0 and a shortcut -1 -> 0: node 0 must still wait for 6.
    edges = [(-1, 5), (5, 6), (6, 0), (-1, 0), (-2, 6)]
    assert feed_forward_layers(INPUTS, OUTPUTS, edges) == [[5], [6], [0]]


def test_feed_forward_layers_put_source_free_nodes_first_and_drop_dangling_ones():
    # 7 has no inputs (a bias neuron) and feeds 0; 8 dangles; output 1 is unconnected.
    edges = [(7, 0), (-1, 0), (-2, 8)]
    layers = feed_forward_layers(INPUTS, [0, 1], edges)
    assert layers == [[1, 7], [0]]


def test_feed_forward_layers_every_source_precedes_its_target():
    edges = [(-1, 3), (-2, 4), (3, 4), (4, 5), (3, 5), (5, 0), (4, 1), (-1, 1)]
    layers = feed_forward_layers(INPUTS, [0, 1], edges)
    depth = {node: d for d, layer in enumerate(layers) for node in layer}
    assert sorted(depth) == [0, 1, 3, 4, 5]
    for a, b in edges:
        if a >= 0:
            assert depth[a] < depth[b]


def test_feed_forward_layers_reject_a_cycle_naming_its_nodes():
    edges = [(-1, 5), (5, 6), (6, 5), (6, 0)]
    with pytest.raises(GraphCycleError, match=r"nodes \[5, 6\] form a cycle"):
        feed_forward_layers(INPUTS, OUTPUTS, edges)


def test_a_cycle_among_dangling_nodes_does_not_matter():
    edges = [(-1, 0), (8, 9), (9, 8)]
    assert feed_forward_layers(INPUTS, OUTPUTS, edges) == [[0]]


def test_node_depths_are_longest_paths_and_skip_inputs():
    sources_of = {0: [-1, 6], 6: [5, -2], 5: [-1], 9: [-1]}  # 9 dangles
    assert node_depths([-1, -2], [0], sources_of) == {5: 0, 6: 1, 0: 2}


def test_node_depths_name_the_cycle_only():
    sources_of = {0: [7], 7: [8], 8: [9], 9: [7]}
    with pytest.raises(GraphCycleError, match=r"nodes \[7, 8, 9\] form a cycle"):
        node_depths([-1], [0], sources_of)


def test_find_cycle_names_the_loop_in_path_order_and_has_cycle_agrees():
    assert find_cycle([(-1, 0), (-2, 3), (3, 0)]) is None and not has_cycle([(-1, 0)])
    assert find_cycle([(4, 4)]) == [4]
    loop = find_cycle([(-1, 3), (3, 5), (5, 6), (6, 3), (6, 0)])
    assert loop == [3, 5, 6]
    assert has_cycle({(0, 7): None, (7, 8): None, (8, 0): None})  # a genome's dict: its keys
    assert find_cycle([]) is None
