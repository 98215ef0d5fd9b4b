"""neatlite: NEAT (Stanley & Miikkulainen 2002) written from scratch, neat-python compatible.

Quick start (the neat-python way)::

    import neatlite
    config = neatlite.Config.from_file("xor.ini")
    population = neatlite.Population(config, seed=1)
    population.add_reporter(neatlite.StdOutReporter(True))
    winner = population.run(eval_genomes, 300)

Where each mechanism lives: genes.py, genome.py, innovation.py, mutation.py (+ attributes.py),
crossover.py, distance.py, species.py, stagnation.py, reproduction.py, population.py (+ rng.py),
reporting.py, checkpoint.py, parallel.py, config.py (+ config_rules.py), presets.py; graph
algorithms in graphs.py; size limits in limits.py; file writing and reading in fileio.py (+
records.py for typed JSON fields); errors in errors.py; phenotypes in nn/, drawing in
visualize.py (imported on demand: ``import neatlite.visualize``).

Guarantees: all randomness goes through the Population's one ``numpy.random.Generator``, so
the same config and seed give the same run bit for bit, a checkpointed-and-restored run ends
exactly where the uninterrupted run ends, and a ParallelEvaluator run equals the serial run.

Where neatlite differs from neat-python (same INI files, same meanings otherwise):

* unknown keys are errors in every section, with the closest valid key suggested; missing
  keys take documented defaults (a missing *section* is an error, as there); omitting
  single_structural_mutation means false;
* when more species survive than pop_size // max(min_species_size, elitism), neat-python stops
  with an error; here only the fittest that many species reproduce (pop_size is kept);
* run state (innovation tracker, node ids, generator) lives on the Population, not the config;
* the same structural mutation in one generation really gets the same innovation number and
  node id (sec. 3.2 of the paper); the 75 % disable rule is 75 %, not 87.5 %;
* crossover aligns connection genes by innovation number (the paper), not by key;
* checkpoints are gzip JSON (no pickle, no reporters) holding the exact generator state;
* ``compatibility_excess_coefficient`` (an extension key) switches δ to the paper's eq. 1;
* add node splits only enabled connections (``node_add_splits_disabled = True``, an extension
  key, splits any connection gene as neat-python does).

Where neatlite differs from the paper (Stanley & Miikkulainen 2002) by default, for neat-python
compatibility: genomes join the *closest* compatible species (not the first, unless
``species_assignment = first``); fitness sharing is normalised by the population's fitness range
so negative fitnesses work; by default every offspring comes from crossover within its species
(possibly of a genome with itself), as in neat-python: the paper's 25 % mutation-only offspring
and interspecies mating rate 0.001 are the extension keys ``mutate_only_fraction`` and
``interspecies_mating_rate`` (on in ``paper_sec41()``); deletion mutations exist (off in
``paper_sec41()``).
"""

from neatlite.checkpoint import Checkpointer, restore_checkpoint, save_checkpoint
from neatlite.config import (
    Config,
    GenomeSection,
    NeatSection,
    ReproductionSection,
    SpeciesSetSection,
    StagnationSection,
)
from neatlite.errors import (
    CheckpointError,
    CompleteExtinctionError,
    ConfigError,
    FitnessError,
    GenomeError,
    GenomeFileError,
)
from neatlite.genes import ConnectionGene, NodeGene
from neatlite.genome import Genome
from neatlite.innovation import InnovationTracker
from neatlite.nn import BatchNetwork, FeedForwardNetwork
from neatlite.parallel import ParallelEvaluator
from neatlite.population import Population, PopulationState
from neatlite.presets import paper_sec41, study_table2
from neatlite.reporting import BaseReporter, ReporterSet, StatisticsReporter, StdOutReporter
from neatlite.species import Species, SpeciesSet

__all__ = [
    "BaseReporter",
    "BatchNetwork",
    "CheckpointError",
    "Checkpointer",
    "CompleteExtinctionError",
    "Config",
    "ConfigError",
    "ConnectionGene",
    "FeedForwardNetwork",
    "FitnessError",
    "Genome",
    "GenomeError",
    "GenomeFileError",
    "GenomeSection",
    "InnovationTracker",
    "NeatSection",
    "NodeGene",
    "ParallelEvaluator",
    "Population",
    "PopulationState",
    "ReporterSet",
    "ReproductionSection",
    "Species",
    "SpeciesSet",
    "SpeciesSetSection",
    "StagnationSection",
    "StatisticsReporter",
    "StdOutReporter",
    "paper_sec41",
    "restore_checkpoint",
    "save_checkpoint",
    "study_table2",
]


def __getattr__(name: str):
    """``neatlite.visualize`` on first use, so that ``import neatlite`` needs no matplotlib."""
    if name == "visualize":
        import importlib

        return importlib.import_module("neatlite.visualize")
    raise AttributeError(f"module 'neatlite' has no attribute {name!r}")
