"""Stagnation: species whose fitness has not improved for max_stagnation generations die.

A species' fitness is species_fitness_func (max, min, mean or median) of its members'
fitnesses. It counts as improved when that value exceeds every earlier one of the species.
A species is stagnant when ``generation - last_improved >= max_stagnation``, except that the
``species_elitism`` best species (by this generation's species fitness) are always kept.

Implements: Stanley & Miikkulainen (2002), sec. 4.1 ("if the maximum fitness of a species did
not improve in 15 generations, the networks in the stagnant species were not allowed to
reproduce"), with neat-python's species_fitness_func and species_elitism keys.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable

from neatlite.config import StagnationSection
from neatlite.species import Species

SPECIES_FITNESS: dict[str, Callable[[list[float]], float]] = {
    "max": max,
    "min": min,
    "mean": statistics.fmean,
    "median": statistics.median,
}


def update_stagnation(
    species: dict[int, Species], generation: int, section: StagnationSection
) -> list[tuple[int, Species, bool]]:
    """Record each species' fitness and decide which species are stagnant.

    Returns:
        ``(species id, species, is_stagnant)`` for every species, worst species fitness first.

    Implements: Stanley & Miikkulainen (2002), sec. 4.1 (stagnant species stop reproducing), with
    neat-python's species_elitism.
    """
    func = SPECIES_FITNESS[section.species_fitness_func]
    for s in species.values():
        previous_best = max(s.fitness_history) if s.fitness_history else None
        s.fitness = float(func(s.get_fitnesses()))
        s.fitness_history.append(s.fitness)
        s.adjusted_fitness = None
        if previous_best is None or s.fitness > previous_best:
            s.last_improved = generation
    ranked = sorted(species.items(), key=lambda item: (item[1].fitness, -item[0]))
    # the species_elitism best; an empty slice when species_elitism is 0
    protected = {sid for sid, _ in ranked[len(ranked) - section.species_elitism :]}
    return [
        (sid, s, sid not in protected and generation - s.last_improved >= section.max_stagnation)
        for sid, s in ranked
    ]
