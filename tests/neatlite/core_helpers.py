"""Helpers for the NEAT core tests: hand-built genomes and a tiny XOR fitness."""

from __future__ import annotations

import math

from neatlite.config import Config, GenomeSection
from neatlite.genes import HIDDEN, OUTPUT, ConnectionGene, NodeGene
from neatlite.genome import Genome


def make_genome(key, nodes, conns, fitness=None, num_outputs=1):
    """A genome from ``nodes``: list of (key, bias) and ``conns``: (in, out, w, enabled, innov)."""
    g = Genome(key)
    for k, bias in nodes:
        g.nodes[k] = NodeGene(k, OUTPUT if k < num_outputs else HIDDEN, bias, 1.0, "sigmoid", "sum")
    for a, b, w, enabled, innovation in conns:
        g.connections[(a, b)] = ConnectionGene((a, b), w, enabled, innovation)
    g.fitness = fitness
    return g


def small_config(**genome) -> Config:
    """A small config (3 inputs, 2 outputs) for structural tests."""
    base = dict(num_inputs=3, num_outputs=2, initial_connection="full")
    base.update(genome)
    return Config(genome=GenomeSection(**base))


XOR = [((0.0, 0.0), 0.0), ((0.0, 1.0), 1.0), ((1.0, 0.0), 1.0), ((1.0, 1.0), 0.0)]


def xor_eval_genomes(genomes, config):
    """4 - sum of squared errors, on neatlite's own FeedForwardNetwork."""
    from neatlite.nn import FeedForwardNetwork

    for _, genome in genomes:
        net = FeedForwardNetwork.create(genome, config)
        genome.fitness = 4.0 - sum((net.activate(x)[0] - y) ** 2 for x, y in XOR)


def xor_eval_genome(genome, config) -> float:
    """One genome's XOR fitness (top level, so a process pool can pickle it)."""
    from neatlite.nn import FeedForwardNetwork

    net = FeedForwardNetwork.create(genome, config)
    return 4.0 - math.fsum((net.activate(x)[0] - y) ** 2 for x, y in XOR)
