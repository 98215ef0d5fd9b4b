"""Genes: the two kinds of gene a NEAT genome is made of.

A genome is a list of *node genes* and *connection genes* (Stanley & Miikkulainen 2002,
sec. 3.1, Fig. 2). Each connection gene carries an *innovation number*, the historical
marking that lets crossover line up genes of different topologies (sec. 3.2).

Conventions kept from neat-python, so that its users feel at home:

* input nodes have the keys ``-1, -2, ..., -num_inputs`` and carry **no gene** (an input has
  no bias, response or activation: it just holds a sensor value);
* output nodes have the keys ``0 .. num_outputs - 1``; hidden nodes get keys from
  ``num_outputs`` upward;
* a connection gene's key is the pair ``(in_node, out_node)``.

So ``genome.nodes`` holds the output and hidden node genes only, and ``NodeGene.kind`` is
``"output"`` or ``"hidden"``; ``INPUT`` is named for completeness of the vocabulary.
"""

from __future__ import annotations

from dataclasses import dataclass, field

INPUT = "input"
HIDDEN = "hidden"
OUTPUT = "output"
NODE_KINDS = (INPUT, HIDDEN, OUTPUT)


@dataclass
class NodeGene:
    """A neuron: ``activation(bias + response * aggregation(inputs))``.

    Implements: Stanley & Miikkulainen (2002), sec. 3.1 (node genes), with the per-node bias,
    response and activation/aggregation choice that neat-python genomes also carry.

    Attributes:
        key: node id (0..num_outputs-1 for outputs, larger for hidden nodes).
        kind: ``"output"`` or ``"hidden"``.
        bias: added to the aggregated input.
        response: multiplies the aggregated input before the bias is added.
        activation: name of a function in ``neatlite.activations.ACTIVATIONS``.
        aggregation: name of a function in ``neatlite.aggregations.AGGREGATIONS``.
    """

    key: int
    kind: str = HIDDEN
    bias: float = 0.0
    response: float = 1.0
    activation: str = "tanh"
    aggregation: str = "sum"

    def copy(self) -> NodeGene:
        return NodeGene(
            self.key, self.kind, self.bias, self.response, self.activation, self.aggregation
        )


@dataclass
class ConnectionGene:
    """A weighted link from one node to another.

    Implements: Stanley & Miikkulainen (2002), sec. 3.1 (connection genes: in-node, out-node,
    weight, enable bit, innovation number) and sec. 3.2 (historical markings).

    Attributes:
        key: the pair ``(in_node, out_node)``.
        weight: the connection weight.
        enabled: a disabled gene stays in the genome (it can be re-enabled or inherited) but is
            not expressed in the network.
        innovation: the global innovation number given when this structure first appeared.
    """

    key: tuple[int, int]
    weight: float = 0.0
    enabled: bool = True
    innovation: int = field(default=0)

    @property
    def in_node(self) -> int:
        return self.key[0]

    @property
    def out_node(self) -> int:
        return self.key[1]

    def copy(self) -> ConnectionGene:
        return ConnectionGene(self.key, self.weight, self.enabled, self.innovation)
