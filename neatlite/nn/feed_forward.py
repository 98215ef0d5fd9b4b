"""The phenotype of one feed-forward genome: a network you can activate.

Usage, as in neat-python::

    net = FeedForwardNetwork.create(genome, config)
    outputs = net.activate([x1, x2])

The genome is decoded once in :meth:`FeedForwardNetwork.create` (see
:mod:`neatlite.nn.decode`); :meth:`FeedForwardNetwork.activate` then only walks the plan.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from neatlite.activations import ACTIVATIONS
from neatlite.aggregations import AGGREGATIONS
from neatlite.nn.decode import NetworkPlan, decode_genome


class NetworkInputError(ValueError):
    """Inputs given to a network have the wrong length or shape, or are not finite."""


def check_inputs(values: Sequence[float], num_inputs: int) -> list[float]:
    """Return ``values`` as a list of floats, or raise :class:`NetworkInputError`.

    Implements: the input contract of the networks (one finite value per input node).
    """
    if not hasattr(values, "__len__"):
        raise NetworkInputError(f"expected a sequence of {num_inputs} inputs, got {values!r}")
    if len(values) != num_inputs:
        raise NetworkInputError(
            f"expected {num_inputs} inputs (one per input node -1..-{num_inputs}), "
            f"got {len(values)}"
        )
    try:
        floats = [float(v) for v in values]
    except (TypeError, ValueError) as error:
        raise NetworkInputError(f"network inputs must be numbers: {error}") from None
    for index, value in enumerate(floats):
        if not math.isfinite(value):
            raise NetworkInputError(
                f"input {index} (node {-index - 1}) is {value}; network inputs must be finite"
            )
    return floats


class FeedForwardNetwork:
    """A decoded feed-forward network.

    Each expressed node computes ``activation(bias + response * aggregation(w_i * x_i))``
    over its enabled incoming connections (the neat-python convention). A node with no
    incoming connection outputs ``activation(bias + response * aggregation([]))``, where an
    empty sum is 0 (an empty product is 1).

    Implements: the NEAT phenotype (Stanley & Miikkulainen 2002, sec. 3.1, Fig. 2),
    activated in topological order.
    """

    def __init__(self, plan: NetworkPlan):
        self.plan = plan
        self.input_keys = list(plan.input_keys)
        self.output_keys = list(plan.output_keys)
        self._steps = [
            (
                node.key,
                ACTIVATIONS[node.activation],
                None if node.aggregation == "sum" else AGGREGATIONS[node.aggregation],
                node.bias,
                node.response,
                tuple(zip(node.sources, node.weights, strict=True)),
            )
            for node in plan.nodes
        ]

    @staticmethod
    def create(genome, config) -> FeedForwardNetwork:
        """Decode ``genome`` into a network, using ``config.genome_config`` for the node keys.

        Raises:
            NetworkStructureError, GraphCycleError: see :func:`neatlite.nn.decode.decode_genome`.
        """
        genome_config = config.genome_config
        plan = decode_genome(genome, genome_config.input_keys, genome_config.output_keys)
        return FeedForwardNetwork(plan)

    def activate(self, inputs: Sequence[float]) -> list[float]:
        """Propagate one input vector through the network and return the output values.

        Args:
            inputs: one finite number per input node, in the order ``-1, -2, ..., -n``.

        Returns:
            One float per output node, in the order ``0, 1, ..., m-1``.

        Raises:
            NetworkInputError: wrong number of inputs or a non-finite input.
        """
        checked = check_inputs(inputs, len(self.input_keys))
        values: dict[int, Any] = dict(zip(self.input_keys, checked, strict=True))
        for key, activation, aggregation, bias, response, links in self._steps:
            if aggregation is None:
                total = 0.0
                for source, weight in links:
                    total += values[source] * weight
            else:
                total = aggregation([values[source] * weight for source, weight in links])
            values[key] = activation(bias + response * total)
        return [float(values[key]) for key in self.output_keys]
