import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from neatlite.activations import ACTIVATIONS
from neatlite.aggregations import AGGREGATIONS
from neatlite.config import Config, GenomeSection
from neatlite.genes import HIDDEN, OUTPUT, ConnectionGene, NodeGene
from neatlite.genome import Genome
from neatlite.innovation import InnovationTracker
from neatlite.mutation import mutate
from neatlite.nn import BatchNetwork, FeedForwardNetwork, NetworkInputError
from tests.neatlite.phenotype_helpers import HandGenome

finite = st.floats(-2.0, 2.0, allow_nan=False)


@st.composite
def random_genome(draw, num_inputs, num_outputs, key):
    """A random acyclic genome: hidden and output nodes in a random topological order, edges
    only forward in that order, some disabled, some hidden nodes dangling or source-free."""
    num_hidden = draw(st.integers(0, 6))
    hidden = [num_outputs + i for i in range(num_hidden)]
    order = draw(st.permutations(hidden + list(range(num_outputs))))
    genome = HandGenome(key=key)
    for node in order:
        genome.nodes[node] = NodeGene(
            node,
            OUTPUT if node < num_outputs else HIDDEN,
            bias=draw(finite),
            response=draw(st.sampled_from([1.0, 1.0, draw(finite)])),
            activation=draw(st.sampled_from(sorted(ACTIVATIONS))),
            aggregation=draw(st.sampled_from(["sum", "sum", *sorted(AGGREGATIONS)])),
        )
    sources = [-i - 1 for i in range(num_inputs)]
    for position, target in enumerate(order):
        candidates = sources + list(order[:position])
        chosen = draw(st.lists(st.sampled_from(candidates), unique=True, max_size=5))
        for source in chosen:
            genome.connections[source, target] = ConnectionGene(
                (source, target), draw(finite), draw(st.booleans() | st.just(True)), 0
            )
    return genome


@st.composite
def population_and_inputs(draw):
    num_inputs = draw(st.integers(1, 5))
    num_outputs = draw(st.integers(1, 4))
    size = draw(st.integers(1, 6))
    genomes = [draw(random_genome(num_inputs, num_outputs, key)) for key in range(size)]
    rows = st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=num_inputs, max_size=num_inputs)
    inputs = np.array(draw(st.lists(rows, min_size=size, max_size=size)))
    return (num_inputs, num_outputs), genomes, inputs


def one_by_one(genomes, config, inputs):
    """The oracle: one FeedForwardNetwork per genome, each on its own row."""
    rows = [
        FeedForwardNetwork.create(g, config).activate(row)
        for g, row in zip(genomes, inputs, strict=True)
    ]
    return np.array(rows).reshape(len(genomes), len(config.genome_config.output_keys))


# 60 examples: each draws up to six random genomes node by node (about 30 ms of Hypothesis's
# drawing an example), some 200 genomes in all, enough for every activation, aggregation and
# odd structure (dangling, source-free, disabled) to occur many times
@settings(max_examples=60, deadline=None)
@given(case=population_and_inputs())
@pytest.mark.slow
def test_batch_equals_one_network_per_genome(case, make_hand_config):
    shape, genomes, inputs = case
    config = make_hand_config(*shape)
    batch = BatchNetwork.create(genomes, config)
    got = batch.activate(inputs)
    assert got.shape == (len(genomes), len(config.genome_config.output_keys))
    np.testing.assert_allclose(got, one_by_one(genomes, config, inputs), rtol=1e-9, atol=1e-9)
    # the packed state is reused between calls: a second call must not see the first
    again = batch.activate(inputs[::-1])
    expected = one_by_one(genomes, config, inputs[::-1])
    np.testing.assert_allclose(again, expected, rtol=1e-9, atol=1e-9)


def test_hand_computed_population_of_two(make_hand_config, make_hand_genome):
    config = make_hand_config(2, 1)
    a = make_hand_genome(1, links=[(-1, 0, 2.0), (-2, 0, 1.0)], activation="identity")
    b = make_hand_genome(1, hidden=[3], links=[(-2, 3, 1.0), (3, 0, -1.0)], activation="relu")
    b.nodes[0].bias = 5.0
    out = BatchNetwork.create([a, b], config).activate([[1.0, 2.0], [1.0, 2.0]])
    # a: 2 * 1 + 2 = 4;  b: relu(5 - relu(2)) = 3
    np.testing.assert_array_equal(out, [[4.0], [3.0]])


def test_one_input_row_is_broadcast_to_every_genome(make_hand_config, make_hand_genome):
    config = make_hand_config(2, 1)
    genomes = [
        make_hand_genome(1, links=[(-1, 0, w)], activation="identity", key=k)
        for k, w in enumerate([1.0, -2.0, 0.5])
    ]
    out = BatchNetwork.create(genomes, config).activate([3.0, 9.0])
    np.testing.assert_array_equal(out, [[3.0], [-6.0], [1.5]])


def test_accepts_id_genome_pairs_and_keeps_their_order(make_hand_config, make_hand_genome):
    config = make_hand_config(1, 1)
    pairs = [
        (k, make_hand_genome(1, links=[(-1, 0, float(k))], activation="identity")) for k in (7, 3)
    ]
    out = BatchNetwork.create(pairs, config).activate([[1.0], [1.0]])
    np.testing.assert_array_equal(out, [[7.0], [3.0]])


def test_mixed_depths_and_activations_in_one_population(make_hand_config, make_hand_genome):
    config = make_hand_config(1, 2)
    deep = make_hand_genome(2, hidden=[2, 3], links=[(-1, 2, 1.0), (2, 3, 1.0), (3, 0, 1.0)])
    deep.nodes[3].activation = "sin"
    shallow = make_hand_genome(2, links=[(-1, 1, 1.0)], activation="gauss")
    batch = BatchNetwork.create([deep, shallow], config)
    assert batch.num_layers == 3
    x = np.array([[0.3], [0.2]])
    expected = one_by_one([deep, shallow], config, x)
    np.testing.assert_allclose(batch.activate(x), expected, rtol=0, atol=1e-12)


def test_empty_population_gives_an_empty_result(make_hand_config):
    out = BatchNetwork.create([], make_hand_config(3, 2)).activate(np.zeros((0, 3)))
    assert out.shape == (0, 2)


def test_wrong_shape_is_a_clear_error(make_hand_config, make_hand_genome):
    batch = BatchNetwork.create([make_hand_genome(1), make_hand_genome(1)], make_hand_config(2, 1))
    with pytest.raises(NetworkInputError, match=r"shape \(2, 2\).*got \(3, 2\)"):
        batch.activate(np.zeros((3, 2)))


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_inputs_are_a_clear_error(bad, make_hand_config, make_hand_genome):
    batch = BatchNetwork.create([make_hand_genome(1), make_hand_genome(1)], make_hand_config(2, 1))
    with pytest.raises(NetworkInputError, match="input 0 of genome row 1 is"):
        batch.activate([[0.0, 0.0], [bad, 0.0]])


# --- the same property on genomes evolved by neatlite's own mutation operators -----------------

MIXED = GenomeSection(
    num_inputs=4,
    num_outputs=3,
    initial_connection="partial_direct 0.6",
    activation_default="random",
    activation_options=("tanh", "sigmoid", "relu", "identity", "clamped", "sin", "gauss", "abs"),
    activation_mutate_rate=0.3,
    aggregation_default="sum",
    aggregation_options=("sum", "product", "max", "min", "mean"),
    aggregation_mutate_rate=0.2,
    response_mutate_rate=0.3,
    response_mutate_power=0.5,
    enabled_mutate_rate=0.2,
    node_add_prob=0.5,
    node_delete_prob=0.1,
    conn_add_prob=0.6,
    conn_delete_prob=0.2,
)
MIXED_CONFIG = Config(genome=MIXED)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), rounds=st.integers(0, 25))
@pytest.mark.slow
def test_batch_equals_one_network_per_genome_on_mutated_genomes(seed, rounds):
    rng = np.random.default_rng(seed)
    tracker = InnovationTracker(0, MIXED.num_outputs)
    genomes = [Genome.create(key, MIXED, rng, tracker) for key in range(8)]
    for _ in range(rounds):
        tracker.start_generation()
        for genome in genomes:
            mutate(genome, MIXED, rng, tracker)
    inputs = rng.uniform(-2.0, 2.0, size=(len(genomes), MIXED.num_inputs))
    got = BatchNetwork.create(genomes, MIXED_CONFIG).activate(inputs)
    expected = one_by_one(genomes, MIXED_CONFIG, inputs)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)
    assert np.isfinite(got).all()


def test_ragged_or_non_numeric_inputs_are_a_clear_error(make_hand_config, make_hand_genome):
    batch = BatchNetwork.create([make_hand_genome(1), make_hand_genome(1)], make_hand_config(2, 1))
    with pytest.raises(NetworkInputError, match="array of numbers"):
        batch.activate([[0.0, 1.0], [0.0]])
    with pytest.raises(NetworkInputError, match="array of numbers"):
        batch.activate([["x", 1.0], [0.0, 1.0]])
