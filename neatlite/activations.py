"""Activation functions, by the names used in neat-python config files.

Every function accepts a float or a numpy array and works element-wise, so the same
function serves the one-genome network and the batched population network.

Compatibility note (important): a neat-python INI file must mean the same thing when we
load it, so the names keep neat-python's meanings, which are *steepened*:

* ``tanh`` is ``tanh(2.5 z)`` and ``sigmoid`` is ``1 / (1 + exp(-5 z))``;
* ``sin`` is ``sin(5 z)``, ``gauss`` is ``exp(-5 z^2)``, ``softplus`` is
  ``0.2 log(1 + exp(5 z))``.

The textbook forms are offered under their own names: ``std_tanh`` (``tanh z``),
``std_sigmoid`` (``1 / (1 + exp(-z))``), and ``neat_sigmoid``, the steepened sigmoid
``1 / (1 + exp(-4.9 z))`` of Stanley & Miikkulainen (2002), sec. 4.1.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

ArrayLike = float | np.ndarray


def _clip(z: ArrayLike, lo: float, hi: float) -> ArrayLike:
    # two ufunc calls: np.clip's Python-level wrapper costs more than the work on small arrays
    return np.minimum(np.maximum(z, lo), hi)


def sigmoid(z: ArrayLike) -> ArrayLike:
    """neat-python's sigmoid: 1 / (1 + exp(-5 z))."""
    return 1.0 / (1.0 + np.exp(-5.0 * _clip(z, -60.0, 60.0)))


def tanh(z: ArrayLike) -> ArrayLike:
    """neat-python's tanh: tanh(2.5 z). The study's networks use this one (Table II).

    (No clipping needed: tanh saturates without overflow.)
    """
    return np.tanh(2.5 * z)


def std_sigmoid(z: ArrayLike) -> ArrayLike:
    """The textbook logistic function 1 / (1 + exp(-z))."""
    return 1.0 / (1.0 + np.exp(-_clip(z, -300.0, 300.0)))


def std_tanh(z: ArrayLike) -> ArrayLike:
    """The textbook hyperbolic tangent tanh(z)."""
    return np.tanh(z)


def neat_sigmoid(z: ArrayLike) -> ArrayLike:
    """1 / (1 + exp(-4.9 z)): Stanley & Miikkulainen (2002), sec. 4.1."""
    return 1.0 / (1.0 + np.exp(-4.9 * _clip(z, -60.0, 60.0)))


def sin(z: ArrayLike) -> ArrayLike:
    """sin(5 z), as in neat-python."""
    return np.sin(5.0 * _clip(z, -60.0, 60.0))


def gauss(z: ArrayLike) -> ArrayLike:
    """exp(-5 z^2), as in neat-python."""
    z = _clip(z, -3.4, 3.4)
    return np.exp(-5.0 * z * z)


def relu(z: ArrayLike) -> ArrayLike:
    return np.maximum(z, 0.0)


def elu(z: ArrayLike) -> ArrayLike:
    return np.where(z > 0.0, z, np.exp(np.minimum(z, 0.0)) - 1.0)


def lelu(z: ArrayLike) -> ArrayLike:
    """Leaky ReLU with slope 0.005 below zero."""
    return np.where(z > 0.0, z, 0.005 * z)


def selu(z: ArrayLike) -> ArrayLike:
    lam, alpha = 1.0507009873554805, 1.6732632423543772
    return np.where(z > 0.0, lam * z, lam * alpha * (np.exp(np.minimum(z, 0.0)) - 1.0))


def softplus(z: ArrayLike) -> ArrayLike:
    """0.2 log(1 + exp(5 z)), as in neat-python."""
    return 0.2 * np.logaddexp(0.0, 5.0 * _clip(z, -60.0, 60.0))


def identity(z: ArrayLike) -> ArrayLike:
    return z * 1.0


def clamped(z: ArrayLike) -> ArrayLike:
    return _clip(z, -1.0, 1.0)


def inv(z: ArrayLike) -> ArrayLike:
    """1 / z, and 0 where z is 0."""
    z = np.asarray(z, dtype=float)
    safe = np.where(z == 0.0, 1.0, z)
    out = np.where(z == 0.0, 0.0, 1.0 / safe)
    return out if out.ndim else float(out)


def log(z: ArrayLike) -> ArrayLike:
    """log(max(z, 1e-7))."""
    return np.log(np.maximum(z, 1e-7))


def exp(z: ArrayLike) -> ArrayLike:
    return np.exp(_clip(z, -60.0, 60.0))


def abs_(z: ArrayLike) -> ArrayLike:
    return np.abs(z)


def hat(z: ArrayLike) -> ArrayLike:
    """max(0, 1 - |z|)."""
    return np.maximum(0.0, 1.0 - np.abs(z))


def square(z: ArrayLike) -> ArrayLike:
    return z * z


def cube(z: ArrayLike) -> ArrayLike:
    return z * z * z


ACTIVATIONS: dict[str, Callable[[ArrayLike], ArrayLike]] = {
    "sigmoid": sigmoid,
    "tanh": tanh,
    "std_sigmoid": std_sigmoid,
    "std_tanh": std_tanh,
    "neat_sigmoid": neat_sigmoid,
    "sin": sin,
    "gauss": gauss,
    "relu": relu,
    "elu": elu,
    "lelu": lelu,
    "selu": selu,
    "softplus": softplus,
    "identity": identity,
    "clamped": clamped,
    "inv": inv,
    "log": log,
    "exp": exp,
    "abs": abs_,
    "hat": hat,
    "square": square,
    "cube": cube,
}


def get_activation(name: str) -> Callable[[ArrayLike], ArrayLike]:
    """Look up an activation by name; unknown names raise ``KeyError`` listing the known ones."""
    try:
        return ACTIVATIONS[name]
    except KeyError:
        raise KeyError(
            f"unknown activation {name!r}; known: {', '.join(sorted(ACTIVATIONS))}"
        ) from None
