"""Decoding a genome (genotype) into the evaluation plan of its network (phenotype).

Both network classes (:class:`~neatlite.nn.feed_forward.FeedForwardNetwork` for one genome,
:class:`~neatlite.nn.batch.BatchNetwork` for a population) start from the same plan, built
here once per genome: the expressed nodes in topological order, each with its incoming
weighted links. Sharing the plan is what makes the two evaluators agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from neatlite.activations import ACTIVATIONS
from neatlite.aggregations import AGGREGATIONS
from neatlite.graphs import node_depths


class NetworkStructureError(ValueError):
    """A genome cannot be turned into a network (missing node gene, unknown function, NaN)."""


class NodeEval(NamedTuple):
    """One node of the plan: ``value = activation(bias + response * aggregation(w_i * x_i))``.

    Attributes:
        key: the node's key in the genome.
        layer: 0 for the first computed layer (nodes fed by inputs only, or by nothing).
        activation: name in ``neatlite.activations.ACTIVATIONS``.
        aggregation: name in ``neatlite.aggregations.AGGREGATIONS``.
        bias: the node's bias.
        response: the node's response (multiplies the aggregated input).
        sources: keys of the nodes feeding this one, in ascending order.
        weights: the matching connection weights.
    """

    key: int
    layer: int
    activation: str
    aggregation: str
    bias: float
    response: float
    sources: tuple[int, ...]
    weights: tuple[float, ...]


@dataclass(frozen=True)
class NetworkPlan:
    """The decoded network: nodes in an order in which every source precedes its target."""

    input_keys: tuple[int, ...]
    output_keys: tuple[int, ...]
    nodes: tuple[NodeEval, ...]

    @property
    def num_layers(self) -> int:
        return self.nodes[-1].layer + 1 if self.nodes else 0


def _bad_node(genome, key: int, gene) -> NetworkStructureError:
    """The error for a required node that is missing or names an unknown function."""
    if gene is None:
        return NetworkStructureError(
            f"genome {getattr(genome, 'key', '?')}: node {key} is connected toward an output "
            "but has no node gene; every non-input node needs an entry in genome.nodes"
        )
    if gene.activation not in ACTIVATIONS:
        return NetworkStructureError(
            f"node {key}: unknown activation {gene.activation!r}; "
            f"known: {', '.join(sorted(ACTIVATIONS))}"
        )
    return NetworkStructureError(
        f"node {key}: unknown aggregation {gene.aggregation!r}; "
        f"known: {', '.join(sorted(AGGREGATIONS))}"
    )


def _non_finite(genome, nodes: list[NodeEval]) -> NetworkStructureError | None:
    """The error naming the first non-finite bias, response or weight, if there is one."""
    for node in nodes:
        named = [(f"node {node.key} bias", node.bias), (f"node {node.key} response", node.response)]
        named += [
            (f"connection {(source, node.key)} weight", weight)
            for source, weight in zip(node.sources, node.weights, strict=True)
        ]
        for name, value in named:
            if not math.isfinite(value):
                return NetworkStructureError(
                    f"genome {getattr(genome, 'key', '?')}: {name} is {value}; "
                    "network parameters must be finite"
                )
    return None


def decode_genome(genome, input_keys, output_keys) -> NetworkPlan:
    """Build the evaluation plan of a feed-forward genome.

    Only enabled connections are expressed, and only nodes on a path to an output are kept.

    Args:
        genome: any object with ``.nodes`` (dict key -> NodeGene, outputs and hidden) and
            ``.connections`` (dict (in, out) -> ConnectionGene).
        input_keys: the input node keys, ``[-1, ..., -n]``.
        output_keys: the output node keys, ``[0, ..., m-1]``.

    Returns:
        The :class:`NetworkPlan`, nodes ordered layer by layer and by key within a layer.

    Raises:
        NetworkStructureError: a required node has no gene or names an unknown function, or
            a parameter is not finite.
        neatlite.graphs.GraphCycleError: the expressed graph has a cycle.

    Implements: the genotype-to-phenotype mapping of Stanley & Miikkulainen (2002), sec. 3.1
    (disabled genes are not expressed), decoded once and evaluated many times.
    """
    input_keys = tuple(input_keys)
    output_keys = tuple(output_keys)
    connections = genome.connections
    sources_of: dict[int, list[int]] = {}
    for (source, target), cg in connections.items():
        if cg.enabled:
            sources_of.setdefault(target, []).append(source)
    depth = node_depths(input_keys, output_keys, sources_of)
    nodes = []
    total = 0.0  # a finite sum means every parameter is finite: one cheap check
    for key in sorted(depth, key=lambda k: (depth[k], k)):
        gene = genome.nodes.get(key)
        if gene is None or gene.activation not in ACTIVATIONS:
            raise _bad_node(genome, key, gene)
        if gene.aggregation not in AGGREGATIONS:
            raise _bad_node(genome, key, gene)
        # every source of a required node is an input or required itself
        sources = tuple(sorted(sources_of.get(key, ())))
        weights = tuple([connections[source, key].weight for source in sources])
        total += gene.bias + gene.response + sum(weights)
        nodes.append(
            NodeEval(
                key,
                depth[key],
                gene.activation,
                gene.aggregation,
                gene.bias,
                gene.response,
                sources,
                weights,
            )
        )
    if not math.isfinite(total) and (error := _non_finite(genome, nodes)):
        raise error
    return NetworkPlan(input_keys, output_keys, tuple(nodes))
