"""The XOR fitness of the neatlite tests, which take it as the ``xor_eval_genome`` and
``xor_eval_genomes`` fixtures (``conftest.py``).

It stays a module, not a fixture body, for two reasons: ``ParallelEvaluator``'s process pool
pickles ``xor_eval_genome`` by its importable name, and ``tests/study/test_neat_run.py``
imports ``xor_eval_genomes`` (a fixture of this folder's conftest does not reach it).
"""

from __future__ import annotations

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
