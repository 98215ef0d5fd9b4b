"""Microseconds per activation: BatchNetwork vs a Python loop over FeedForwardNetwork.

The simulator's NEAT population (200 cars, 5 radar inputs, a few outputs) activates every
network on every step, so this is the hot path. Genomes are random but shaped like evolved
car controllers: 5 inputs, ``--outputs`` outputs, 0..``--max-hidden`` hidden nodes, tanh
(or, with ``--mixed``, random activations and aggregations), about 80 % of the possible
connections present and a few disabled.

Run:  python benchmarks/bench_batch_network.py [--genomes 200] [--outputs 3] [--mixed]
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from neatlite.genes import HIDDEN, OUTPUT, ConnectionGene, NodeGene  # noqa: E402
from neatlite.nn import BatchNetwork, FeedForwardNetwork  # noqa: E402

MIXED_ACTIVATIONS = ["tanh", "sigmoid", "relu", "identity", "clamped", "sin", "gauss", "abs"]
MIXED_AGGREGATIONS = ["sum", "sum", "sum", "product", "max", "min", "mean"]


@dataclass
class BenchGenome:
    key: int
    nodes: dict = field(default_factory=dict)
    connections: dict = field(default_factory=dict)


def random_genome(rng, key, num_inputs, num_outputs, max_hidden, mixed):
    genome = BenchGenome(key)
    hidden = list(range(num_outputs, num_outputs + int(rng.integers(0, max_hidden + 1))))
    for node in [*hidden, *range(num_outputs)]:
        genome.nodes[node] = NodeGene(
            node,
            HIDDEN if node in hidden else OUTPUT,
            bias=float(rng.normal()),
            activation=str(rng.choice(MIXED_ACTIVATIONS)) if mixed else "tanh",
            aggregation=str(rng.choice(MIXED_AGGREGATIONS)) if mixed else "sum",
        )
    order = [-i - 1 for i in range(num_inputs)] + hidden + list(range(num_outputs))
    for j, target in enumerate(order[num_inputs:], start=num_inputs):
        for source in order[:j]:
            if source >= 0 and source < num_outputs:
                continue  # outputs feed nothing, as in an evolved controller
            if rng.random() < 0.8:
                genome.connections[source, target] = ConnectionGene(
                    (source, target), float(rng.normal()), bool(rng.random() < 0.9), 0
                )
    return genome


def per_call_us(fn, repeats: int) -> float:
    fn()
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(repeats):
            fn()
        best = min(best, (time.perf_counter() - start) / repeats)
    return best * 1e6


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--genomes", type=int, default=200)
    parser.add_argument("--inputs", type=int, default=5)
    parser.add_argument("--outputs", type=int, default=3)
    parser.add_argument("--max-hidden", type=int, default=4)
    parser.add_argument("--mixed", action="store_true", help="random activations/aggregations")
    parser.add_argument("--repeats", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    input_keys = [-i - 1 for i in range(args.inputs)]
    config = SimpleNamespace(
        genome_config=SimpleNamespace(
            input_keys=input_keys, output_keys=list(range(args.outputs)), feed_forward=True
        )
    )
    genomes = [
        random_genome(rng, k, args.inputs, args.outputs, args.max_hidden, args.mixed)
        for k in range(args.genomes)
    ]
    inputs = rng.uniform(0.0, 10.0, size=(args.genomes, args.inputs))

    start = time.perf_counter()
    batch = BatchNetwork.create(genomes, config)
    batch_create = (time.perf_counter() - start) * 1e6
    start = time.perf_counter()
    nets = [FeedForwardNetwork.create(g, config) for g in genomes]
    loop_create = (time.perf_counter() - start) * 1e6

    expected = np.array([net.activate(row) for net, row in zip(nets, inputs, strict=True)])
    assert np.allclose(batch.activate(inputs), expected, rtol=1e-9, atol=1e-9)

    batch_us = per_call_us(lambda: batch.activate(inputs), args.repeats)
    loop_us = per_call_us(
        lambda: [net.activate(row) for net, row in zip(nets, inputs, strict=True)],
        max(1, args.repeats // 20),
    )
    kind = "mixed activations/aggregations" if args.mixed else "tanh + sum"
    print(
        f"{args.genomes} genomes, {args.inputs} in, {args.outputs} out, "
        f"0..{args.max_hidden} hidden, {kind}; {batch.num_layers} layers"
    )
    print(f"{'':28s}{'BatchNetwork':>14s}{'loop of FFN':>14s}{'ratio':>10s}")
    print(f"{'activate, us per call':28s}{batch_us:14.1f}{loop_us:14.1f}{loop_us / batch_us:9.1f}x")
    print(
        f"{'create, us (once)':28s}{batch_create:14.0f}{loop_create:14.0f}"
        f"{loop_create / batch_create:9.1f}x"
    )


if __name__ == "__main__":
    main()
