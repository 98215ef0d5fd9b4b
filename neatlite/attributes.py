"""Gene attribute values: initial draws, clamping, and the perturb-or-replace rule.

A float attribute X (``bias``, ``response``, ``weight``) is drawn from N(X_init_mean,
X_init_stdev) (``gaussian``/``normal``) or uniformly from [mean - 2 stdev, mean + 2 stdev]
(``uniform``), and always kept inside [X_min_value, X_max_value]. On mutation, with probability
X_mutate_rate it is perturbed by N(0, X_mutate_power), else with probability X_replace_rate it
is drawn afresh, else kept (the meaning these neat-python keys have).

Implements: Stanley & Miikkulainen (2002), sec. 4.1 (weights perturbed or replaced), in the
parameterisation of neat-python's INI keys.
"""

from __future__ import annotations

from neatlite.config import AttributeParams, GenomeSection
from neatlite.genes import HIDDEN, ConnectionGene, NodeGene
from neatlite.rng import Random


def attribute_params(gc: GenomeSection, name: str) -> AttributeParams:
    """The ``{name}_...`` settings of ``gc`` (``name``: bias, response, weight, time_constant)."""
    return gc.float_attributes[name]


def clamp(value: float, gc: GenomeSection, name: str) -> float:
    """Keep ``value`` inside ``[name_min_value, name_max_value]``."""
    p = attribute_params(gc, name)
    return p.low if value < p.low else p.high if value > p.high else value


def init_value(gc: GenomeSection, name: str, rng: Random) -> float:
    """Draw a fresh value of the float attribute ``name`` from its init distribution.

    Implements: neat-python's *_init_mean/_init_stdev/_init_type keys.
    """
    p = attribute_params(gc, name)
    if p.uniform:
        low = max(p.low, p.init_mean - 2.0 * p.init_stdev)
        high = min(p.high, p.init_mean + 2.0 * p.init_stdev)
        return float(low + (high - low) * rng.random())
    value = float(p.init_mean + p.init_stdev * rng.standard_normal())
    return p.low if value < p.low else p.high if value > p.high else value


def init_enabled(gc: GenomeSection, rng: Random) -> bool:
    """The enable bit of a new connection gene: enabled_default true, false or random."""
    if gc.enabled_default == "random":
        return bool(rng.random() < 0.5)
    return gc.enabled_default == "true"


def choose_option(default: str, options: tuple[str, ...], rng: Random) -> str:
    """The default activation/aggregation name, or a random option if it is ``random``."""
    if default == "random":
        return options[int(rng.random() * len(options))]
    return default


def new_node_gene(key: int, kind: str, gc: GenomeSection, rng: Random) -> NodeGene:
    """A node gene with every attribute drawn from its init distribution."""
    return NodeGene(
        key,
        kind,
        bias=init_value(gc, "bias", rng),
        response=init_value(gc, "response", rng),
        activation=choose_option(gc.activation_default, gc.activation_options, rng),
        aggregation=choose_option(gc.aggregation_default, gc.aggregation_options, rng),
    )


def split_node_gene(key: int, gc: GenomeSection, rng: Random) -> NodeGene:
    """The hidden node an add-node mutation inserts: bias 0, response 1, default functions.

    Starting neutral (instead of a random bias) keeps the split close to the old behaviour, as
    sec. 3.1 of Stanley & Miikkulainen (2002) intends ("to minimize the initial effect of the
    mutation").

    Implements: Stanley & Miikkulainen (2002), sec. 3.1 (the node added by splitting).
    """
    return NodeGene(
        key,
        HIDDEN,
        bias=clamp(0.0, gc, "bias"),
        response=clamp(1.0, gc, "response"),
        activation=choose_option(gc.activation_default, gc.activation_options, rng),
        aggregation=choose_option(gc.aggregation_default, gc.aggregation_options, rng),
    )


def new_connection_gene(
    key: tuple[int, int], innovation: int, gc: GenomeSection, rng: Random
) -> ConnectionGene:
    """A connection gene with its weight and enable bit drawn from their init settings."""
    weight = init_value(gc, "weight", rng)
    return ConnectionGene(key, weight, init_enabled(gc, rng), innovation)


def perturb_or_replace(
    values: list[float], gc: GenomeSection, name: str, rng: Random
) -> list[float]:
    """Mutate a list of values of attribute ``name`` with one vectorised draw per list.

    Returns:
        The new values (same length); values not chosen are returned unchanged.

    Implements: Stanley & Miikkulainen (2002), sec. 4.1 (perturb or replace), with the
    *_mutate_rate/_replace_rate/_mutate_power keys.
    """
    p = attribute_params(gc, name)
    n = len(values)
    mutate_rate, replace_rate = p.mutate_rate, p.replace_rate
    if n == 0 or mutate_rate + replace_rate <= 0.0:
        return values
    draws = rng.random(n).tolist()
    noise = rng.standard_normal(n).tolist()
    power, low, high = p.power, p.low, p.high
    out = list(values)
    either = mutate_rate + replace_rate
    for i, r in enumerate(draws):
        if r < mutate_rate:
            v = out[i] + power * noise[i]
            out[i] = low if v < low else high if v > high else v
        elif r < either:
            out[i] = init_value(gc, name, rng)
    return out
