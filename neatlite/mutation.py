"""Mutations: each operator its own small function, and ``mutate`` applying them in order.

Structural operators (``add_node``, ``delete_node``, ``add_connection``,
``delete_connection``) change the topology; attribute operators perturb or replace weights,
biases and responses, redraw activation/aggregation functions, and toggle enable bits. Each
returns whether it changed the genome. Random choices use ``rng.random()`` scaled to an index
(cheaper than ``rng.integers`` per call, and just as reproducible).

Implements: Stanley & Miikkulainen (2002), sec. 3.1, Fig. 3 (add connection, add node) and
sec. 4.1 (weight mutation); neat-python's delete mutations, ``single_structural_mutation`` and
``structural_mutation_surer`` semantics.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

from neatlite.attributes import (
    attribute_params,
    new_connection_gene,
    perturb_or_replace,
    split_node_gene,
)
from neatlite.config import GenomeSection
from neatlite.genes import ConnectionGene
from neatlite.genome import Genome
from neatlite.graphs import creates_cycle
from neatlite.innovation import InnovationTracker
from neatlite.rng import Random

T = TypeVar("T")


def _pick(rng: Random, items: Sequence[T]) -> T:
    return items[int(rng.random() * len(items))]


def add_node(genome: Genome, gc: GenomeSection, rng: Random, tracker: InnovationTracker) -> bool:
    """Split a random enabled connection ``a -> b`` into ``a -> new -> b``.

    The old connection is disabled; ``a -> new`` gets weight 1 and ``new -> b`` the old
    weight, so the network starts out close to what it computed before. The new node id and
    both innovation numbers come from the tracker (shared by every genome that splits the same
    connection in this generation). With structural_mutation_surer, a genome with no
    connection to split gets an add-connection instead.

    Only enabled connections are split by default: splitting a disabled one adds a node on a
    path that carries no signal. ``node_add_splits_disabled = True`` (a neatlite extension key
    in ``[DefaultGenome]``; neat-python ignores unknown keys there, so such a file still
    loads) lets any connection gene be split, as neat-python does and as the paper's "an
    existing connection" allows.

    Implements: Stanley & Miikkulainen (2002), sec. 3.1, Fig. 3 (bottom).
    """
    candidates = list(genome.connections.values())
    if not gc.node_add_splits_disabled:
        candidates = [c for c in candidates if c.enabled]
    if not candidates:
        return add_connection(genome, gc, rng, tracker) if gc.surer else False
    old = _pick(rng, candidates)
    a, b = old.key
    node_id, innov_in, innov_out = tracker.split_innovation(a, b)
    if node_id in genome.nodes:  # the same split twice in one generation: nothing new
        return False
    old.enabled = False
    genome.nodes[node_id] = split_node_gene(node_id, gc, rng)
    genome.connections[(a, node_id)] = ConnectionGene((a, node_id), 1.0, True, innov_in)
    genome.connections[(node_id, b)] = ConnectionGene((node_id, b), old.weight, True, innov_out)
    return True


def delete_node(
    genome: Genome,
    gc: GenomeSection,
    rng: Random,
    tracker: InnovationTracker | None = None,
) -> bool:
    """Remove a random hidden node together with every connection touching it.

    ``tracker`` is not used (a deletion makes no new structure); it is accepted so that every
    structural operator takes the same arguments.

    Implements: neat-python's node deletion mutation (node_delete_prob).
    """
    hidden = [k for k in genome.nodes if k >= gc.num_outputs]
    if not hidden:
        return False
    victim = _pick(rng, hidden)
    for pair in [p for p in genome.connections if victim in p]:
        del genome.connections[pair]
    del genome.nodes[victim]
    return True


def add_connection(
    genome: Genome, gc: GenomeSection, rng: Random, tracker: InnovationTracker
) -> bool:
    """Try one random new connection ``in -> out`` (no duplicate; no cycle if feed_forward).

    ``out`` is a random output or hidden node, ``in`` a random input, hidden or output node.
    Output-to-output links are refused. If the pair exists already, nothing happens, unless
    structural_mutation_surer is on, in which case a disabled one is re-enabled.

    Implements: Stanley & Miikkulainen (2002), sec. 3.1, Fig. 3 (top).
    """
    node_keys = list(genome.nodes)
    out_node = _pick(rng, node_keys)
    in_choices = gc.input_keys + node_keys
    in_node = _pick(rng, in_choices)
    pair = (in_node, out_node)
    existing = genome.connections.get(pair)
    if existing is not None:
        if gc.surer and not existing.enabled:
            existing.enabled = True
            return True
        return False
    if in_node in genome.nodes and in_node < gc.num_outputs and out_node < gc.num_outputs:
        return False
    if gc.feed_forward and creates_cycle(genome.connections, pair):
        return False
    innovation = tracker.connection_innovation(in_node, out_node)
    genome.connections[pair] = new_connection_gene(pair, innovation, gc, rng)
    return True


def delete_connection(
    genome: Genome,
    gc: GenomeSection,
    rng: Random,
    tracker: InnovationTracker | None = None,
) -> bool:
    """Remove a random connection gene (enabled or not); ``tracker`` as for ``delete_node``.

    Implements: neat-python's connection deletion mutation (conn_delete_prob).
    """
    if not genome.connections:
        return False
    del genome.connections[_pick(rng, list(genome.connections))]
    return True


StructuralOperator = Callable[[Genome, GenomeSection, Random, InnovationTracker], bool]


def structural_operators(gc: GenomeSection) -> list[tuple[float, StructuralOperator]]:
    """The structural mutations as ``(probability, operator)`` pairs, in the order tried."""
    return [
        (gc.node_add_prob, add_node),
        (gc.node_delete_prob, delete_node),
        (gc.conn_add_prob, add_connection),
        (gc.conn_delete_prob, delete_connection),
    ]


def structural_mutation(
    genome: Genome, gc: GenomeSection, rng: Random, tracker: InnovationTracker
) -> None:
    """Apply the structural operators with their probabilities.

    Independently (the default), each operator of ``structural_operators`` fires with its
    probability, in that order, one draw each. With single_structural_mutation, at most one
    does: one draw, scaled by ``max(1, sum of the probabilities)``, picks an operator or none.

    Implements: Stanley & Miikkulainen (2002), sec. 3.1 (structural mutations), with neat-python's
    single_structural_mutation semantics.
    """
    operators = structural_operators(gc)
    if gc.single_structural_mutation:
        r = rng.random() * max(1.0, sum(p for p, _ in operators))
        for p, operator in operators:
            if r < p:
                operator(genome, gc, rng, tracker)
                return
            r -= p
        return
    for p, operator in operators:
        if rng.random() < p:
            operator(genome, gc, rng, tracker)


def _is_active(gc: GenomeSection, name: str) -> bool:
    p = attribute_params(gc, name)
    return p.mutate_rate + p.replace_rate > 0.0


def mutate_weights(genome: Genome, gc: GenomeSection, rng: Random) -> None:
    """Perturb (weight_mutate_rate) or replace (weight_replace_rate) each connection weight.

    Implements: Stanley & Miikkulainen (2002), sec. 4.1 (weights perturbed or replaced).
    """
    if not genome.connections or not _is_active(gc, "weight"):
        return
    conns = list(genome.connections.values())
    new = perturb_or_replace([c.weight for c in conns], gc, "weight", rng)
    for conn, weight in zip(conns, new, strict=True):
        conn.weight = weight


def mutate_biases(genome: Genome, gc: GenomeSection, rng: Random) -> None:
    """Perturb (bias_mutate_rate) or replace (bias_replace_rate) each node bias.

    Implements: node bias mutation, as for weights (sec. 4.1), with the bias_* keys.
    """
    if not genome.nodes or not _is_active(gc, "bias"):
        return
    nodes = list(genome.nodes.values())
    new = perturb_or_replace([n.bias for n in nodes], gc, "bias", rng)
    for node, bias in zip(nodes, new, strict=True):
        node.bias = bias


def mutate_responses(genome: Genome, gc: GenomeSection, rng: Random) -> None:
    """Perturb (response_mutate_rate) or replace (response_replace_rate) each node response.

    Implements: node response mutation with the response_* keys.
    """
    if not genome.nodes or not _is_active(gc, "response"):
        return
    nodes = list(genome.nodes.values())
    new = perturb_or_replace([n.response for n in nodes], gc, "response", rng)
    for node, response in zip(nodes, new, strict=True):
        node.response = response


def mutate_activations(genome: Genome, gc: GenomeSection, rng: Random) -> None:
    """With activation_mutate_rate per node, draw its activation anew from activation_options.

    Implements: neat-python's activation_mutate_rate (the study's Table II: 0.02).
    """
    if gc.activation_mutate_rate <= 0.0 or not genome.nodes:
        return
    for node, r in zip(genome.nodes.values(), rng.random(len(genome.nodes)).tolist(), strict=True):
        if r < gc.activation_mutate_rate:
            node.activation = _pick(rng, gc.activation_options)


def mutate_aggregations(genome: Genome, gc: GenomeSection, rng: Random) -> None:
    """With aggregation_mutate_rate per node, draw its aggregation anew from the options.

    Implements: neat-python's aggregation_mutate_rate.
    """
    if gc.aggregation_mutate_rate <= 0.0 or not genome.nodes:
        return
    for node, r in zip(genome.nodes.values(), rng.random(len(genome.nodes)).tolist(), strict=True):
        if r < gc.aggregation_mutate_rate:
            node.aggregation = _pick(rng, gc.aggregation_options)


def mutate_enabled(genome: Genome, gc: GenomeSection, rng: Random) -> None:
    """Redraw a connection's enable bit (50/50) with probability enabled_mutate_rate.

    The rate grows by enabled_rate_to_true_add for disabled genes and by
    enabled_rate_to_false_add for enabled ones (the meaning of these neat-python keys).
    Re-enabling is always safe: acyclicity is kept over disabled connections too.

    Implements: neat-python's enabled_mutate_rate and enabled_rate_to_*_add keys.
    """
    base = gc.enabled_mutate_rate
    if base + gc.enabled_rate_to_true_add + gc.enabled_rate_to_false_add <= 0.0:
        return
    conns = list(genome.connections.values())
    if not conns:
        return
    for conn, r in zip(conns, rng.random(len(conns)).tolist(), strict=True):
        rate = base + (
            gc.enabled_rate_to_false_add if conn.enabled else gc.enabled_rate_to_true_add
        )
        if r < rate:
            conn.enabled = bool(rng.random() < 0.5)


def mutate(genome: Genome, gc: GenomeSection, rng: Random, tracker: InnovationTracker) -> None:
    """One generation's mutation of a child: structure first, then every gene's attributes.

    Implements: Stanley & Miikkulainen (2002), sec. 3.1 and 4.1 (mutation of an offspring).
    """
    structural_mutation(genome, gc, rng, tracker)
    mutate_weights(genome, gc, rng)
    mutate_enabled(genome, gc, rng)
    mutate_biases(genome, gc, rng)
    mutate_responses(genome, gc, rng)
    mutate_activations(genome, gc, rng)
    mutate_aggregations(genome, gc, rng)
