"""Reproduction: from evaluated species to the next generation, in four named steps.

1. ``adjusted_fitness``: explicit fitness sharing. Each genome's fitness is divided by its
   species' size, so a species' total is its mean fitness (sec. 3.3, eq. 2); it is shifted and
   scaled by the population's fitness range so negative fitnesses work too.
2. ``spawn_counts``: offspring per species in proportion to that total, at least
   ``max(min_species_size, elitism)`` each, summing exactly to pop_size.
3. ``choose_parents``: parents drawn uniformly from the ``parent_pool``, the best
   ``survival_threshold`` fraction of a species (at least two members, or the single
   member): two (``select_parents``), of which the second comes from another species with
   ``interspecies_mating_rate`` (``select_interspecies_mate``), or, with
   ``mutate_only_fraction``, one (``select_parent``).
4. ``make_offspring``: crossover of the two parents, then mutation; or ``mutate_copy``: a
   mutated copy of the single parent.

The best ``elitism`` members of each species are copied unchanged (same genome id); with the
extension key ``elitism_min_species_size`` only in species at least that large (the paper:
the champion of each species of more than five networks, sec. 4.1).
Stagnant species (see ``stagnation``) get no offspring at all.

Implements: Stanley & Miikkulainen (2002), sec. 3.3 (explicit fitness sharing, eq. 2;
offspring proportional to summed adjusted fitness; the lowest-performing members eliminated)
and sec. 4.1 (species champions copied unchanged; 25 % of offspring from mutation without
crossover; interspecies mating rate 0.001).
"""

from __future__ import annotations

import math

from neatlite.config import Config, ReproductionSection
from neatlite.crossover import crossover
from neatlite.genome import Genome, fitness_of
from neatlite.innovation import InnovationTracker
from neatlite.mutation import mutate
from neatlite.rng import Random
from neatlite.species import Species, SpeciesSet
from neatlite.stagnation import update_stagnation


def adjusted_fitness(species: list[Species]) -> list[float]:
    """Each species' summed shared fitness, normalised to [0, 1] by the fitness range.

    ``Σ_i f_i / |S|`` is the species' mean fitness; subtracting the population's minimum
    fitness and dividing by ``max(1, max - min)`` keeps it non-negative.

    Implements: Stanley & Miikkulainen (2002), sec. 3.3, eq. 2 (explicit fitness sharing).
    """
    per_species = [s.get_fitnesses() for s in species]
    fitnesses = [f for values in per_species for f in values]
    low = min(fitnesses)
    spread = max(1.0, max(fitnesses) - low)
    result = []
    for s, values in zip(species, per_species, strict=True):
        s.adjusted_fitness = (math.fsum(values) / len(values) - low) / spread
        result.append(s.adjusted_fitness)
    return result


def spawn_counts(adjusted: list[float], pop_size: int, minimum: int) -> list[int]:
    """Offspring per species: proportional to ``adjusted``, each >= ``minimum``, sum pop_size.

    Every species first gets ``minimum``; the remaining places are shared in proportion to
    adjusted fitness (equally if all are 0) by largest remainders, ties to the earlier species.
    When there are too many species for every one to get ``minimum`` within pop_size, only
    the ``pop_size // minimum`` species of highest adjusted fitness reproduce (the others get 0
    and die out), so the population keeps exactly pop_size. (neat-python stops the run with
    an error in that case.)

    Raises:
        ValueError: ``minimum > pop_size``: not even one species fits (``Config`` refuses
            such settings when it is built).

    Implements: Stanley & Miikkulainen (2002), sec. 3.3 (offspring in proportion to the species'
    summed adjusted fitness), with min_species_size.
    """
    if minimum > pop_size:
        raise ValueError(f"a species minimum of {minimum} does not fit in pop_size {pop_size}")
    n = len(adjusted)
    if n * minimum > pop_size:
        keep = pop_size // minimum
        best = sorted(range(n), key=lambda i: (-adjusted[i], i))[:keep]
        counts = [0] * n
        kept = spawn_counts([adjusted[i] for i in sorted(best)], pop_size, minimum)
        for i, c in zip(sorted(best), kept, strict=True):
            counts[i] = c
        return counts
    free = pop_size - n * minimum
    total = math.fsum(adjusted)
    shares = [a / total * free for a in adjusted] if total > 0 else [free / n] * n
    counts = [math.floor(s) for s in shares]
    order = sorted(range(n), key=lambda i: (-(shares[i] - counts[i]), i))
    for i in order[: free - sum(counts)]:
        counts[i] += 1
    return [c + minimum for c in counts]


def parent_pool(ranked: list[Genome], survival_threshold: float) -> list[Genome]:
    """The members of a ranked species allowed to reproduce: the best fraction, at least two.

    Implements: Stanley & Miikkulainen (2002), sec. 3.3 (the lowest-performing members are
    eliminated), with survival_threshold.
    """
    cutoff = min(len(ranked), max(2, math.ceil(survival_threshold * len(ranked))))
    return ranked[:cutoff]


def select_parents(
    ranked: list[Genome], survival_threshold: float, rng: Random
) -> tuple[Genome, Genome]:
    """Two parents (possibly the same genome) from the best part of a ranked species.

    Implements: Stanley & Miikkulainen (2002), sec. 3.3 (the lowest-performing members are
    eliminated), with survival_threshold.
    """
    pool = parent_pool(ranked, survival_threshold)
    r1, r2 = rng.random(2).tolist()
    return pool[int(r1 * len(pool))], pool[int(r2 * len(pool))]


def select_parent(ranked: list[Genome], survival_threshold: float, rng: Random) -> Genome:
    """One parent from the best part of a ranked species (for a mutation-only child).

    Implements: Stanley & Miikkulainen (2002), sec. 3.3 and 4.1 (the parent of an offspring
    that "resulted from mutation without crossover").
    """
    pool = parent_pool(ranked, survival_threshold)
    return pool[int(rng.random() * len(pool))]


def select_interspecies_mate(
    other_species: list[list[Genome]], survival_threshold: float, rng: Random
) -> Genome:
    """A mate from another species: a uniformly drawn species, then a member of its pool.

    Args:
        other_species: the ranked members of every other surviving species (not empty).
        survival_threshold: as for ``select_parents``, applied to the chosen species.
        rng: the run's generator.

    The paper gives only the rate; drawing the species uniformly and the mate from its
    parent pool is neatlite's choice.

    Implements: Stanley & Miikkulainen (2002), sec. 4.1 (interspecies mating).
    """
    ranked = other_species[int(rng.random() * len(other_species))]
    return select_parent(ranked, survival_threshold, rng)


def choose_parents(
    ranked: list[Genome],
    others: list[list[Genome]],
    rc: ReproductionSection,
    rng: Random,
) -> tuple[Genome] | tuple[Genome, Genome]:
    """The parents of one child: one (mutation only) or two (crossover).

    With probability ``rc.mutate_only_fraction`` a single parent from the species' pool;
    otherwise two, the second of which comes from another surviving species (``others``, the
    ranked members of each) with probability ``rc.interspecies_mating_rate``. A rate of 0
    draws no random number, so the defaults give exactly the runs of a neatlite without these
    two settings (and neat-python's scheme: crossover within the species only).

    Implements: Stanley & Miikkulainen (2002), sec. 4.1 ("25% of offspring resulted from
    mutation without crossover"; "the interspecies mating rate was 0.001").
    """
    survival = rc.survival_threshold
    if rc.mutate_only_fraction > 0.0 and rng.random() < rc.mutate_only_fraction:
        return (select_parent(ranked, survival, rng),)
    first, second = select_parents(ranked, survival, rng)
    if others and rc.interspecies_mating_rate > 0.0:
        if rng.random() < rc.interspecies_mating_rate:
            second = select_interspecies_mate(others, survival, rng)
    return first, second


def make_offspring(
    parents: tuple[Genome, Genome],
    key: int,
    config: Config,
    rng: Random,
    tracker: InnovationTracker,
) -> Genome:
    """Crossover then mutation: one child of the next generation.

    Implements: Stanley & Miikkulainen (2002), sec. 3.2 and 3.1 (crossover, then mutation).
    """
    gc = config.genome
    child = crossover(
        parents[0],
        parents[1],
        key,
        rng,
        both_if_equal=config.reproduction.crossover_both_if_equal,
        feed_forward=gc.feed_forward,
    )
    mutate(child, gc, rng, tracker)
    return child


def mutate_copy(
    parent: Genome,
    key: int,
    config: Config,
    rng: Random,
    tracker: InnovationTracker,
) -> Genome:
    """A child without crossover: a gene-by-gene copy of ``parent`` under ``key``, mutated.

    The parent itself is left untouched (it may be an elite of the next generation too).
    Unlike crossing a genome with itself, no disabled gene is re-enabled by the 75 % rule.

    Implements: Stanley & Miikkulainen (2002), sec. 4.1 ("25% of offspring resulted from
    mutation without crossover").
    """
    child = parent.copy(key)
    child.fitness = None
    mutate(child, config.genome, rng, tracker)
    return child


def _rank_key(genome: Genome) -> tuple[float, int]:
    """Best fitness first, then the smaller genome key (a deterministic order)."""
    return -fitness_of(genome), genome.key


class Reproduction:
    """Creates genomes: the first generation, and each next one from the species.

    Args:
        config: the run's config.
        reporters: a ReporterSet told about stagnant species (or ``None``).
        next_genome_key: the first genome id to give out.

    Implements: the reproduction phase of the NEAT loop (sec. 3.3), in named steps.
    """

    def __init__(self, config: Config, reporters=None, next_genome_key: int = 1) -> None:
        self.config = config
        self.reporters = reporters
        self.next_genome_key = next_genome_key

    def _new_key(self) -> int:
        key = self.next_genome_key
        self.next_genome_key += 1
        return key

    def create_new(self, n: int, rng: Random, tracker: InnovationTracker) -> dict[int, Genome]:
        """``n`` new genomes of the initial topology.

        Implements: Stanley & Miikkulainen (2002), sec. 3.4 (start from a uniform, minimal
        population).
        """
        tracker.start_generation()
        genomes = {}
        for _ in range(n):
            key = self._new_key()
            genomes[key] = Genome.create(key, self.config.genome, rng, tracker)
        return genomes

    def reproduce(
        self,
        species_set: SpeciesSet,
        generation: int,
        rng: Random,
        tracker: InnovationTracker,
    ) -> dict[int, Genome]:
        """The next generation (empty if every species is stagnant).

        Stagnant species are removed from ``species_set``; the survivors keep their
        (now old) members until the next ``speciate``.
        """
        tracker.start_generation()
        survivors = []
        for sid, s, stagnant in update_stagnation(
            species_set.species, generation, self.config.stagnation
        ):
            if stagnant:
                if self.reporters is not None:
                    self.reporters.species_stagnant(sid, s)
                del species_set.species[sid]
            else:
                survivors.append(s)
        if not survivors:
            return {}
        survivors.sort(key=lambda s: s.key)
        rc = self.config.reproduction
        minimum = max(rc.min_species_size, rc.elitism)
        counts = spawn_counts(adjusted_fitness(survivors), self.config.neat.pop_size, minimum)
        ranked = [sorted(s.members.values(), key=_rank_key) for s in survivors]
        new_population: dict[int, Genome] = {}
        for index, count in enumerate(counts):
            others = ranked[:index] + ranked[index + 1 :]
            self._reproduce_species(ranked[index], others, count, new_population, rng, tracker)
        return new_population

    def _reproduce_species(
        self,
        ranked: list[Genome],
        others: list[list[Genome]],
        count: int,
        out: dict[int, Genome],
        rng: Random,
        tracker: InnovationTracker,
    ) -> None:
        """Elites of a ranked species plus ``count - elites`` children, added to ``out``.

        ``others`` holds the ranked members of the other surviving species (interspecies
        mates).
        """
        rc = self.config.reproduction
        elitism = rc.elitism if len(ranked) >= rc.elitism_min_species_size else 0
        elites = ranked[: min(elitism, count)]
        for genome in elites:
            out[genome.key] = genome
        for _ in range(count - len(elites)):
            key = self._new_key()
            out[key] = self._make_child(ranked, others, key, rng, tracker)

    def _make_child(
        self,
        ranked: list[Genome],
        others: list[list[Genome]],
        key: int,
        rng: Random,
        tracker: InnovationTracker,
    ) -> Genome:
        """One child: a mutated copy of one parent, or a crossover of two, then mutated."""
        parents = choose_parents(ranked, others, self.config.reproduction, rng)
        if len(parents) == 1:
            return mutate_copy(parents[0], key, self.config, rng, tracker)
        return make_offspring(parents, key, self.config, rng, tracker)
