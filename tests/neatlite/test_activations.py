"""Activation and aggregation functions against their formulas (hand-written oracles)."""

import math

import numpy as np
import pytest

from neatlite.activations import ACTIVATIONS, get_activation
from neatlite.aggregations import AGGREGATIONS, get_aggregation

FORMULAS = {
    "tanh": lambda z: math.tanh(2.5 * z),  # neat-python's meaning, kept
    "sigmoid": lambda z: 1 / (1 + math.exp(-5 * z)),  # neat-python's meaning, kept
    "neat_sigmoid": lambda z: 1 / (1 + math.exp(-4.9 * z)),  # the NEAT paper, sec. 4.1
    "std_tanh": math.tanh,
    "std_sigmoid": lambda z: 1 / (1 + math.exp(-z)),
    "sin": lambda z: math.sin(5 * z),
    "gauss": lambda z: math.exp(-5 * z * z),
    "relu": lambda z: max(z, 0.0),
    "identity": lambda z: z,
    "clamped": lambda z: min(max(z, -1.0), 1.0),
    "abs": abs,
    "hat": lambda z: max(0.0, 1 - abs(z)),
    "square": lambda z: z * z,
    "cube": lambda z: z**3,
    "inv": lambda z: 0.0 if z == 0 else 1 / z,
    "softplus": lambda z: 0.2 * math.log1p(math.exp(5 * z)),
}


@pytest.mark.parametrize("name", sorted(FORMULAS))
def test_activation_matches_its_formula_on_scalars_and_arrays(name):
    zs = [-1.3, -0.4, 0.0, 0.25, 0.9]
    fn = ACTIVATIONS[name]
    for z in zs:
        assert float(fn(z)) == pytest.approx(FORMULAS[name](z), rel=1e-12, abs=1e-12)
    batch = fn(np.array(zs))
    assert np.allclose(batch, [FORMULAS[name](z) for z in zs], rtol=1e-12, atol=1e-12)


def test_steep_functions_do_not_overflow():
    with np.errstate(over="raise"):
        assert ACTIVATIONS["sigmoid"](-1e6) == pytest.approx(0.0)
        assert ACTIVATIONS["neat_sigmoid"](1e6) == pytest.approx(1.0)
        assert ACTIVATIONS["exp"](1e6) == pytest.approx(math.exp(60))
    assert ACTIVATIONS["tanh"](1e300) == 1.0


def test_aggregations_reduce_the_last_axis_and_empty_inputs():
    values = np.array([[1.0, -3.0, 2.0], [0.5, 0.5, 4.0]])
    assert np.allclose(AGGREGATIONS["sum"](values), [0.0, 5.0])
    assert np.allclose(AGGREGATIONS["product"](values), [-6.0, 1.0])
    assert np.allclose(AGGREGATIONS["maxabs"](values), [-3.0, 4.0])
    assert np.allclose(AGGREGATIONS["median"](values), [1.0, 0.5])
    assert AGGREGATIONS["sum"]([]) == 0.0 and AGGREGATIONS["product"]([]) == 1.0


def test_unknown_names_list_the_known_ones():
    with pytest.raises(KeyError, match="neat_sigmoid"):
        get_activation("tahn")
    with pytest.raises(KeyError, match="maxabs"):
        get_aggregation("avg")
