"""Crossover: genes lined up by innovation number, the child built from both parents.

Implements: Stanley & Miikkulainen (2002), sec. 3.2, Fig. 4: "matching genes are inherited
randomly, whereas disjoint genes (those that do not match in the middle) and excess genes
(those that do not match in the end) are inherited from the more fit parent", and sec. 4.1:
"there was a 75% chance that an inherited gene was disabled if it was disabled in either
parent". (neat-python applies its 75 % rule so that it acts as 87.5 %; here it is 75 %.)
"""

from __future__ import annotations

from neatlite.genes import ConnectionGene
from neatlite.genome import Genome
from neatlite.graphs import creates_cycle
from neatlite.rng import Random

DISABLE_PROBABILITY = 0.75


def crossover(
    parent1: Genome,
    parent2: Genome,
    key: int,
    rng: Random,
    both_if_equal: bool = False,
    disable_probability: float = DISABLE_PROBABILITY,
    feed_forward: bool = True,
) -> Genome:
    """The child of two evaluated parents.

    Node genes are lined up by node key (a matching node from a random parent), connection
    genes by innovation number. Disjoint and excess genes come from the fitter parent (the
    first one if fitnesses are equal), or from both when ``both_if_equal`` and the fitnesses
    are equal (a gene of the second parent is then skipped if its pair is taken already or,
    in a feed-forward genome, would close a cycle). Each random choice draws its own number
    from ``rng`` when it is made (see ``inherit_connection``).

    Args:
        parent1: an evaluated genome (``fitness`` set).
        parent2: the other evaluated genome; it may be ``parent1`` itself.
        key: the child's genome id.
        rng: the run's generator.
        both_if_equal: the paper's option for parents of equal fitness.
        disable_probability: chance that a gene disabled in either parent stays disabled.
        feed_forward: refuse second-parent genes that would close a cycle.

    Implements: Stanley & Miikkulainen (2002), sec. 3.2, Fig. 4; sec. 4.1 (75 % rule).
    """
    if (parent2.fitness or 0.0) > (parent1.fitness or 0.0):
        parent1, parent2 = parent2, parent1
    child = Genome(key)
    by_innovation = {c.innovation: c for c in parent2.connections.values()}
    for gene in parent1.connections.values():
        match = by_innovation.get(gene.innovation)
        child.connections[gene.key] = inherit_connection(gene, match, rng, disable_probability)
    for k, node in parent1.nodes.items():
        other = parent2.nodes.get(k)
        if other is not None and rng.random() >= 0.5:  # a matching node from a random parent
            node = other
        child.nodes[k] = node.copy()
    if both_if_equal and parent1.fitness == parent2.fitness and parent1 is not parent2:
        _add_second_parent_genes(child, parent1, parent2, rng, disable_probability, feed_forward)
    return child


def inherit_connection(
    gene: ConnectionGene,
    match: ConnectionGene | None,
    rng: Random,
    disable_probability: float = DISABLE_PROBABILITY,
) -> ConnectionGene:
    """The child's copy of the fitter parent's ``gene``, given the other parent's ``match``.

    A matching gene (same innovation number) comes from either parent with probability 1/2;
    a disjoint or excess one (``match`` is None) from the fitter parent. If the gene is
    disabled in either parent, the child's copy is disabled with ``disable_probability``.
    One random number is drawn per decision: none for an enabled disjoint gene.

    Implements: Stanley & Miikkulainen (2002), sec. 3.2, Fig. 4; sec. 4.1 (75 % rule).
    """
    source = gene
    if match is not None and rng.random() >= 0.5:
        source = match
    enabled = gene.enabled and (match is None or match.enabled)
    if not enabled:
        enabled = rng.random() >= disable_probability
    return ConnectionGene(gene.key, source.weight, enabled, source.innovation)


def _add_second_parent_genes(
    child: Genome,
    parent1: Genome,
    parent2: Genome,
    rng: Random,
    disable_probability: float,
    feed_forward: bool,
) -> None:
    """Add parent2's disjoint and excess genes (parents of equal fitness, ``both_if_equal``)."""
    own = {c.innovation for c in parent1.connections.values()}
    extra = [c for c in parent2.connections.values() if c.innovation not in own]
    for k, node in parent2.nodes.items():
        if k not in child.nodes:
            child.nodes[k] = node.copy()
    for gene in extra:
        if gene.key in child.connections:
            continue
        if feed_forward and creates_cycle(child.connections, gene.key):
            continue
        enabled = gene.enabled or rng.random() >= disable_probability
        child.connections[gene.key] = ConnectionGene(
            gene.key, gene.weight, enabled, gene.innovation
        )
