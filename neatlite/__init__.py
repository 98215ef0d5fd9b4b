"""neatlite: NEAT (Stanley & Miikkulainen 2002) written from scratch, neat-python compatible.

Quick start (the neat-python way)::

    import neatlite
    config = neatlite.Config.from_file("xor.ini")
    population = neatlite.Population(config, seed=1)
    population.add_reporter(neatlite.StdOutReporter(True))
    winner = population.run(eval_genomes, 300)

Where each mechanism lives: genes.py, genome.py, innovation.py, mutation.py, crossover.py,
distance.py, species.py, stagnation.py, reproduction.py, population.py, reporting.py,
checkpoint.py, parallel.py, config.py (+ config_rules.py), presets.py; phenotypes in nn/,
drawing in visualize.py (imported on demand: ``import neatlite.visualize``).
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
