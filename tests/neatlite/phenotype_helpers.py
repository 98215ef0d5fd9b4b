"""Hand-built genomes and configs for the phenotype tests (networks, graphs, drawing).

A genome here is any object with ``.key``, ``.nodes`` and ``.connections``, which is all the
phenotype code reads; this keeps those tests independent of how genomes are evolved.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

from neatlite.genes import HIDDEN, OUTPUT, ConnectionGene, NodeGene


@dataclass
class HandGenome:
    key: int = 0
    nodes: dict = field(default_factory=dict)
    connections: dict = field(default_factory=dict)
    fitness: float | None = None


def make_config(num_inputs: int, num_outputs: int, feed_forward: bool = True):
    genome_config = SimpleNamespace(
        input_keys=[-i - 1 for i in range(num_inputs)],
        output_keys=list(range(num_outputs)),
        num_inputs=num_inputs,
        num_outputs=num_outputs,
        feed_forward=feed_forward,
    )
    return SimpleNamespace(genome_config=genome_config)


def make_genome(num_outputs, hidden=(), links=(), key=0, **node_defaults):
    """Build a genome.

    Args:
        num_outputs: output nodes 0..num_outputs-1 are created.
        hidden: keys of hidden nodes.
        links: ``(in, out, weight)`` or ``(in, out, weight, enabled)`` tuples.
        node_defaults: NodeGene fields applied to every node (activation, bias, ...).
    """
    genome = HandGenome(key=key)
    for k in range(num_outputs):
        genome.nodes[k] = NodeGene(k, OUTPUT, **node_defaults)
    for k in hidden:
        genome.nodes[k] = NodeGene(k, HIDDEN, **node_defaults)
    for n, link in enumerate(links):
        a, b, w = link[:3]
        enabled = link[3] if len(link) > 3 else True
        genome.connections[a, b] = ConnectionGene((a, b), w, enabled, n)
    return genome
