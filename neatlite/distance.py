"""Compatibility distance δ between two genomes: the NEAT paper's and neat-python's.

Two formulas, and the rule that picks one:

* **NEAT paper, eq. 1** (``paper_distance``): connection genes lined up by innovation number,
  ``δ = c1·E/N + c2·D/N + c3·W̄`` with E excess genes (beyond the other genome's highest
  innovation number), D disjoint genes, W̄ the mean weight difference of matching genes
  (disabled ones included) and N the gene count of the larger genome, taken as 1 when that
  genome has fewer than ``small_genome_size`` (20) genes, as sec. 3.3 allows. Node genes do not
  enter.
* **neat-python** (``neat_python_distance``), the meaning its INI keys have: genes lined up by
  *key* (node id, ``(in, out)`` pair), excess and disjoint not told apart, node genes counted
  too::

      δ = [cw·Σ_matching nodes d(n1, n2) + cd·(non-matching nodes)] / max(#nodes)
        + [cw·Σ_matching conns d(c1, c2) + cd·(non-matching conns)] / max(#conns)

  with ``d(n1, n2) = |Δbias| + |Δresponse| + [activations differ] + [aggregations differ]``,
  ``d(c1, c2) = |Δweight| + [enable bits differ]``, cd = compatibility_disjoint_coefficient,
  cw = compatibility_weight_coefficient, and always normalised by the larger size.

Rule: a config whose ``[DefaultGenome]`` has ``compatibility_excess_coefficient`` (a neatlite
extension) uses eq. 1 with c1 = that key, c2 = compatibility_disjoint_coefficient,
c3 = compatibility_weight_coefficient. Without it (every neat-python file) the neat-python
formula applies, so a neat-python INI means what it meant there.

Implements: Stanley & Miikkulainen (2002), sec. 3.3, eq. 1 (and N = 1 for small
genomes); neat-python's genomic distance (its documented meaning, not its code).
"""

from __future__ import annotations

from neatlite.config import GenomeSection
from neatlite.genes import ConnectionGene, NodeGene
from neatlite.genome import Genome

Pair = tuple[int, int]

SMALL_GENOME_SIZE = 20


def paper_distance(
    genome1: Genome,
    genome2: Genome,
    c1: float,
    c2: float,
    c3: float,
    small_genome_size: int = SMALL_GENOME_SIZE,
) -> float:
    """δ = c1·E/N + c2·D/N + c3·W̄ over connection genes aligned by innovation number.

    Implements: Stanley & Miikkulainen (2002), sec. 3.3, eq. 1.
    """
    w1 = {c.innovation: c.weight for c in genome1.connections.values()}
    w2 = {c.innovation: c.weight for c in genome2.connections.values()}
    if not w1 and not w2:
        return 0.0
    max1 = max(w1, default=-1)
    max2 = max(w2, default=-1)
    matching, weight_diff, excess, disjoint = 0, 0.0, 0, 0
    for innovation, weight in w1.items():
        other = w2.get(innovation)
        if other is not None:
            matching += 1
            weight_diff += abs(weight - other)
        elif innovation > max2:
            excess += 1
        else:
            disjoint += 1
    for innovation in w2:
        if innovation not in w1:
            if innovation > max1:
                excess += 1
            else:
                disjoint += 1
    larger = max(len(w1), len(w2))
    n = 1.0 if larger < small_genome_size else float(larger)
    mean_weight_diff = weight_diff / matching if matching else 0.0
    return c1 * excess / n + c2 * disjoint / n + c3 * mean_weight_diff


def neat_python_distance(genome1: Genome, genome2: Genome, cd: float, cw: float) -> float:
    """neat-python's δ: node part plus connection part, genes lined up by key.

    Implements: the genomic distance that neat-python's compatibility_disjoint_coefficient
    and compatibility_weight_coefficient keys mean.
    """
    return _node_distance(genome1.nodes, genome2.nodes, cd, cw) + _connection_distance(
        genome1.connections, genome2.connections, cd, cw
    )


def _node_distance(
    nodes1: dict[int, NodeGene], nodes2: dict[int, NodeGene], cd: float, cw: float
) -> float:
    """The node part: ``[cw·Σ d(n1, n2) + cd·(non-matching)] / max(#nodes)``.

    One flat loop over the smaller genome (speciation calls this thousands of times per
    generation).
    """
    n1, n2 = len(nodes1), len(nodes2)
    if not (n1 or n2):
        return 0.0
    if n1 > n2:
        nodes1, nodes2 = nodes2, nodes1
    total, matching = 0.0, 0
    for key, a in nodes1.items():
        b = nodes2.get(key)
        if b is not None:
            matching += 1
            total += abs(a.bias - b.bias) + abs(a.response - b.response)
            if a.activation != b.activation:
                total += 1.0
            if a.aggregation != b.aggregation:
                total += 1.0
    return (cw * total + cd * (n1 + n2 - 2 * matching)) / max(n1, n2)


def _connection_distance(
    conns1: dict[Pair, ConnectionGene], conns2: dict[Pair, ConnectionGene], cd: float, cw: float
) -> float:
    """The connection part: ``[cw·Σ d(c1, c2) + cd·(non-matching)] / max(#connections)``."""
    c1, c2 = len(conns1), len(conns2)
    if not (c1 or c2):
        return 0.0
    if c1 > c2:
        conns1, conns2 = conns2, conns1
    total, matching = 0.0, 0
    for key, a in conns1.items():
        b = conns2.get(key)
        if b is not None:
            matching += 1
            total += abs(a.weight - b.weight)
            if a.enabled != b.enabled:
                total += 1.0
    return (cw * total + cd * (c1 + c2 - 2 * matching)) / max(c1, c2)


def compatibility_distance(genome1: Genome, genome2: Genome, gc: GenomeSection) -> float:
    """δ by the rule in the module docstring: eq. 1 iff compatibility_excess_coefficient is set.

    Implements: Stanley & Miikkulainen (2002), sec. 3.3, eq. 1, or neat-python's variant.
    """
    if gc.compatibility_excess_coefficient is not None:
        return paper_distance(
            genome1,
            genome2,
            gc.compatibility_excess_coefficient,
            gc.compatibility_disjoint_coefficient,
            gc.compatibility_weight_coefficient,
        )
    return neat_python_distance(
        genome1, genome2, gc.compatibility_disjoint_coefficient, gc.compatibility_weight_coefficient
    )
