"""Q-table files: the one place that writes, reads and validates them (numpy .npz, no pickles).

A learner's file (``QLearner.save``, format ``qlearn.QLearner`` version 1):

- ``q``: the table, float64, shape ``state_shape + (n_actions,)``.
- ``meta``: a JSON string with ``format``, ``version``, ``state_shape``, ``n_actions``,
  ``alpha``, ``gamma``, ``epsilon``, ``initial_value``, ``action_names``, ``discretizer``
  (low/high/buckets or null), ``epsilon_schedule`` / ``alpha_schedule`` (or null),
  ``episodes_trained``, ``updates``, ``rng`` (bit generator name, state and block size) and
  ``metadata``.
- ``uniforms``: the random numbers drawn but not yet used (1-D, at most one block), so a loaded
  learner continues the exact random sequence of the saved one.

A batch's file (``BatchQLearner.save``, format ``qlearn.BatchQLearner`` version 1): ``q`` of
shape ``(K,) + state_shape + (n_actions,)``, ``meta`` with ``learners`` (one header as above per
learner), ``uniforms`` of shape ``(K, block)`` and ``pending`` (K,): learner k's unused numbers
are the last ``pending[k]`` entries of ``uniforms[k]``.

Reading checks every array's header inside the zip before any array is read: its dtype, its
number of dimensions and its decompressed size. The sizes together must stay within
``max_load_bytes()`` (1 GiB unless ``QLEARN_MAX_LOAD_BYTES`` or the ``max_bytes`` argument says
otherwise), so a small file that would decompress to gigabytes is refused before allocation.
"""

from __future__ import annotations

import io
import json
import math
import os
import zipfile
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from qlearn import checks
from qlearn.discretize import Discretizer
from qlearn.errors import QLearnError, QTableFileError
from qlearn.fileio import atomic_write_bytes
from qlearn.rng import BLOCK, generator_from_state
from qlearn.schedules import Schedule, schedule_from_dict, schedule_to_dict

LEARNER_FORMAT = "qlearn.QLearner"
BATCH_FORMAT = "qlearn.BatchQLearner"
VERSION = 1
DEFAULT_MAX_LOAD_BYTES = 2**30
MAX_LOAD_BYTES_VARIABLE = "QLEARN_MAX_LOAD_BYTES"


def max_load_bytes() -> int:
    """The largest decompressed size a Q-table file may have: ``$QLEARN_MAX_LOAD_BYTES`` or 1 GiB.

    Raises:
        QLearnError: The variable is set but is not a positive integer.
    """
    text = os.environ.get(MAX_LOAD_BYTES_VARIABLE)
    if text is None:
        return DEFAULT_MAX_LOAD_BYTES
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise QLearnError(f"${MAX_LOAD_BYTES_VARIABLE} must be a positive integer, got {text!r}")
    return value


@dataclass(frozen=True)
class LearnerHeader:
    """Everything a learner's file holds besides the table, validated."""

    state_shape: tuple[int, ...]
    n_actions: int
    alpha: float
    gamma: float
    epsilon: float
    initial_value: float
    action_names: list[str] | None
    discretizer: Discretizer | None
    epsilon_schedule: Schedule | None
    alpha_schedule: Schedule | None
    episodes_trained: int
    updates: int
    stream: dict[str, Any]
    """``BufferedUniform.state()``: bit_generator, state, block and pending."""
    metadata: dict[str, Any]


# --- writing ---------------------------------------------------------------------------------


def _header_meta(header: LearnerHeader) -> dict[str, Any]:
    """The JSON part of a header (the pending uniforms go into an array)."""
    stream = header.stream
    return {
        "state_shape": list(header.state_shape),
        "n_actions": header.n_actions,
        "alpha": header.alpha,
        "gamma": header.gamma,
        "epsilon": header.epsilon,
        "initial_value": header.initial_value,
        "action_names": header.action_names,
        "discretizer": header.discretizer.to_dict() if header.discretizer else None,
        "epsilon_schedule": _schedule_dict(header.epsilon_schedule),
        "alpha_schedule": _schedule_dict(header.alpha_schedule),
        "episodes_trained": header.episodes_trained,
        "updates": header.updates,
        "rng": {k: stream[k] for k in ("bit_generator", "state", "block")},
        "metadata": header.metadata,
    }


def _schedule_dict(schedule: Schedule | None) -> dict | None:
    return None if schedule is None else schedule_to_dict(schedule)


def _meta_text(meta: dict[str, Any]) -> np.ndarray:
    try:
        return np.array(json.dumps(meta))
    except (TypeError, ValueError) as exc:
        raise QLearnError(f"QLearner.metadata must be JSON-serialisable: {exc}") from exc


NPZ_COMPRESSLEVEL = 1
"""zlib level of the arrays in a Q-table file. A study table is 7.8 MB raw and mostly zeros:
level 1 writes it in a little over half the time of ``np.savez_compressed``'s level 6 (34.5
against 60 ms, median of 15 alternating saves of a trained map5_narrow table in one process),
at 47 kB against 20 kB. Runs save their table at every checkpoint and budget point, so the
time is what counts."""


def _write_npz(path: str | os.PathLike, arrays: dict[str, np.ndarray]) -> Path:
    """An ``.npz`` (as ``np.load`` reads it): one ``name.npy`` zip entry per array."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        for name, value in arrays.items():
            entry = io.BytesIO()
            np.lib.format.write_array(entry, np.asanyarray(value), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy")  # zip's fixed 1980 date, as numpy writes it
            zf.writestr(info, entry.getvalue(), zipfile.ZIP_DEFLATED, NPZ_COMPRESSLEVEL)
    return atomic_write_bytes(path, buffer.getvalue())


def write_learner(path: str | os.PathLike, q: np.ndarray, header: LearnerHeader) -> Path:
    """Writes one learner's file atomically (the name is used as given)."""
    meta = {"format": LEARNER_FORMAT, "version": VERSION, **_header_meta(header)}
    pending = np.array(header.stream["pending"], dtype=float)
    return _write_npz(path, {"q": q, "meta": _meta_text(meta), "uniforms": pending})


def write_batch(path: str | os.PathLike, q: np.ndarray, headers: Sequence[LearnerHeader]) -> Path:
    """Writes a batch's file atomically: the stacked tables and one header per learner."""
    meta = {
        "format": BATCH_FORMAT,
        "version": VERSION,
        "learners": [_header_meta(h) for h in headers],
    }
    block = max([h.stream["block"] for h in headers], default=BLOCK)
    uniforms = np.zeros((len(headers), block))
    pending = np.zeros(len(headers), dtype=np.int64)
    for k, header in enumerate(headers):
        values = header.stream["pending"]
        pending[k] = len(values)
        uniforms[k, block - len(values) :] = values
    arrays = {"q": q, "meta": _meta_text(meta), "uniforms": uniforms, "pending": pending}
    return _write_npz(path, arrays)


# --- reading ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class FieldSpec:
    """What one array of a file must be: a dtype kind (``numpy.dtype.kind`` letters) and ndim."""

    kinds: str
    ndim: int | None = None
    """Required number of dimensions; None: at least one."""


LEARNER_FIELDS = {"q": FieldSpec("f"), "meta": FieldSpec("U", 0), "uniforms": FieldSpec("f", 1)}
BATCH_FIELDS = {
    "q": FieldSpec("f"),
    "meta": FieldSpec("U", 0),
    "uniforms": FieldSpec("f", 2),
    "pending": FieldSpec("iu", 1),
}


def _array_header(archive: zipfile.ZipFile, member: str) -> tuple[tuple[int, ...], np.dtype]:
    """Shape and dtype from a .npy member's header, without reading its data."""
    with archive.open(member) as f:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(f)
        elif version == (2, 0):
            shape, _, dtype = np.lib.format.read_array_header_2_0(f)
        else:
            raise ValueError(f"unsupported .npy format version {version}")
    return shape, dtype


def _check_members(path: Path, fields: Mapping[str, FieldSpec], max_bytes: int) -> None:
    """Every array header is what ``fields`` asks for, and the total fits in ``max_bytes``."""
    with zipfile.ZipFile(path) as archive:
        names = {name.removesuffix(".npy") for name in archive.namelist()}
        missing, extra = sorted(set(fields) - names), sorted(names - set(fields))
        if missing or extra:
            raise QTableFileError(
                f"{path}: not a Q-table file of this kind: missing fields {missing}, "
                f"unexpected fields {extra}"
            )
        total = 0
        for name, spec in fields.items():
            shape, dtype = _array_header(archive, name + ".npy")
            if dtype.hasobject or dtype.kind not in spec.kinds:
                raise QTableFileError(
                    f"{path}: field {name!r} has dtype {dtype}, expected kind {spec.kinds!r}"
                )
            if (spec.ndim is None and len(shape) < 1) or spec.ndim not in (None, len(shape)):
                wanted = "at least 1" if spec.ndim is None else spec.ndim
                raise QTableFileError(
                    f"{path}: field {name!r} has shape {shape}, expected {wanted} dimension(s)"
                )
            total += math.prod(shape) * dtype.itemsize
            if total > max_bytes:
                raise QTableFileError(
                    f"{path}: field {name!r} of shape {shape} takes the file to {total:,} bytes "
                    f"decompressed, above the limit of {max_bytes:,} (pass max_bytes= or set "
                    f"${MAX_LOAD_BYTES_VARIABLE} to accept larger files)"
                )


def _read_npz(
    path: str | os.PathLike, fmt: str, fields: Mapping[str, FieldSpec], max_bytes: int | None
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The JSON meta and the arrays of a file, every failure a QTableFileError naming it."""
    path = Path(path)
    if not path.is_file():
        raise QTableFileError(f"{path}: no such Q-table file")
    try:
        _check_members(path, fields, max_load_bytes() if max_bytes is None else max_bytes)
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in fields}
        meta = json.loads(str(arrays.pop("meta")))
    except QTableFileError:
        raise
    except json.JSONDecodeError as exc:
        raise QTableFileError(f"{path}: corrupt field 'meta' (not JSON: {exc})") from exc
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
        raise QTableFileError(f"{path}: corrupt or not a .npz Q-table file ({exc})") from exc
    if not isinstance(meta, dict) or meta.get("format") != fmt:
        raise QTableFileError(f"{path}: field 'meta' is not a {fmt} header")
    if meta.get("version") != VERSION:
        raise QTableFileError(f"{path}: format version {meta.get('version')}, expected {VERSION}")
    return meta, arrays


def _non_negative_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise QLearnError(f"{name} must be an integer >= 0, got {value!r}")
    return value


def _finite(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise QLearnError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def _optional(parse: Callable[[Any], Any]) -> Callable[[Any], Any]:
    return lambda value: None if value is None else parse(value)


def _dict(name: str) -> Callable[[Any], dict]:
    def parse(value: Any) -> dict:
        if not isinstance(value, dict):
            raise QLearnError(f"{name} must be a JSON object, got {value!r}")
        return value

    return parse


def _rng(value: Any) -> dict[str, Any]:
    generator_from_state(_dict("rng")(value))  # raises on a state numpy refuses
    block = value.get("block", BLOCK)
    checks.count("rng.block", block)
    return {"bit_generator": value["bit_generator"], "state": value["state"], "block": block}


_HEADER_FIELDS: dict[str, Callable[[Any], Any]] = {
    "state_shape": checks.table_shape,
    "n_actions": lambda v: checks.count("n_actions", v),
    "alpha": lambda v: checks.unit_interval("alpha", v),
    "gamma": lambda v: checks.unit_interval("gamma", v),
    "epsilon": lambda v: checks.unit_interval("epsilon", v),
    "initial_value": lambda v: _finite("initial_value", v),
    "action_names": lambda v: v,  # checked against n_actions below
    "discretizer": _optional(lambda v: Discretizer(**_dict("discretizer")(v))),
    "epsilon_schedule": _optional(schedule_from_dict),
    "alpha_schedule": _optional(schedule_from_dict),
    "episodes_trained": lambda v: _non_negative_int("episodes_trained", v),
    "updates": lambda v: _non_negative_int("updates", v),
    "rng": _rng,
    "metadata": _dict("metadata"),
}


def _parse_header(path: Path, meta: Any, pending: np.ndarray, where: str = "") -> LearnerHeader:
    """A LearnerHeader from a file's JSON and its pending uniforms, with named errors."""
    if not isinstance(meta, dict):
        raise QTableFileError(f"{path}: {where}header is not a JSON object")
    values: dict[str, Any] = {}
    for name, parse in _HEADER_FIELDS.items():
        if name not in meta:
            raise QTableFileError(f"{path}: invalid metadata: field {where}{name!r} is missing")
        try:
            values[name] = parse(meta[name])
        except (QLearnError, TypeError, KeyError, ValueError) as exc:
            raise QTableFileError(f"{path}: invalid metadata field {where}{name!r}: {exc}") from exc
    try:
        values["action_names"] = checks.action_names(values["action_names"], values["n_actions"])
        if (
            values["discretizer"] is not None
            and values["discretizer"].shape != values["state_shape"]
        ):
            raise QLearnError("discretizer shape differs from state_shape")
    except (QLearnError, TypeError) as exc:
        raise QTableFileError(f"{path}: invalid metadata {where}: {exc}") from exc
    stream = values.pop("rng")
    _check_pending(path, pending, stream["block"], f"{where}uniforms")
    stream["pending"] = pending.astype(float).tolist()
    return LearnerHeader(stream=stream, **values)


def _check_pending(path: Path, pending: np.ndarray, block: int, name: str) -> None:
    if len(pending) > block:
        raise QTableFileError(
            f"{path}: field {name!r} holds {len(pending)} numbers, more than one block ({block})"
        )
    if not ((pending >= 0.0) & (pending < 1.0)).all():
        raise QTableFileError(f"{path}: field {name!r} must hold numbers in [0, 1)")


def _check_table(path: Path, q: np.ndarray, expected: tuple[int, ...], name: str = "q") -> None:
    if q.shape != expected:
        raise QTableFileError(
            f"{path}: field {name!r}: table shape {q.shape} != declared shape {expected}"
        )
    if not np.isfinite(q).all():
        raise QTableFileError(f"{path}: field {name!r}: the table must hold finite floats")


def read_learner(
    path: str | os.PathLike,
    *,
    state_shape: Sequence[int] | None = None,
    n_actions: int | None = None,
    max_bytes: int | None = None,
) -> tuple[np.ndarray, LearnerHeader]:
    """The table and header of a learner's file; see ``QLearner.load``."""
    meta, arrays = _read_npz(path, LEARNER_FORMAT, LEARNER_FIELDS, max_bytes)
    path = Path(path)
    header = _parse_header(path, meta, arrays["uniforms"])
    declared = header.state_shape + (header.n_actions,)
    _check_table(path, arrays["q"], declared)
    if state_shape is not None and tuple(state_shape) != header.state_shape:
        raise QTableFileError(
            f"{path}: table is for state_shape {header.state_shape}, expected {tuple(state_shape)}"
        )
    if n_actions is not None and n_actions != header.n_actions:
        raise QTableFileError(f"{path}: table has {header.n_actions} actions, expected {n_actions}")
    return arrays["q"], header


def read_batch(
    path: str | os.PathLike, *, max_bytes: int | None = None
) -> tuple[np.ndarray, list[LearnerHeader]]:
    """The stacked tables and the per-learner headers of a batch's file."""
    meta, arrays = _read_npz(path, BATCH_FORMAT, BATCH_FIELDS, max_bytes)
    path = Path(path)
    learners = meta.get("learners")
    uniforms, pending = arrays["uniforms"], arrays["pending"]
    if not isinstance(learners, list) or not learners:
        raise QTableFileError(f"{path}: invalid metadata: field 'learners' must be a list")
    k_count = len(learners)
    if uniforms.shape[0] != k_count or pending.shape != (k_count,):
        raise QTableFileError(
            f"{path}: fields 'uniforms' {uniforms.shape} and 'pending' {pending.shape} must "
            f"have one row per learner ({k_count})"
        )
    if ((pending < 0) | (pending > uniforms.shape[1])).any():
        raise QTableFileError(f"{path}: field 'pending' must lie in 0..{uniforms.shape[1]}")
    headers = [
        _parse_header(
            path, m, uniforms[k, uniforms.shape[1] - int(pending[k]) :], f"learners[{k}]."
        )
        for k, m in enumerate(learners)
    ]
    shapes = {h.state_shape + (h.n_actions,) for h in headers}
    if len(shapes) != 1:
        raise QTableFileError(f"{path}: learners have different table shapes {sorted(shapes)}")
    _check_table(path, arrays["q"], (k_count,) + shapes.pop())
    return arrays["q"], headers
