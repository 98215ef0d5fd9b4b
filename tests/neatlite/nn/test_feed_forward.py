import math

import pytest

from neatlite.graphs import GraphCycleError
from neatlite.nn import FeedForwardNetwork, NetworkInputError, NetworkStructureError


@pytest.fixture
def net(make_hand_config):
    """``net(genome, config=None)``: the genome's FeedForwardNetwork, by default for 2 inputs
    and 1 output."""

    def create(genome, config=None):
        if config is None:
            config = make_hand_config(2, 1)
        return FeedForwardNetwork.create(genome, config)

    return create


def test_single_node_is_bias_plus_response_times_weighted_sum(make_hand_genome, net):
    genome = make_hand_genome(1, links=[(-1, 0, 0.5), (-2, 0, -2.0)], activation="identity")
    genome.nodes[0].bias = 0.25
    genome.nodes[0].response = 3.0
    # 0.25 + 3 * (0.5 * 2 - 2 * 1.5) = 0.25 + 3 * (-2) = -5.75
    assert net(genome).activate([2.0, 1.5]) == [pytest.approx(-5.75, abs=1e-12)]


def test_hidden_chain_uses_the_steepened_neat_python_tanh(make_hand_genome, net):
    genome = make_hand_genome(1, hidden=[5], links=[(-1, 5, 1.0), (5, 0, 2.0)], activation="tanh")
    genome.nodes[5].bias = 0.1
    hidden = math.tanh(2.5 * (0.1 + 0.3))
    expected = math.tanh(2.5 * (2.0 * hidden))
    assert net(genome).activate([0.3, 9.0]) == [pytest.approx(expected, abs=1e-12)]


def test_disabled_connections_are_not_expressed(make_hand_genome, net):
    genome = make_hand_genome(1, links=[(-1, 0, 1.0), (-2, 0, 100.0, False)], activation="identity")
    assert net(genome).activate([0.5, 7.0]) == [pytest.approx(0.5)]


def test_dangling_hidden_nodes_are_skipped_even_if_broken(make_hand_genome, net):
    genome = make_hand_genome(
        1, hidden=[5], links=[(-1, 0, 1.0), (-2, 5, 1.0)], activation="identity"
    )
    genome.nodes[5].activation = "no-such-function"  # never evaluated: no path to an output
    network = net(genome)
    assert [node.key for node in network.plan.nodes] == [0]
    assert network.activate([0.5, 7.0]) == [pytest.approx(0.5)]


def test_unconnected_output_and_source_free_hidden_node_output_activation_of_bias(
    make_hand_config, make_hand_genome, net
):
    config = make_hand_config(2, 2)
    genome = make_hand_genome(2, hidden=[7], links=[(7, 0, 2.0)], activation="sigmoid")
    genome.nodes[7].bias = 0.4
    genome.nodes[1].bias = -0.2
    hidden = 1.0 / (1.0 + math.exp(-5.0 * 0.4))
    out0 = 1.0 / (1.0 + math.exp(-5.0 * 2.0 * hidden))
    out1 = 1.0 / (1.0 + math.exp(-5.0 * -0.2))
    assert net(genome, config).activate([3.0, 4.0]) == pytest.approx([out0, out1], abs=1e-12)


@pytest.mark.parametrize(
    ("aggregation", "expected"),
    [("product", 2.0 * -3.0), ("max", 2.0), ("min", -3.0), ("mean", -0.5), ("maxabs", -3.0)],
)
def test_aggregations_combine_the_weighted_inputs(aggregation, expected, make_hand_genome, net):
    # weighted inputs: 1 * 2 = 2 and -1 * 3 = -3
    genome = make_hand_genome(
        1, links=[(-1, 0, 1.0), (-2, 0, -1.0)], activation="identity", aggregation=aggregation
    )
    assert net(genome).activate([2.0, 3.0]) == [pytest.approx(expected)]


def test_evaluation_waits_for_the_deepest_source(make_hand_genome, net):
    # 0 reads -1 directly and through 5 -> 6; identity everywhere: 0 = x + 2 * (3 * x)
    links = [(-1, 0, 1.0), (-1, 5, 3.0), (5, 6, 1.0), (6, 0, 2.0)]
    genome = make_hand_genome(1, hidden=[5, 6], links=links, activation="identity")
    assert net(genome).activate([1.5, 0.0]) == [pytest.approx(1.5 + 2.0 * 4.5)]


def test_activate_returns_plain_floats_and_the_network_is_decoded_once(make_hand_genome, net):
    genome = make_hand_genome(1, links=[(-1, 0, 1.0)], activation="identity")
    network = net(genome)
    genome.connections[-1, 0].weight = 50.0  # changing the genome later changes nothing
    out = network.activate([2.0, 0.0])
    assert out == [2.0] and type(out[0]) is float


def test_wrong_number_of_inputs_is_a_clear_error(make_hand_genome, net):
    network = net(make_hand_genome(1, links=[(-1, 0, 1.0)]))
    with pytest.raises(NetworkInputError, match="expected 2 inputs.*got 3"):
        network.activate([1.0, 2.0, 3.0])


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_inputs_are_a_clear_error(bad, make_hand_genome, net):
    network = net(make_hand_genome(1, links=[(-1, 0, 1.0)]))
    with pytest.raises(NetworkInputError, match=r"input 1 \(node -2\) is"):
        network.activate([1.0, bad])


def test_a_cycle_cannot_be_built_feed_forward(make_hand_genome, net):
    genome = make_hand_genome(
        1, hidden=[5, 6], links=[(-1, 5, 1.0), (5, 6, 1.0), (6, 5, 1.0)] + [(6, 0, 1.0)]
    )
    with pytest.raises(GraphCycleError):
        net(genome)


def test_a_connected_node_without_gene_is_named(make_hand_genome, net):
    genome = make_hand_genome(1, links=[(9, 0, 1.0)])
    with pytest.raises(NetworkStructureError, match="node 9 .* has no node gene"):
        net(genome)


def test_a_non_finite_weight_is_named(make_hand_genome, net):
    genome = make_hand_genome(1, links=[(-1, 0, math.nan)])
    with pytest.raises(NetworkStructureError, match=r"connection \(-1, 0\) weight is nan"):
        net(genome)


def test_errors_are_value_errors():
    assert issubclass(NetworkInputError, ValueError)
    assert issubclass(NetworkStructureError, ValueError)
    assert issubclass(GraphCycleError, ValueError)


@pytest.mark.parametrize("bad", [["a", 1.0], [None, 1.0], 3.0])
def test_inputs_that_are_not_numbers_are_a_clear_error(bad, make_hand_genome, net):
    network = net(make_hand_genome(1, links=[(-1, 0, 1.0)]))
    with pytest.raises(NetworkInputError, match="inputs"):
        network.activate(bad)
