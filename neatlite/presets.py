"""Ready-made configs: the study's Table II and the NEAT paper's sec. 4.1 settings.

``study_table2()`` and ``paper_sec41()`` return frozen ``Config`` objects; pass keyword
overrides per section, e.g. ``study_table2(neat={"pop_size": 50})``. Each docstring says which
values come from the source and which are neatlite's choices where the source is silent.

Implements: the study, Table II (NEAT hyper-parameters); Stanley & Miikkulainen (2002),
sec. 4.1 (parameter settings).
"""

from __future__ import annotations

from neatlite.config import (
    Config,
    GenomeSection,
    NeatSection,
    ReproductionSection,
    SpeciesSetSection,
    StagnationSection,
)


def study_table2(num_inputs: int = 5, num_outputs: int = 6, **overrides: dict) -> Config:
    """The study's NEAT settings (Table II); run it for 100 generations.

    From Table II: population 200, node add/remove 0.2, connection add/remove 0.5,
    activation mutation 0.02, max stagnation 10, species elitism 1, elitism 2, species
    fitness max, tanh activation (neat-python's tanh(2.5 z)) as the default of every node.
    Not in Table II, and the same as the application's ``study/presets/neat_paper.ini``: the
    activation mutation may choose tanh, sigmoid, relu or identity (with tanh alone the 0.02
    would do nothing); ``no_fitness_termination`` so a run always lasts its generation
    budget; and, from the pygame car tutorial's neat-python config that the study's setup
    descends from, compatibility threshold 2.0 (coefficients 1.0 / 0.5), weight and bias
    mutate 0.8 / 0.7 (power 0.5, replace 0.1), survival threshold 0.2, min species size 2,
    full initial connection. Inputs 5 (radars), outputs 6 (the study's six actions) by default.

    Implements: the study, Table II.
    """
    base = Config(
        neat=NeatSection(
            pop_size=200,
            fitness_criterion="max",
            fitness_threshold=1e8,
            reset_on_extinction=False,
            no_fitness_termination=True,
        ),
        genome=GenomeSection(
            num_inputs=num_inputs,
            num_outputs=num_outputs,
            num_hidden=0,
            node_add_prob=0.2,
            node_delete_prob=0.2,
            conn_add_prob=0.5,
            conn_delete_prob=0.5,
            activation_default="tanh",
            activation_options=("tanh", "sigmoid", "relu", "identity"),
            activation_mutate_rate=0.02,
            initial_connection="full",
        ),
        species_set=SpeciesSetSection(compatibility_threshold=2.0),
        stagnation=StagnationSection(
            species_fitness_func="max", max_stagnation=10, species_elitism=1
        ),
        reproduction=ReproductionSection(elitism=2, survival_threshold=0.2, min_species_size=2),
    )
    return base.replace(**overrides) if overrides else base


def paper_sec41(num_inputs: int = 2, num_outputs: int = 1, **overrides: dict) -> Config:
    """The NEAT paper's settings (sec. 4.1), mapped onto config keys; XOR-sized by default.

    From sec. 4.1: population 150; δ = 1.0·E/N + 1.0·D/N + 0.4·W̄ (eq. 1, selected by
    compatibility_excess_coefficient) with δt = 3.0; each genome joins the first compatible
    species (sec. 3.3, the extension key species_assignment = first); stagnation after 15
    generations; species champions copied unchanged (elitism 1); 80 % of offspring get
    weight mutations, each weight perturbed with 90 % and replaced with 10 %, i.e. per
    connection weight_mutate_rate 0.72 and weight_replace_rate 0.08 (biases alike: the
    paper's bias is an input weight); add node 0.03, add link 0.05, no deletions; the
    steepened sigmoid
    ``neat_sigmoid`` 1/(1+e^(-4.9x)); fitness threshold 3.9 of 4 (the paper's XOR fitness is
    (4 - Σ|error|)^2; use a threshold that fits your fitness function); 25 % of offspring
    from mutation without crossover and interspecies mating 0.001 (the neatlite extension
    keys mutate_only_fraction and interspecies_mating_rate). ``to_ini()`` of this preset
    does not load in neat-python, whose [DefaultSpeciesSet] and [DefaultReproduction] reject
    unknown keys.
    Not representable with these keys: the champion rule's "more than five members" (here
    every species keeps its champion).

    Implements: Stanley & Miikkulainen (2002), sec. 4.1 (and sec. 3.3's first-match rule).
    """
    base = Config(
        neat=NeatSection(pop_size=150, fitness_criterion="max", fitness_threshold=3.9),
        genome=GenomeSection(
            num_inputs=num_inputs,
            num_outputs=num_outputs,
            num_hidden=0,
            compatibility_excess_coefficient=1.0,
            compatibility_disjoint_coefficient=1.0,
            compatibility_weight_coefficient=0.4,
            node_add_prob=0.03,
            node_delete_prob=0.0,
            conn_add_prob=0.05,
            conn_delete_prob=0.0,
            activation_default="neat_sigmoid",
            activation_options=("neat_sigmoid",),
            weight_mutate_rate=0.72,
            weight_replace_rate=0.08,
            weight_mutate_power=0.5,
            bias_mutate_rate=0.72,
            bias_replace_rate=0.08,
            bias_mutate_power=0.5,
            initial_connection="full",
        ),
        species_set=SpeciesSetSection(compatibility_threshold=3.0, species_assignment="first"),
        stagnation=StagnationSection(species_fitness_func="max", max_stagnation=15),
        reproduction=ReproductionSection(
            elitism=1,
            survival_threshold=0.2,
            min_species_size=1,
            mutate_only_fraction=0.25,
            interspecies_mating_rate=0.001,
            elitism_min_species_size=6,
        ),
    )
    return base.replace(**overrides) if overrides else base


PRESETS = {"study_table2": study_table2, "paper_sec41": paper_sec41}
