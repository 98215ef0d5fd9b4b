"""Configuration: one frozen dataclass per neat-python INI section, one field per INI key.

A neat-python INI file (sections ``[NEAT]``, ``[DefaultGenome]``, ``[DefaultSpeciesSet]``,
``[DefaultStagnation]``, ``[DefaultReproduction]``) loads unchanged with
``Config.from_file(path)`` and means the same thing. Every key neat-python 2.0 accepts is a
field here, spelled out literally (``grep weight_mutate_rate`` finds it). Differences from
neat-python, all deliberate:

* an unknown key is a ``ConfigError`` in *every* section (neat-python silently accepts typos in
  ``[DefaultGenome]``), naming section, key, value, the allowed keys and the closest match;
* every one of the five sections must be present (as in neat-python), but a missing key
  takes the documented default below instead of being an error, and
  ``single_structural_mutation`` defaults to *false* when omitted (in neat-python an omitted
  ``single_structural_mutation`` turns it on);
* a few neatlite extensions exist, marked "neatlite extension"; ``to_ini`` writes them only when
  they differ from their default, so a config that does not use them stays a valid
  neat-python file.

Configs are frozen: run state (innovation numbers, node ids, the random generator, the adapted
compatibility threshold) lives on the ``Population``, never here. Use
``dataclasses.replace`` or ``Config.replace`` to derive a changed config.

Implements: neat-python's INI configuration format (keys and meanings), without its code.
"""

from __future__ import annotations

import configparser
import dataclasses
import functools
import io
import os
from dataclasses import dataclass
from typing import Any

from neatlite import config_rules as rules
from neatlite.errors import ConfigError, FileReadError, close_matches
from neatlite.fileio import atomic_write_text, read_limited


@dataclass(frozen=True)
class NeatSection:
    """``[NEAT]``: population size and when a run stops."""

    pop_size: int = 150  #: genomes per generation.
    fitness_criterion: str = "max"  #: max, min or mean of the fitnesses, compared to threshold.
    fitness_threshold: float = 3.9  #: the run stops once fitness_criterion(fitnesses) >= this.
    reset_on_extinction: bool = False  #: on total extinction start afresh instead of raising.
    no_fitness_termination: bool = False  #: ignore the threshold; run the full n generations.
    seed: int | None = None  #: generator seed used when Population(seed=None).

    def __post_init__(self) -> None:
        _coerce_all(self, "NEAT")
        rules.check_neat(self)


@dataclass(frozen=True)
class AttributeParams:
    """The settings of one float gene attribute X: the ``X_...`` keys of ``[DefaultGenome]``."""

    init_mean: float  #: X_init_mean
    init_stdev: float  #: X_init_stdev
    uniform: bool  #: X_init_type is uniform (else gaussian)
    mutate_rate: float  #: X_mutate_rate
    replace_rate: float  #: X_replace_rate
    power: float  #: X_mutate_power
    low: float  #: X_min_value
    high: float  #: X_max_value


@dataclass(frozen=True)
class GenomeSection:
    """``[DefaultGenome]``: network shape, mutation rates and gene attribute distributions.

    Each float gene attribute X (bias, response, weight, time_constant) has X_init_mean,
    X_init_stdev, X_init_type (gaussian/normal or uniform), X_max_value, X_min_value,
    X_mutate_rate (probability of a Gaussian perturbation with stdev X_mutate_power) and
    X_replace_rate (probability of a fresh draw from the init distribution).
    """

    num_inputs: int = 2  #: input nodes, keys -1..-num_inputs.
    num_outputs: int = 1  #: output nodes, keys 0..num_outputs-1.
    num_hidden: int = 0  #: hidden nodes in every initial genome.
    feed_forward: bool = True  #: forbid cycles (recurrent connections) when true.
    compatibility_disjoint_coefficient: float = 1.0  #: weight of non-matching genes in δ.
    compatibility_weight_coefficient: float = 0.5  #: weight of attribute differences in δ.
    conn_add_prob: float = 0.5  #: probability of the add-connection mutation.
    conn_delete_prob: float = 0.5  #: probability of the remove-connection mutation.
    node_add_prob: float = 0.2  #: probability of the add-node mutation.
    node_delete_prob: float = 0.2  #: probability of the remove-node mutation.
    single_structural_mutation: bool = False  #: at most one structural mutation per child.
    structural_mutation_surer: str = "default"  #: true, false or default (= single_structural).
    initial_connection: str = "full"  #: a mode of CONNECTION_MODES, partial ones with a fraction.
    bias_init_mean: float = 0.0
    bias_init_stdev: float = 1.0
    bias_init_type: str = "gaussian"
    bias_max_value: float = 30.0
    bias_min_value: float = -30.0
    bias_mutate_power: float = 0.5
    bias_mutate_rate: float = 0.7
    bias_replace_rate: float = 0.1
    response_init_mean: float = 1.0
    response_init_stdev: float = 0.0
    response_init_type: str = "gaussian"
    response_max_value: float = 30.0
    response_min_value: float = -30.0
    response_mutate_power: float = 0.0
    response_mutate_rate: float = 0.0
    response_replace_rate: float = 0.0
    activation_default: str = "sigmoid"  #: a name in activation_options, or "random".
    activation_options: tuple[str, ...] = ("sigmoid",)  #: names from neatlite.activations.
    activation_mutate_rate: float = 0.0  #: probability of a new random activation per node.
    aggregation_default: str = "sum"  #: a name in aggregation_options, or "random".
    aggregation_options: tuple[str, ...] = ("sum",)  #: names from neatlite.aggregations.
    aggregation_mutate_rate: float = 0.0  #: probability of a new random aggregation per node.
    weight_init_mean: float = 0.0
    weight_init_stdev: float = 1.0
    weight_init_type: str = "gaussian"
    weight_max_value: float = 30.0
    weight_min_value: float = -30.0
    weight_mutate_power: float = 0.5
    weight_mutate_rate: float = 0.8
    weight_replace_rate: float = 0.1
    enabled_default: str = "true"  #: true, false or random: the enable bit of a new gene.
    enabled_mutate_rate: float = 0.01  #: probability of redrawing the enable bit (50/50).
    enabled_rate_to_true_add: float = 0.0  #: added to enabled_mutate_rate for disabled genes.
    enabled_rate_to_false_add: float = 0.0  #: added to enabled_mutate_rate for enabled genes.
    # Accepted so that neat-python files with CTRNN keys load; feed-forward networks ignore them.
    time_constant_init_mean: float = 1.0
    time_constant_init_stdev: float = 0.0
    time_constant_init_type: str = "gaussian"
    time_constant_max_value: float = 10.0
    time_constant_min_value: float = 0.01
    time_constant_mutate_power: float = 0.0
    time_constant_mutate_rate: float = 0.0
    time_constant_replace_rate: float = 0.0
    #: neatlite extension: when set, δ is the NEAT paper's eq. 1 with c1 = this (see distance.py).
    compatibility_excess_coefficient: float | None = None
    #: neatlite extension: add_node may split a disabled connection too (default: enabled only).
    node_add_splits_disabled: bool = False

    def __post_init__(self) -> None:
        _coerce_all(self, "DefaultGenome")
        _normalise_word(self, "structural_mutation_surer")
        _normalise_word(self, "enabled_default")
        for name in rules.FLOAT_ATTRIBUTES:
            key = f"{name}_init_type"
            object.__setattr__(self, key, getattr(self, key).lower())
        rules.check_genome(self)

    @functools.cached_property
    def float_attributes(self) -> dict[str, AttributeParams]:
        """``AttributeParams`` of bias, response, weight and time_constant, read once.

        (Computed on first use and kept on the instance: the section is frozen, so the
        values cannot go stale.)
        """
        return {
            name: AttributeParams(
                init_mean=getattr(self, f"{name}_init_mean"),
                init_stdev=getattr(self, f"{name}_init_stdev"),
                uniform=getattr(self, f"{name}_init_type") == "uniform",
                mutate_rate=getattr(self, f"{name}_mutate_rate"),
                replace_rate=getattr(self, f"{name}_replace_rate"),
                power=getattr(self, f"{name}_mutate_power"),
                low=getattr(self, f"{name}_min_value"),
                high=getattr(self, f"{name}_max_value"),
            )
            for name in rules.FLOAT_ATTRIBUTES
        }

    @property
    def input_keys(self) -> list[int]:
        """Input node keys ``[-1, ..., -num_inputs]``."""
        return [-i - 1 for i in range(self.num_inputs)]

    @property
    def output_keys(self) -> list[int]:
        """Output node keys ``[0, ..., num_outputs - 1]``."""
        return list(range(self.num_outputs))

    @property
    def connection_mode(self) -> str:
        """The initial_connection mode without its fraction (``"partial 0.5"`` -> partial)."""
        return self.initial_connection.split()[0]

    @property
    def connection_fraction(self) -> float | None:
        """The fraction of a partial initial_connection, else ``None``."""
        parts = self.initial_connection.split()
        return float(parts[1]) if len(parts) == 2 else None

    @property
    def surer(self) -> bool:
        """Whether structural_mutation_surer is in effect (``default`` follows single)."""
        if self.structural_mutation_surer == "default":
            return self.single_structural_mutation
        return self.structural_mutation_surer == "true"


@dataclass(frozen=True)
class SpeciesSetSection:
    """``[DefaultSpeciesSet]``: the compatibility threshold δt and how genomes pick a species.

    ``species_assignment`` chooses between neat-python's rule (``closest``: a genome joins the
    compatible species whose representative is nearest) and the NEAT paper's (``first``: the
    first compatible species in key order, sec. 3.3); see ``neatlite.species``. neat-python's
    ``DefaultSpeciesSet`` rejects unknown keys (``UnknownConfigItemError``), so an INI file
    that *sets* any neatlite extension of this section does not load in neat-python;
    ``to_ini`` leaves them out while they keep their defaults.
    """

    compatibility_threshold: float = 3.0  #: genomes closer than this share a species.
    #: neatlite extension: adapt the threshold toward this many species (None: fixed).
    target_num_species: int | None = None
    #: neatlite extension: threshold change per generation when adapting.
    compatibility_threshold_step: float = 0.1
    #: neatlite extension: the adapted threshold never goes below this.
    compatibility_threshold_min: float = 0.1
    #: neatlite extension: ``closest`` (default, neat-python) or ``first`` (the paper, sec. 3.3).
    species_assignment: str = "closest"

    def __post_init__(self) -> None:
        _coerce_all(self, "DefaultSpeciesSet")
        object.__setattr__(self, "species_assignment", self.species_assignment.lower())
        rules.check_species_set(self)


@dataclass(frozen=True)
class StagnationSection:
    """``[DefaultStagnation]``: when a species stops reproducing."""

    species_fitness_func: str = "mean"  #: max, min, mean or median of members' fitnesses.
    max_stagnation: int = 15  #: generations without improvement before a species is removed.
    species_elitism: int = 0  #: the best this many species are never removed as stagnant.

    def __post_init__(self) -> None:
        _coerce_all(self, "DefaultStagnation")
        rules.check_stagnation(self)


@dataclass(frozen=True)
class ReproductionSection:
    """``[DefaultReproduction]``: elitism, parent pool, species minimum size, kinds of offspring.

    ``mutate_only_fraction`` and ``interspecies_mating_rate`` are the NEAT paper's sec. 4.1
    settings (0.25 and 0.001 there). Their defaults, 0, keep neat-python's behaviour (every
    child is a crossover of two parents from its own species, then mutated). neat-python's
    ``DefaultReproduction`` rejects unknown keys (``UnknownConfigItemError``), so an INI file
    that *sets* any neatlite extension of this section no longer loads in neat-python;
    ``to_ini`` leaves them out while they keep their defaults.
    """

    elitism: int = 0  #: best members of each species copied unchanged.
    survival_threshold: float = 0.2  #: fraction of each species allowed to be a parent.
    min_species_size: int = 1  #: fewest offspring a surviving species gets.
    #: neatlite extension: parents of equal fitness both pass on disjoint and excess genes.
    crossover_both_if_equal: bool = False
    #: neatlite extension: probability that a child is a mutated copy of one parent, without
    #: crossover (the paper's 25 %, sec. 4.1).
    mutate_only_fraction: float = 0.0
    #: neatlite extension: probability that a crossover child's second parent comes from
    #: another surviving species (the paper's 0.001, sec. 4.1).
    interspecies_mating_rate: float = 0.0
    #: neatlite extension: elites are copied only from species of at least this many members
    #: (the paper copies the champion of species of more than five networks: 6, sec. 4.1).
    elitism_min_species_size: int = 0

    def __post_init__(self) -> None:
        _coerce_all(self, "DefaultReproduction")
        rules.check_reproduction(self)


SECTIONS: dict[str, type] = {
    "NEAT": NeatSection,
    "DefaultGenome": GenomeSection,
    "DefaultSpeciesSet": SpeciesSetSection,
    "DefaultStagnation": StagnationSection,
    "DefaultReproduction": ReproductionSection,
}
_ATTRIBUTE_NAMES = ("neat", "genome", "species_set", "stagnation", "reproduction")
_EXTENSIONS = {
    "compatibility_excess_coefficient",
    "node_add_splits_disabled",
    "species_assignment",
    "target_num_species",
    "compatibility_threshold_step",
    "compatibility_threshold_min",
    "crossover_both_if_equal",
    "mutate_only_fraction",
    "interspecies_mating_rate",
    "elitism_min_species_size",
}


def _section_name(section: Any) -> str:
    return next(name for name, cls in SECTIONS.items() if isinstance(section, cls))


def _coerce_all(section: Any, name: str) -> None:
    for f in dataclasses.fields(section):
        value = rules.coerce_field(name, f.name, getattr(section, f.name), str(f.type))
        object.__setattr__(section, f.name, value)


def _normalise_word(section: Any, key: str) -> None:
    """Spell yes/on/1 as "true" and no/off/0 as "false"; other words just lower-cased."""
    low = getattr(section, key).lower()
    if low in rules.TRUE_WORDS:
        low = "true"
    elif low in rules.FALSE_WORDS:
        low = "false"
    object.__setattr__(section, key, low)


def _parse_section(name: str, items: dict[str, str]) -> Any:
    """Build one section dataclass from the raw ``key -> text`` pairs of an INI section."""
    cls = SECTIONS[name]
    fields = {f.name: str(f.type) for f in dataclasses.fields(cls)}
    values = {}
    for key, text in items.items():
        if key not in fields:
            raise ConfigError(
                "unknown key" + close_matches(key, fields),
                section=name,
                key=key,
                value=text,
                allowed=", ".join(fields),
            )
        values[key] = rules.parse_text(name, key, text, fields[key])
    return cls(**values)


def _format_value(value: object) -> str:
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, tuple):
        return " ".join(value)
    if isinstance(value, float):
        return repr(value)
    return str(value)


@dataclass(frozen=True)
class Config:
    """A whole NEAT configuration: the five INI sections as frozen dataclasses.

    ``Config()`` gives the documented defaults; ``Config(genome=GenomeSection(num_inputs=5))``
    builds one in code; ``Config.from_file(path)`` reads a neat-python INI file.
    neat-python's attribute names work too: ``config.genome_config`` is ``config.genome``,
    likewise ``species_set_config``, ``stagnation_config``, ``reproduction_config``.

    Implements: neat-python's ``Config`` (INI format and meanings), frozen and validated.
    """

    neat: NeatSection = dataclasses.field(default_factory=NeatSection)
    genome: GenomeSection = dataclasses.field(default_factory=GenomeSection)
    species_set: SpeciesSetSection = dataclasses.field(default_factory=SpeciesSetSection)
    stagnation: StagnationSection = dataclasses.field(default_factory=StagnationSection)
    reproduction: ReproductionSection = dataclasses.field(default_factory=ReproductionSection)

    def __post_init__(self) -> None:
        for attr, (name, cls) in zip(_ATTRIBUTE_NAMES, SECTIONS.items(), strict=True):
            if not isinstance(getattr(self, attr), cls):
                raise ConfigError(
                    f"section must be a {cls.__name__}, not {type(getattr(self, attr)).__name__}",
                    section=name,
                )
        rules.check_population_room(self.neat, self.reproduction)

    # neat-python's names -----------------------------------------------------------------
    @property
    def genome_config(self) -> GenomeSection:
        return self.genome

    @property
    def species_set_config(self) -> SpeciesSetSection:
        return self.species_set

    @property
    def stagnation_config(self) -> StagnationSection:
        return self.stagnation

    @property
    def reproduction_config(self) -> ReproductionSection:
        return self.reproduction

    @property
    def pop_size(self) -> int:
        return self.neat.pop_size

    @property
    def fitness_threshold(self) -> float:
        return self.neat.fitness_threshold

    @property
    def fitness_criterion(self) -> str:
        return self.neat.fitness_criterion

    # reading and writing -----------------------------------------------------------------
    @classmethod
    def from_string(cls, text: str, filename: str | None = None) -> Config:
        """Parse neat-python INI text: all five sections, each key optional (its default).

        Raises:
            ConfigError: a missing or unknown section, an unknown key, an unparsable or
                out-of-range value; named with ``filename`` when given.
        """
        try:
            return cls._from_ini(text, filename or "<string>")
        except ConfigError as exc:
            raise (exc.with_filename(filename) if filename else exc) from None

    @classmethod
    def _from_ini(cls, text: str, source: str) -> Config:
        parser = configparser.ConfigParser(interpolation=None)
        try:
            parser.read_string(text, source=source)
        except configparser.Error as exc:
            raise ConfigError(f"not a valid INI file: {exc}") from None
        sections = {}
        for name in parser.sections():
            if name not in SECTIONS:
                raise ConfigError(
                    "unknown section" + close_matches(name, SECTIONS),
                    section=name,
                    allowed=", ".join(SECTIONS),
                )
            sections[name] = _parse_section(name, dict(parser.items(name)))
        missing = [f"[{name}]" for name in SECTIONS if name not in sections]
        if missing:
            raise ConfigError(
                f"missing section{'s' if len(missing) > 1 else ''} {', '.join(missing)}: a "
                "config file has all five sections, as in neat-python (keys left out of a "
                "section take their defaults)"
            )
        return cls(**{attr: sections[name] for attr, name in zip(_ATTRIBUTE_NAMES, SECTIONS)})

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> Config:
        """Read a neat-python INI file (all five sections; missing keys take defaults).

        Raises:
            ConfigError: the file cannot be read, or ``from_string`` refuses its text; the
                message starts with the file name.
        """
        path = os.fspath(path)
        try:
            raw = read_limited(path, "MAX_CONFIG_FILE_BYTES")
        except FileReadError as exc:
            raise ConfigError(exc.reason, filename=path) from None
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ConfigError(
                f"not a text file: byte {raw[exc.start]:#04x} at offset {exc.start} is not UTF-8",
                filename=path,
            ) from None
        return cls.from_string(text, filename=path)

    def to_ini(self) -> str:
        """This config as neat-python INI text; ``from_string(to_ini())`` gives it back."""
        out = io.StringIO()
        for attr, name in zip(_ATTRIBUTE_NAMES, SECTIONS, strict=True):
            section = getattr(self, attr)
            out.write(f"[{name}]\n")
            for f in dataclasses.fields(section):
                value = getattr(section, f.name)
                # extensions at their defaults stay out (neat-python rejects some of them);
                # an unset seed (the only None left once they are out) has no INI spelling
                if value is None or (f.name in _EXTENSIONS and value == f.default):
                    continue
                out.write(f"{f.name:<36} = {_format_value(value)}\n")
            out.write("\n")
        return out.getvalue()

    def save(self, path: str | os.PathLike) -> None:
        """Write ``to_ini()`` to ``path`` atomically (temp file in the same folder, replace)."""
        atomic_write_text(os.fspath(path), self.to_ini())

    def replace(self, **sections: dict) -> Config:
        """A copy with some keys changed: ``config.replace(neat={"pop_size": 50})``."""
        changes = {}
        for attr, updates in sections.items():
            if attr not in _ATTRIBUTE_NAMES:
                raise ConfigError(
                    f"unknown section attribute {attr!r}", allowed=", ".join(_ATTRIBUTE_NAMES)
                )
            current = getattr(self, attr)
            names = {f.name for f in dataclasses.fields(current)}
            for key in updates:
                if key not in names:
                    raise ConfigError(
                        "unknown key" + close_matches(key, names),
                        section=_section_name(current),
                        key=key,
                        value=updates[key],
                        allowed=", ".join(sorted(names)),
                    )
            changes[attr] = dataclasses.replace(current, **updates)
        return dataclasses.replace(self, **changes)
