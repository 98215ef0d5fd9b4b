"""Speciation: genomes grouped by compatibility distance to each species' representative.

Every genome is compared with the representatives of the existing species (carried over
from the previous generation, or the founder of a species new in this generation) and joins
one whose distance is below the compatibility threshold δt; if none is that close it founds a
new species and represents it. Which compatible species it joins is the config key
``[DefaultSpeciesSet] species_assignment``:

* ``closest`` (the default, neat-python's rule): the species whose representative is nearest
  (the first in key order on a tie). The result does not depend on the order of species.
* ``first`` (the NEAT paper's rule, sec. 3.3: a genome goes to the first species whose
  representative it is compatible with, so species do not overlap): species are scanned
  in the order of their keys, which is the order in which they were founded (species
  founded earlier in the same generation included), and the genome joins the first one
  within δt.

Species left empty disappear. Each species' representative for the next generation is its
member closest to its old representative, so a species drifts smoothly; the paper (sec. 3.3)
takes a random member of the previous generation's species instead.

Optionally (``target_num_species``) δt moves by ``compatibility_threshold_step``
per generation toward that number of species; the moving threshold is run state and lives
here, on the SpeciesSet that the Population owns.

Implements: Stanley & Miikkulainen (2002), sec. 3.3 (speciation by compatibility with
species representatives from the previous generation), with first-match (the paper) or
closest-match (neat-python) assignment. The adaptive threshold is a widespread NEAT
extension, not part of the 2002 paper; it is off unless target_num_species is set.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from neatlite.config import GenomeSection, SpeciesSetSection
from neatlite.distance import compatibility_distance
from neatlite.genome import Genome, fitness_of

Representatives = list[tuple[int, Genome]]  # (species id, representative), in key order


def closest_species(
    genome: Genome, reps: Representatives, threshold: float, gc: GenomeSection
) -> tuple[int | None, float]:
    """The species whose representative is nearest to ``genome``, if nearer than ``threshold``.

    Args:
        genome: the genome to place.
        reps: ``(species id, representative)`` pairs in key order.
        threshold: the compatibility threshold δt; only distances below it count.
        gc: the genome config (chooses the distance, see ``neatlite.distance``).

    Returns:
        ``(species id, distance)``, the first in ``reps`` on a tie, or ``(None, threshold)``
        when no representative is within δt.

    Implements: neat-python's closest-match rule for Stanley & Miikkulainen (2002), sec. 3.3.
    """
    best_sid, best_d = None, threshold
    for sid, rep in reps:
        d = compatibility_distance(rep, genome, gc)
        if d < best_d:
            best_sid, best_d = sid, d
    return best_sid, best_d


def first_species(
    genome: Genome, reps: Representatives, threshold: float, gc: GenomeSection
) -> tuple[int | None, float]:
    """The first species in ``reps`` (key order) whose representative is within ``threshold``.

    Args and Returns: as ``closest_species``; no distance after the first match is computed.

    Implements: Stanley & Miikkulainen (2002), sec. 3.3 (a genome joins the first species
    whose representative it is compatible with).
    """
    for sid, rep in reps:
        d = compatibility_distance(rep, genome, gc)
        if d < threshold:
            return sid, d
    return None, threshold


#: ``[DefaultSpeciesSet] species_assignment`` value -> the rule that picks a genome's species.
ASSIGNMENT_RULES = {"closest": closest_species, "first": first_species}


@dataclass
class Species:
    """One species: its members this generation and its history.

    Attributes:
        key: species id.
        created: generation in which it was founded.
        last_improved: last generation its species fitness rose above all earlier values.
        representative: the genome new genomes are compared with.
        members: this generation's members by genome id.
        fitness: species fitness this generation (set by stagnation).
        adjusted_fitness: share of offspring weight (set by reproduction).
        fitness_history: species fitness of every generation it lived.

    Implements: Stanley & Miikkulainen (2002), sec. 3.3 (a species and its representative).
    """

    key: int
    created: int
    last_improved: int
    representative: Genome
    members: dict[int, Genome] = field(default_factory=dict)
    fitness: float | None = None
    adjusted_fitness: float | None = None
    fitness_history: list[float] = field(default_factory=list)

    def get_fitnesses(self) -> list[float]:
        """Members' fitnesses, in member order (every member must have been evaluated)."""
        return [fitness_of(g) for g in self.members.values()]


class SpeciesSet:
    """All species of a run, and the current compatibility threshold.

    Args:
        section: the ``[DefaultSpeciesSet]`` config.

    Implements: Stanley & Miikkulainen (2002), sec. 3.3.
    """

    def __init__(self, section: SpeciesSetSection) -> None:
        self.section = section
        self.threshold = section.compatibility_threshold
        self.species: dict[int, Species] = {}
        self.genome_to_species: dict[int, int] = {}
        self.next_key = 1

    def speciate(self, population: dict[int, Genome], generation: int, gc: GenomeSection) -> None:
        """Assign every genome of ``population`` to a species (see the module docstring).

        Implements: Stanley & Miikkulainen (2002), sec. 3.3 (speciation).
        """
        reps = [(sid, s.representative) for sid, s in sorted(self.species.items())]
        groups: dict[int, dict[int, Genome]] = {sid: {} for sid, _ in reps}
        closest: dict[int, tuple[float, int]] = {}  # species -> (distance to old rep, genome)
        choose = ASSIGNMENT_RULES[self.section.species_assignment]
        for gid, genome in population.items():
            sid, d = choose(genome, reps, self.threshold, gc)
            if sid is None:
                sid, d = self.next_key, 0.0
                self.next_key += 1
                self.species[sid] = Species(sid, generation, generation, genome)
                reps.append((sid, genome))
                groups[sid] = {}
            groups[sid][gid] = genome
            if sid not in closest or d < closest[sid][0]:
                closest[sid] = (d, gid)
        new_reps = {sid: population[gid] for sid, (_, gid) in closest.items()}
        self._settle(groups, new_reps)
        self._adapt_threshold()

    def _settle(self, groups: dict[int, dict[int, Genome]], reps: dict[int, Genome]) -> None:
        """Keep the non-empty species, store their members and representatives."""
        self.genome_to_species = {}
        for sid in list(self.species):
            members = groups.get(sid)
            if not members:
                del self.species[sid]
                continue
            s = self.species[sid]
            s.members = members
            s.representative = reps[sid]
            for gid in members:
                self.genome_to_species[gid] = sid

    def _adapt_threshold(self) -> None:
        """Move δt one step toward target_num_species, if a target is set."""
        target = self.section.target_num_species
        if target is None:
            return
        step = self.section.compatibility_threshold_step
        if len(self.species) > target:
            self.threshold += step
        elif len(self.species) < target:
            self.threshold = max(self.section.compatibility_threshold_min, self.threshold - step)

    def get_species_id(self, genome_id: int) -> int:
        """The species id of a genome of the current population."""
        return self.genome_to_species[genome_id]

    def get_species(self, genome_id: int) -> Species:
        """The species of a genome of the current population."""
        return self.species[self.genome_to_species[genome_id]]
