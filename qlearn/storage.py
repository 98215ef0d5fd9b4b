"""Saving and loading a QLearner as one .npz file: the table plus JSON metadata.

File layout (numpy .npz, no pickles):

- ``q``: the table, float64, shape ``state_shape + (n_actions,)``.
- ``meta``: a JSON string with ``format``, ``version``, ``state_shape``, ``n_actions``,
  ``alpha``, ``gamma``, ``epsilon``, ``initial_value``, ``action_names``, ``discretizer``
  (low/high/buckets or null), ``epsilon_schedule`` / ``alpha_schedule`` (or null),
  ``episodes_trained``, ``updates``, ``rng`` (bit generator name and state), ``metadata``.
- ``uniforms``: the random numbers drawn but not yet used, so a loaded learner continues the
  exact random sequence of the saved one.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from qlearn._io import atomic_write
from qlearn.discretize import Discretizer
from qlearn.errors import QLearnError, QTableFileError
from qlearn.learner import QLearner
from qlearn.schedules import schedule_from_dict, schedule_to_dict

FORMAT = "qlearn.QLearner"
VERSION = 1


def learner_meta(agent: QLearner) -> dict[str, Any]:
    """Everything but the table, as a JSON-ready dict."""
    bit_generator = agent.rng.bit_generator
    return {
        "format": FORMAT,
        "version": VERSION,
        "state_shape": list(agent.state_shape),
        "n_actions": agent.n_actions,
        "alpha": agent.alpha,
        "gamma": agent.gamma,
        "epsilon": agent.epsilon,
        "initial_value": agent.initial_value,
        "action_names": agent.action_names,
        "discretizer": agent.discretizer.to_dict() if agent.discretizer else None,
        "epsilon_schedule": _schedule(agent.epsilon_schedule),
        "alpha_schedule": _schedule(agent.alpha_schedule),
        "episodes_trained": agent.episodes_trained,
        "updates": agent.updates,
        "rng": {"bit_generator": type(bit_generator).__name__, "state": bit_generator.state},
        "metadata": agent.metadata,
    }


def _schedule(schedule) -> dict | None:
    return None if schedule is None else schedule_to_dict(schedule)


def save_learner(agent: QLearner, path: str | os.PathLike) -> Path:
    """Writes ``agent`` to ``path`` atomically (the name is used as given)."""
    try:
        meta = json.dumps(learner_meta(agent))
    except TypeError as exc:
        raise QLearnError(f"QLearner.metadata must be JSON-serialisable: {exc}") from exc
    uniforms = np.array(agent._uniforms[::-1], dtype=float)  # in the order they will be used

    def write(f):
        # compressed: a study table is 7.8 MB raw and about 12 kB compressed (mostly zeros)
        np.savez_compressed(f, q=agent.q, meta=np.array(meta), uniforms=uniforms)

    return atomic_write(path, write)


def load_learner(
    path: str | os.PathLike,
    *,
    state_shape: Sequence[int] | None = None,
    n_actions: int | None = None,
    seed: int | np.random.Generator | None = None,
) -> QLearner:
    """Reads a learner written by ``save_learner``; see ``QLearner.load``."""
    q, meta, uniforms = _read(Path(path))
    _check_table(path, q, meta, state_shape, n_actions)
    try:
        agent = _build(meta, seed)
        agent.q = q
    except (QLearnError, KeyError, TypeError) as exc:
        raise QTableFileError(f"{path}: invalid metadata: {exc}") from exc
    if seed is None:
        agent._uniforms = uniforms.tolist()[::-1]
    return agent


def _read(path: Path) -> tuple[np.ndarray, dict, np.ndarray]:
    """The three arrays of the file, with any read failure turned into QTableFileError."""
    if not path.is_file():
        raise QTableFileError(f"{path}: no such Q-table file")
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = {"q", "meta", "uniforms"} - set(data.files)
            if missing:
                raise QTableFileError(f"{path}: not a QLearner file, missing {sorted(missing)}")
            q, meta_text, uniforms = data["q"], str(data["meta"]), data["uniforms"]
        meta = json.loads(meta_text)
    except QTableFileError:
        raise
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise QTableFileError(f"{path}: corrupt or not a .npz Q-table file ({exc})") from exc
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise QTableFileError(f"{path}: meta is not a {FORMAT} header")
    if meta.get("version") != VERSION:
        raise QTableFileError(f"{path}: format version {meta.get('version')}, expected {VERSION}")
    return q, meta, uniforms


def _check_table(path, q: np.ndarray, meta: dict, state_shape, n_actions) -> None:
    """Checks the table against its own header and against what the caller expects."""
    declared = tuple(meta.get("state_shape", ())) + (meta.get("n_actions"),)
    if q.shape != declared:
        raise QTableFileError(f"{path}: table shape {q.shape} != declared shape {declared}")
    if q.dtype.kind != "f" or not np.isfinite(q).all():
        raise QTableFileError(f"{path}: table must hold finite floats (dtype {q.dtype})")
    if state_shape is not None and tuple(state_shape) != declared[:-1]:
        raise QTableFileError(
            f"{path}: table is for state_shape {declared[:-1]}, expected {tuple(state_shape)}"
        )
    if n_actions is not None and n_actions != declared[-1]:
        raise QTableFileError(f"{path}: table has {declared[-1]} actions, expected {n_actions}")


def _build(meta: dict, seed) -> QLearner:
    """A learner with the header's parameters (and its random state unless ``seed`` is given)."""
    discretizer = meta["discretizer"]
    agent = QLearner(
        meta["state_shape"],
        meta["n_actions"],
        alpha=meta["alpha"],
        gamma=meta["gamma"],
        epsilon=meta["epsilon"],
        initial_value=meta["initial_value"],
        seed=seed if seed is not None else _generator(meta["rng"]),
        action_names=meta["action_names"],
        discretizer=Discretizer(**discretizer) if discretizer else None,
        metadata=meta["metadata"],
    )
    for name in ("epsilon_schedule", "alpha_schedule"):
        if meta[name] is not None:
            setattr(agent, name, schedule_from_dict(meta[name]))
    agent.episodes_trained = int(meta["episodes_trained"])
    agent.updates = int(meta["updates"])
    return agent


def _generator(rng_meta: dict) -> np.random.Generator:
    name = rng_meta["bit_generator"]
    if name not in {"PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64"}:
        raise QLearnError(f"unknown bit generator {name!r}")
    bit_generator = getattr(np.random, name)()
    bit_generator.state = rng_meta["state"]
    return np.random.Generator(bit_generator)
