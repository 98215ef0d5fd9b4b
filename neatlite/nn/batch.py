"""A whole population's networks evaluated at once with numpy.

Usage::

    batch = BatchNetwork.create(genomes, config)      # decode and pack, once
    outputs = batch.activate(observations)            # (G, n_in) -> (G, n_out), every step

How it is packed (decode once, evaluate many times, in the manner of SharpNEAT's layered
"acyclic" networks and TensorNEAT's padded population arrays):

* every value of every network lives in one flat array ``values``: first the inputs of all
  genomes (genome ``g``'s input ``i`` at ``g * n_in + i``), then all computed nodes, ordered
  by layer, and within a layer by activation function;
* layer ``d`` of the population is the union of layer ``d`` of every genome, so one layer
  step evaluates that depth of all networks together;
* a layer's "sum" nodes (the usual case) are aggregated by one ``np.bincount`` over the
  layer's edge list (gather sources, multiply by weights, scatter-add into targets); nodes
  with another aggregation are grouped by (aggregation, in-degree) and reduced by the very
  same function the single network uses, on a ``(nodes, in-degree)`` array;
* nodes are grouped by activation into contiguous slices, one vectorised call per group.

So an activation costs a few numpy operations per layer and per activation group, however
many genomes there are; nothing loops over genomes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from neatlite.activations import ACTIVATIONS
from neatlite.aggregations import AGGREGATIONS
from neatlite.nn.decode import NetworkPlan, decode_genome
from neatlite.nn.feed_forward import NetworkInputError


@dataclass(frozen=True)
class _Reduction:
    """Nodes of one layer sharing a non-sum aggregation and an in-degree."""

    function: object
    targets: np.ndarray  # positions within the layer, shape (n,)
    sources: np.ndarray  # slots in ``values``, shape (n, k)
    weights: np.ndarray  # shape (n, k)


@dataclass(frozen=True)
class _Layer:
    """Everything needed to compute one layer of the population in a few numpy calls."""

    start: int
    stop: int
    sum_sources: np.ndarray  # slots in ``values`` of the sum nodes' incoming edges
    sum_targets: np.ndarray  # positions within the layer of the edges' targets
    sum_weights: np.ndarray
    reductions: tuple[_Reduction, ...]
    bias: np.ndarray
    response: np.ndarray | None  # None when every response is 1
    activations: tuple[tuple[object, int, int], ...]  # (function, start, stop) within layer


def _genome_list(genomes) -> list:
    items = list(genomes.values()) if isinstance(genomes, dict) else list(genomes)
    return [item[1] if isinstance(item, tuple) else item for item in items]


class BatchNetwork:
    """The feed-forward networks of ``G`` genomes, packed for vectorised activation.

    Agrees with :class:`~neatlite.nn.feed_forward.FeedForwardNetwork` genome by genome (the
    same decoded plan, the same functions; a property test checks it to 1e-9).

    Implements: batched evaluation of a NEAT population's phenotypes (Stanley &
    Miikkulainen 2002, sec. 3.1), layer by layer over padded/flattened arrays.
    """

    def __init__(self, plans: list[NetworkPlan], num_inputs: int, num_outputs: int):
        self.num_genomes = len(plans)
        self.num_inputs = num_inputs
        self.num_outputs = num_outputs
        self._input_size = self.num_genomes * num_inputs
        slot_of, order = self._assign_slots(plans)
        self._values = np.zeros(self._input_size + len(order))
        self._layers = tuple(self._pack_layers(plans, slot_of, order))
        self._output_slots = np.array(
            [[slot_of[g, key] for key in plan.output_keys] for g, plan in enumerate(plans)],
            dtype=np.intp,
        ).reshape(self.num_genomes, num_outputs)

    @staticmethod
    def create(genomes, config) -> BatchNetwork:
        """Decode and pack a population.

        Args:
            genomes: a list of genomes, or of ``(genome_id, genome)`` pairs (as handed to
                ``eval_genomes``), or a dict id -> genome. The row order of :meth:`activate`
                is this order.
            config: a config with ``genome_config.input_keys`` and ``.output_keys``.

        Raises:
            NetworkStructureError, GraphCycleError: see :func:`neatlite.nn.decode.decode_genome`.
        """
        gc = config.genome_config
        plans = [decode_genome(g, gc.input_keys, gc.output_keys) for g in _genome_list(genomes)]
        return BatchNetwork(plans, len(gc.input_keys), len(gc.output_keys))

    @property
    def num_layers(self) -> int:
        return len(self._layers)

    def _assign_slots(self, plans):
        """Give every computed node a slot: by layer, then activation, then genome."""
        slot_of: dict[tuple[int, int], int] = {}
        for g, plan in enumerate(plans):
            for i, key in enumerate(plan.input_keys):
                slot_of[g, key] = g * self.num_inputs + i
        entries = [
            (node.layer, node.activation, g, n, node)
            for g, plan in enumerate(plans)
            for n, node in enumerate(plan.nodes)
        ]
        entries.sort()  # (layer, activation, genome, position) never ties, so nodes never compare
        order = [(g, node) for _, _, g, _, node in entries]
        for offset, (g, node) in enumerate(order):
            slot_of[g, node.key] = self._input_size + offset
        return slot_of, order

    def _pack_layers(self, plans, slot_of, order):
        """Build the per-layer index and parameter arrays (run once, in create)."""
        num_layers = max((plan.num_layers for plan in plans), default=0)
        by_layer: list[list[tuple[int, object]]] = [[] for _ in range(num_layers)]
        for g, node in order:
            by_layer[node.layer].append((g, node))
        start = self._input_size
        for members in by_layer:
            yield self._pack_layer(start, members, slot_of)
            start += len(members)

    @staticmethod
    def _pack_layer(start: int, members, slot_of) -> _Layer:
        sum_sources, sum_targets, sum_weights = [], [], []
        grouped: dict[tuple[str, int], list[tuple[int, list[int], tuple[float, ...]]]] = {}
        for position, (g, node) in enumerate(members):
            sources = [slot_of[g, key] for key in node.sources]
            if node.aggregation == "sum":
                sum_sources += sources
                sum_targets += [position] * len(sources)
                sum_weights += node.weights
            else:
                group = grouped.setdefault((node.aggregation, len(sources)), [])
                group.append((position, sources, node.weights))
        reductions = tuple(
            _Reduction(
                AGGREGATIONS[aggregation],
                np.array([p for p, _, _ in group], dtype=np.intp),
                np.array([s for _, s, _ in group], dtype=np.intp).reshape(len(group), k),
                np.array([w for _, _, w in group], dtype=float).reshape(len(group), k),
            )
            for (aggregation, k), group in grouped.items()
        )
        response = np.array([node.response for _, node in members])
        activations: list[list[Any]] = []  # [name, start, stop] of each run of one function
        for position, (_, node) in enumerate(members):
            if activations and activations[-1][0] == node.activation:
                activations[-1][2] = position + 1
            else:
                activations.append([node.activation, position, position + 1])
        return _Layer(
            start=start,
            stop=start + len(members),
            sum_sources=np.array(sum_sources, dtype=np.intp),
            sum_targets=np.array(sum_targets, dtype=np.intp),
            sum_weights=np.array(sum_weights, dtype=float),
            reductions=reductions,
            bias=np.array([node.bias for _, node in members]),
            response=None if np.all(response == 1.0) else response,
            activations=tuple((ACTIVATIONS[name], a, b) for name, a, b in activations),
        )

    def _check_inputs(self, inputs) -> np.ndarray:
        try:
            x = np.asarray(inputs, dtype=float)
        except (TypeError, ValueError) as error:
            message = f"network inputs must be an array of numbers: {error}"
            raise NetworkInputError(message) from None
        if x.shape not in ((self.num_genomes, self.num_inputs), (self.num_inputs,)):
            raise NetworkInputError(
                f"expected inputs of shape ({self.num_genomes}, {self.num_inputs}) (one row per "
                f"genome) or ({self.num_inputs},) (one row for all genomes), got {x.shape}"
            )
        if not np.isfinite(x).all():
            bad = np.argwhere(~np.isfinite(np.atleast_2d(x)))[0]
            row = "every genome" if x.ndim == 1 else f"genome row {bad[0]}"
            raise NetworkInputError(
                f"input {bad[1]} of {row} is {np.atleast_2d(x)[tuple(bad)]}; "
                "network inputs must be finite"
            )
        return x

    def activate(self, inputs) -> np.ndarray:
        """Activate every network on its own input row.

        Args:
            inputs: shape ``(G, n_in)``, row ``g`` for genome ``g``; or shape ``(n_in,)``, one
                row broadcast to all genomes (handy when every network sees the same inputs,
                as in XOR).

        Returns:
            A new array of shape ``(G, n_out)``.

        Raises:
            NetworkInputError: wrong shape, or a non-finite input.
        """
        x = self._check_inputs(inputs)
        values = self._values
        values[: self._input_size].reshape(self.num_genomes, self.num_inputs)[...] = x
        for layer in self._layers:
            size = layer.stop - layer.start
            if layer.sum_sources.size:
                contributions = values[layer.sum_sources] * layer.sum_weights
                total = np.bincount(layer.sum_targets, contributions, minlength=size)
            else:
                total = np.zeros(size)
            for r in layer.reductions:
                total[r.targets] = r.function(values[r.sources] * r.weights)
            if layer.response is not None:
                total *= layer.response
            total += layer.bias
            for function, a, b in layer.activations:
                values[layer.start + a : layer.start + b] = function(total[a:b])
        return values[self._output_slots]
