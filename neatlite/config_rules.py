"""Parsing and checking of config values: text to typed value, and the range rules per key.

Every rule raises ``ConfigError`` naming the section, key, value and what is allowed.

Implements: the validation half of neatlite's configuration (see ``neatlite.config``).
"""

from __future__ import annotations

import dataclasses
import math

from neatlite import limits
from neatlite.activations import ACTIVATIONS
from neatlite.aggregations import AGGREGATIONS
from neatlite.errors import ConfigError

TRUE_WORDS = ("1", "yes", "true", "on")
FALSE_WORDS = ("0", "no", "false", "off")
CONNECTION_MODES = (
    "unconnected",
    "fs_neat_nohidden",
    "fs_neat",
    "fs_neat_hidden",
    "full_nodirect",
    "full",
    "full_direct",
    "partial_nodirect",
    "partial",
    "partial_direct",
)
FITNESS_CRITERIA = ("max", "min", "mean")
SPECIES_FITNESS_FUNCS = ("max", "min", "mean", "median")
SPECIES_ASSIGNMENTS = ("closest", "first")
INIT_TYPES = ("gaussian", "normal", "uniform")
FLOAT_ATTRIBUTES = ("bias", "response", "weight", "time_constant")


def parse_text(section: str, key: str, text: str, annotation: str) -> object:
    """Turn the INI text of one key into a value of the field's annotated type.

    Args:
        section: INI section name, for the error message.
        key: INI key, for the error message.
        text: the raw value from the file.
        annotation: the dataclass field's annotation string (``"int"``, ``"float | None"``...).
    """
    text = text.strip()
    optional = annotation.endswith("| None")
    if optional and text.lower() in ("", "none"):
        return None
    kind = annotation.replace("| None", "").strip()
    try:
        if kind == "int":
            return int(text)
        if kind == "float":
            return float(text)
        if kind == "bool":
            return parse_bool(text)
        if kind == "tuple[str, ...]":
            return tuple(text.split())
        return text
    except ValueError:
        allowed = {"int": "an integer", "float": "a number", "bool": "true or false"}[kind]
        if optional:
            allowed += " or none"
        raise ConfigError(
            "cannot parse", section=section, key=key, value=text, allowed=allowed
        ) from None


def parse_bool(text: str) -> bool:
    """Read ``true/false/yes/no/on/off/1/0`` (any case) as a bool."""
    low = text.strip().lower()
    if low in TRUE_WORDS:
        return True
    if low in FALSE_WORDS:
        return False
    raise ValueError(text)


def coerce_field(section: str, key: str, value: object, annotation: str) -> object:
    """Check a programmatically given value's type and normalise it (int -> float, list -> tuple).

    Raises:
        ConfigError: the value has the wrong type.
    """
    kind = annotation.replace("| None", "").strip()
    if value is None and annotation.endswith("| None"):
        return None
    if kind == "bool" and isinstance(value, bool):
        return value
    if kind == "int" and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind == "float" and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if kind == "str" and isinstance(value, str):
        return value.strip()
    if kind == "tuple[str, ...]" and isinstance(value, (list, tuple)):
        if all(isinstance(v, str) for v in value):
            return tuple(value)
    raise ConfigError(
        f"wrong type {type(value).__name__}", section=section, key=key, value=value, allowed=kind
    )


def _fail(section: str, key: str, value: object, allowed: str, message: str = "out of range"):
    raise ConfigError(message, section=section, key=key, value=value, allowed=allowed)


def check_probability(section: str, key: str, value: float) -> None:
    """A probability must be a finite number in [0, 1]."""
    if not (0.0 <= value <= 1.0):
        _fail(section, key, value, "a probability in [0, 1]")


def check_at_least(section: str, key: str, value: float, low: float) -> None:
    """A count or scale must be at least ``low`` (and finite)."""
    if not (math.isfinite(value) and value >= low):
        _fail(section, key, value, f"a finite number >= {low}")


def check_choice(section: str, key: str, value: str, choices: tuple[str, ...]) -> None:
    """A word must be one of ``choices``."""
    if value not in choices:
        _fail(section, key, value, ", ".join(choices), "unknown value")


def check_neat(s) -> None:
    """Rules of ``[NEAT]``."""
    check_at_least("NEAT", "pop_size", s.pop_size, 1)
    if s.pop_size > limits.MAX_POP_SIZE:
        message = limits.beyond("population", s.pop_size, "MAX_POP_SIZE")
        _fail("NEAT", "pop_size", s.pop_size, f"at most {limits.MAX_POP_SIZE:,}", message)
    check_choice("NEAT", "fitness_criterion", s.fitness_criterion, FITNESS_CRITERIA)
    if math.isnan(s.fitness_threshold):
        _fail("NEAT", "fitness_threshold", s.fitness_threshold, "a number (inf is allowed)")


def check_genome(s) -> None:
    """Rules of ``[DefaultGenome]``."""
    sec = "DefaultGenome"
    check_at_least(sec, "num_inputs", s.num_inputs, 1)
    check_at_least(sec, "num_outputs", s.num_outputs, 1)
    check_at_least(sec, "num_hidden", s.num_hidden, 0)
    for key in ("compatibility_disjoint_coefficient", "compatibility_weight_coefficient"):
        check_at_least(sec, key, getattr(s, key), 0.0)
    if s.compatibility_excess_coefficient is not None:
        check_at_least(
            sec, "compatibility_excess_coefficient", s.compatibility_excess_coefficient, 0
        )
    for f in dataclasses.fields(s):
        if f.name.endswith(("_prob", "_rate", "_add")):
            check_probability(sec, f.name, getattr(s, f.name))
    check_choice(
        sec,
        "structural_mutation_surer",
        s.structural_mutation_surer.lower(),
        ("default", "true", "false") + TRUE_WORDS + FALSE_WORDS,
    )
    _check_initial_connection(s.initial_connection)
    _check_network_size(s)
    for name in FLOAT_ATTRIBUTES:
        _check_float_attribute(s, name)
    _check_options(s, "activation", ACTIVATIONS)
    _check_options(s, "aggregation", AGGREGATIONS)
    check_choice(
        sec, "enabled_default", s.enabled_default.lower(), ("random",) + TRUE_WORDS + FALSE_WORDS
    )


def _check_initial_connection(text: str) -> None:
    parts = text.split()
    allowed = ", ".join(CONNECTION_MODES) + " (partial ones followed by a fraction in [0, 1])"
    sec, key = "DefaultGenome", "initial_connection"
    if not parts or parts[0] not in CONNECTION_MODES:
        _fail(sec, key, text, allowed, "unknown connection mode")
    is_partial = parts[0].startswith("partial")
    if is_partial != (len(parts) == 2) or len(parts) > 2:
        _fail(sec, key, text, allowed, "a partial mode needs one fraction, other modes none")
    if is_partial:
        try:
            fraction = float(parts[1])
        except ValueError:
            fraction = math.nan
        if not (0.0 <= fraction <= 1.0):
            _fail(sec, key, text, allowed, "the fraction must be in [0, 1]")


def initial_connection_count(s) -> int:
    """How many connection genes a new genome's topology can have (partial modes: all candidates).

    The candidate list of a partial mode is built whole before its fraction is drawn, so it
    is what must fit. Counted as ``neatlite.genome.initial_connection_pairs`` builds them.
    """
    i, o, h = s.num_inputs, s.num_outputs, s.num_hidden
    mode = s.initial_connection.split()[0]
    if mode == "unconnected":
        return 0
    if mode.startswith("fs_neat"):
        return o + h if mode == "fs_neat_hidden" else o
    count = i * h + h * o + (i * o if mode.endswith("_direct") else 0) if h else i * o
    return count if s.feed_forward else count + o + h


def _check_network_size(s) -> None:
    """A new genome must fit ``limits.MAX_NODES`` and ``limits.MAX_CONNECTIONS``."""
    sec = "DefaultGenome"
    sizes = {"num_inputs": s.num_inputs, "num_outputs": s.num_outputs, "num_hidden": s.num_hidden}
    largest = max(sizes, key=sizes.__getitem__)
    nodes = sum(sizes.values())
    if nodes > limits.MAX_NODES:
        message = limits.beyond("nodes per genome (inputs + outputs + hidden)", nodes, "MAX_NODES")
        _fail(sec, largest, sizes[largest], f"at most {limits.MAX_NODES:,} nodes in all", message)
    connections = initial_connection_count(s)
    if connections > limits.MAX_CONNECTIONS:
        what = f"initial connections per genome ({s.initial_connection})"
        message = limits.beyond(what, connections, "MAX_CONNECTIONS")
        allowed = f"at most {limits.MAX_CONNECTIONS:,} connections"
        _fail(sec, largest, sizes[largest], allowed, message)


def _check_float_attribute(s, name: str) -> None:
    sec = "DefaultGenome"
    low, high = getattr(s, f"{name}_min_value"), getattr(s, f"{name}_max_value")
    if not (low <= high):
        _fail(sec, f"{name}_min_value", low, f"at most {name}_max_value = {high}")
    check_at_least(sec, f"{name}_init_stdev", getattr(s, f"{name}_init_stdev"), 0.0)
    check_at_least(sec, f"{name}_mutate_power", getattr(s, f"{name}_mutate_power"), 0.0)
    if not math.isfinite(getattr(s, f"{name}_init_mean")):
        _fail(sec, f"{name}_init_mean", getattr(s, f"{name}_init_mean"), "a finite number")
    check_choice(sec, f"{name}_init_type", getattr(s, f"{name}_init_type").lower(), INIT_TYPES)


def _check_options(s, name: str, known: dict) -> None:
    sec = "DefaultGenome"
    options = getattr(s, f"{name}_options")
    if not options:
        _fail(sec, f"{name}_options", options, "one or more of " + ", ".join(sorted(known)))
    for option in options:
        if option not in known:
            _fail(sec, f"{name}_options", option, ", ".join(sorted(known)), f"unknown {name}")
    default = getattr(s, f"{name}_default")
    if default != "random" and default not in options:
        _fail(sec, f"{name}_default", default, "random or one of " + " ".join(options))


def check_species_set(s) -> None:
    """Rules of ``[DefaultSpeciesSet]``."""
    sec = "DefaultSpeciesSet"
    if not (math.isfinite(s.compatibility_threshold) and s.compatibility_threshold > 0):
        _fail(sec, "compatibility_threshold", s.compatibility_threshold, "a number > 0")
    check_choice(sec, "species_assignment", s.species_assignment, SPECIES_ASSIGNMENTS)
    if s.target_num_species is not None:
        check_at_least(sec, "target_num_species", s.target_num_species, 1)
    check_at_least(sec, "compatibility_threshold_step", s.compatibility_threshold_step, 0.0)
    check_at_least(sec, "compatibility_threshold_min", s.compatibility_threshold_min, 0.0)


def check_stagnation(s) -> None:
    """Rules of ``[DefaultStagnation]``."""
    sec = "DefaultStagnation"
    check_choice(sec, "species_fitness_func", s.species_fitness_func, SPECIES_FITNESS_FUNCS)
    check_at_least(sec, "max_stagnation", s.max_stagnation, 1)
    check_at_least(sec, "species_elitism", s.species_elitism, 0)


def check_reproduction(s) -> None:
    """Rules of ``[DefaultReproduction]``."""
    sec = "DefaultReproduction"
    check_at_least(sec, "elitism", s.elitism, 0)
    check_at_least(sec, "min_species_size", s.min_species_size, 1)
    if not (0.0 < s.survival_threshold <= 1.0):
        _fail(sec, "survival_threshold", s.survival_threshold, "a fraction in (0, 1]")
    check_probability(sec, "mutate_only_fraction", s.mutate_only_fraction)
    check_probability(sec, "interspecies_mating_rate", s.interspecies_mating_rate)
    check_at_least(sec, "elitism_min_species_size", s.elitism_min_species_size, 0)


def check_population_room(neat, reproduction) -> None:
    """Every surviving species gets max(min_species_size, elitism) genomes: that must fit.

    neat-python refuses a generation whose surviving species cannot all get that minimum
    within pop_size ("population size 150 is less than num_species * min_species_size
    1000"). With a minimum above pop_size even one species does not fit, so the first
    reproduction of every run would fail: such a config is refused here, when it is built.
    (With more species than pop_size // minimum, neatlite lets the fittest pop_size // minimum
    species reproduce; see ``neatlite.reproduction.spawn_counts``.)
    """
    sec = "DefaultReproduction"
    for key in ("elitism", "min_species_size"):
        value = getattr(reproduction, key)
        if value > neat.pop_size:
            _fail(
                sec,
                key,
                value,
                f"at most [NEAT] pop_size = {neat.pop_size}",
                "every surviving species gets at least max(min_species_size, elitism) "
                f"genomes, more than the whole population of {neat.pop_size} (neat-python "
                "refuses this too)",
            )
