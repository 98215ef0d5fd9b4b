"""Helpers for the NEAT core tests: hand-built genomes and a tiny XOR fitness."""

from __future__ import annotations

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


def complete_ini(fragment: str) -> str:
    """``fragment`` plus an empty header for each INI section it lacks (those keep defaults)."""
    from neatlite.config import SECTIONS

    missing = [name for name in SECTIONS if f"[{name}]" not in fragment]
    return fragment + "".join(f"\n[{name}]\n" for name in missing)


def small_config(**genome) -> Config:
    """A small config (3 inputs, 2 outputs) for structural tests."""
    base = dict(num_inputs=3, num_outputs=2, initial_connection="full")
    base.update(genome)
    return Config(genome=GenomeSection(**base))


XOR = [((0.0, 0.0), 0.0), ((0.0, 1.0), 1.0), ((1.0, 0.0), 1.0), ((1.0, 1.0), 0.0)]


def xor_eval_genome(genome, config) -> float:
    """One genome's XOR fitness, 4 - sum of squared errors, on neatlite's FeedForwardNetwork.

    Top level, so a process pool can pickle it.
    """
    from neatlite.nn import FeedForwardNetwork

    net = FeedForwardNetwork.create(genome, config)
    return 4.0 - sum((net.activate(x)[0] - y) ** 2 for x, y in XOR)


def xor_eval_genomes(genomes, config):
    """The serial ``eval_genomes`` of the same fitness (so parallel runs can equal it)."""
    for _, genome in genomes:
        genome.fitness = xor_eval_genome(genome, config)


class FixedDraws:
    """A stand-in generator whose ``random(size)`` returns given numbers, in order."""

    def __init__(self, values):
        self.values = list(values)

    def random(self, size=None):
        import numpy as np

        if size is None:
            return self.values.pop(0)
        taken, self.values = self.values[:size], self.values[size:]
        assert len(taken) == size, "test supplied too few draws"
        return np.array(taken)


def fig4_parents():
    """Two hand-built parents in the spirit of Fig. 4 of the NEAT paper (1 output, 3 inputs).

    Parent 1 (fitness 2): innovations 1-5 and 8; parent 2 (fitness 1): 1-7, 9, 10.
    Every matching weight differs by exactly 1.0.
    """
    p1 = make_genome(1, [(0, 0.0), (4, 0.4)], [
        (-1, 0, 0.1, True, 1), (-2, 0, 0.2, False, 2), (-3, 0, 0.3, True, 3),
        (-2, 4, 0.4, True, 4), (4, 0, 0.5, True, 5), (-1, 4, 0.8, True, 8),
    ], fitness=2.0)  # fmt: skip
    p2 = make_genome(2, [(0, 1.0), (4, 1.4), (5, 1.5)], [
        (-1, 0, 1.1, True, 1), (-2, 0, 1.2, True, 2), (-3, 0, 1.3, True, 3),
        (-2, 4, 1.4, True, 4), (4, 0, 1.5, False, 5), (4, 5, 1.6, True, 6),
        (5, 0, 1.7, True, 7), (-3, 5, 1.9, True, 9), (-1, 5, 2.0, True, 10),
    ], fitness=1.0)  # fmt: skip
    return p1, p2
