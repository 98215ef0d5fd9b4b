"""``HandGenome``, the stand-in genome of the phenotype tests (networks, graphs, drawing).

A genome there is any object with ``.key``, ``.nodes`` and ``.connections``, which is all the
phenotype code reads; this keeps those tests independent of how genomes are evolved. Tests
build one with the ``make_hand_genome`` fixture (``conftest.py``).

It stays a module, not a fixture: the Hypothesis strategy in ``nn/test_batch.py`` builds
HandGenomes while it draws examples, outside any test, where no fixture reaches.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class HandGenome:
    key: int = 0
    nodes: dict = field(default_factory=dict)
    connections: dict = field(default_factory=dict)
    fitness: float | None = None
