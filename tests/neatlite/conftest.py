"""Fixtures of the neatlite tests: hand-built genomes and configs, scripted random draws, and the
XOR fitness.

Two kinds of hand-built genome. ``make_genome`` builds neatlite's own ``Genome``, for the core
tests (crossover, distance, mutation, speciation, reproduction). ``make_hand_genome`` builds a
``HandGenome``: any object with ``.key``, ``.nodes`` and ``.connections`` is all the phenotype
code (networks, graphs, drawing) reads, so those tests do not depend on how genomes evolve.

The builders are factories: the fixture is the function, and a test calls it with its own
arguments. They keep no state, so they are built once per session, which also lets Hypothesis
tests take them (it refuses function-scoped fixtures, which would not be reset between
examples).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from neatlite.config import SECTIONS, Config, GenomeSection
from neatlite.genes import HIDDEN, OUTPUT, ConnectionGene, NodeGene
from neatlite.genome import Genome
from tests.neatlite import core_helpers
from tests.neatlite.phenotype_helpers import HandGenome


@pytest.fixture(scope="session")
def make_genome():
    """``make_genome(key, nodes, conns, fitness=None, num_outputs=1)``: a neatlite ``Genome``.

    ``nodes`` is a list of ``(key, bias)``: keys below ``num_outputs`` are outputs, the others
    hidden, all ``sigmoid`` and ``sum`` with response 1. ``conns`` is a list of
    ``(in, out, weight, enabled, innovation)``.
    """

    def make(key, nodes, conns, fitness=None, num_outputs=1) -> Genome:
        genome = Genome(key)
        for k, bias in nodes:
            kind = OUTPUT if k < num_outputs else HIDDEN
            genome.nodes[k] = NodeGene(k, kind, bias, 1.0, "sigmoid", "sum")
        for a, b, weight, enabled, innovation in conns:
            genome.connections[(a, b)] = ConnectionGene((a, b), weight, enabled, innovation)
        genome.fitness = fitness
        return genome

    return make


@pytest.fixture(scope="session")
def small_config():
    """``small_config(**genome)``: a ``Config`` of 3 inputs and 2 outputs, fully connected,
    for structural tests; keyword arguments override ``GenomeSection`` fields."""

    def make(**genome) -> Config:
        fields = dict(num_inputs=3, num_outputs=2, initial_connection="full")
        fields.update(genome)
        return Config(genome=GenomeSection(**fields))

    return make


@pytest.fixture(scope="session")
def complete_ini():
    """``complete_ini(fragment)``: ``fragment`` plus an empty header for each INI section it
    lacks (those sections keep their defaults)."""

    def complete(fragment: str) -> str:
        missing = [name for name in SECTIONS if f"[{name}]" not in fragment]
        return fragment + "".join(f"\n[{name}]\n" for name in missing)

    return complete


class FixedDraws:
    """A stand-in generator whose ``random(size)`` returns given numbers, in order."""

    def __init__(self, values):
        self.values = list(values)

    def random(self, size=None):
        if size is None:
            return self.values.pop(0)
        taken, self.values = self.values[:size], self.values[size:]
        assert len(taken) == size, "test supplied too few draws"
        return np.array(taken)


@pytest.fixture(scope="session")
def fixed_draws():
    """``fixed_draws(values)``: a generator whose ``random()`` returns ``values`` in order; its
    ``.values`` holds those not drawn yet."""
    return FixedDraws


@pytest.fixture
def fig4_parents(make_genome):
    """Two hand-built parents in the spirit of Fig. 4 of the NEAT paper (1 output, 3 inputs).

    Parent 1 (fitness 2): innovations 1-5 and 8; parent 2 (fitness 1): 1-7, 9, 10.
    Every matching weight differs by exactly 1.0. New genomes for each test, which may change
    them.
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


@pytest.fixture(scope="session")
def xor_eval_genome():
    """``xor_eval_genome(genome, config)``: one genome's XOR fitness, 4 - sum of squared
    errors, on neatlite's FeedForwardNetwork (a process pool can pickle it)."""
    return core_helpers.xor_eval_genome


@pytest.fixture(scope="session")
def xor_eval_genomes():
    """``xor_eval_genomes(genomes, config)``: the serial ``eval_genomes`` of the same fitness."""
    return core_helpers.xor_eval_genomes


@pytest.fixture(scope="session")
def make_hand_config():
    """``make_hand_config(num_inputs, num_outputs, feed_forward=True)``: the part of a config
    the phenotype code reads (``genome_config`` with the input and output keys)."""

    def make(num_inputs: int, num_outputs: int, feed_forward: bool = True):
        genome_config = SimpleNamespace(
            input_keys=[-i - 1 for i in range(num_inputs)],
            output_keys=list(range(num_outputs)),
            num_inputs=num_inputs,
            num_outputs=num_outputs,
            feed_forward=feed_forward,
        )
        return SimpleNamespace(genome_config=genome_config)

    return make


@pytest.fixture(scope="session")
def make_hand_genome():
    """``make_hand_genome(num_outputs, hidden=(), links=(), key=0, **node_defaults)``: a
    ``HandGenome``.

    Output nodes ``0..num_outputs-1`` and the ``hidden`` keys are created with the
    ``node_defaults`` NodeGene fields (activation, bias, ...); ``links`` are ``(in, out,
    weight)`` or ``(in, out, weight, enabled)`` tuples, numbered in order.
    """

    def make(num_outputs, hidden=(), links=(), key=0, **node_defaults) -> HandGenome:
        genome = HandGenome(key=key)
        for k in range(num_outputs):
            genome.nodes[k] = NodeGene(k, OUTPUT, **node_defaults)
        for k in hidden:
            genome.nodes[k] = NodeGene(k, HIDDEN, **node_defaults)
        for n, link in enumerate(links):
            a, b, weight = link[:3]
            enabled = link[3] if len(link) > 3 else True
            genome.connections[a, b] = ConnectionGene((a, b), weight, enabled, n)
        return genome

    return make
