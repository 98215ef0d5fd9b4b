"""Reading typed fields out of JSON records, refusing a wrong type instead of converting it.

Genome files and checkpoints are JSON: plain dicts, lists, strings, numbers, booleans. A field
read with ``int(x)`` or ``bool(x)`` would turn ``"5"`` into 5, ``5.7`` into 5 and ``"no"`` into
True without a word; these readers accept exactly the JSON type the writer puts there and
otherwise raise ``RecordError`` naming the field by its path (``population[3].connections[0]
.weight``), so that the file's reader can say which file and which field is wrong.

Implements: the project's error rule for files (name the file and the field, say what is wrong).
"""

from __future__ import annotations

import math
from typing import Any

from neatlite.errors import NeatliteError


class RecordError(NeatliteError):
    """A field of a JSON record is missing or has the wrong type or value."""


def _type_name(value: object) -> str:
    text = repr(value)
    shown = text if len(text) <= 40 else text[:37] + "..."
    return f"{type(value).__name__} {shown}"


def field(record: object, name: str, where: str) -> Any:
    """``record[name]``, where ``record`` must be a dict holding ``name``."""
    if not isinstance(record, dict):
        raise RecordError(f"{where}: expected a record ({{...}}), got {_type_name(record)}")
    if name not in record:
        raise RecordError(f"{where}: the field {name!r} is missing")
    return record[name]


def integer(record: object, name: str, where: str, low: int | None = None) -> int:
    """An int field (not a bool, not a float), at least ``low`` when given."""
    value = field(record, name, where)
    if not isinstance(value, int) or isinstance(value, bool):
        raise RecordError(f"{where}.{name}: expected an integer, got {_type_name(value)}")
    if low is not None and value < low:
        raise RecordError(f"{where}.{name}: expected an integer >= {low}, got {value}")
    return value


def number(record: object, name: str, where: str, optional: bool = False) -> Any:
    """A finite float field (an int is accepted as a float); ``None`` too when ``optional``."""
    value = field(record, name, where)
    if value is None and optional:
        return None
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        wanted = "a number or null" if optional else "a number"
        raise RecordError(f"{where}.{name}: expected {wanted}, got {_type_name(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise RecordError(f"{where}.{name}: expected a finite number, got {value}")
    return value


def boolean(record: object, name: str, where: str) -> bool:
    """A bool field (``true``/``false``, not 0/1 and not a string)."""
    value = field(record, name, where)
    if not isinstance(value, bool):
        raise RecordError(f"{where}.{name}: expected true or false, got {_type_name(value)}")
    return value


def text(record: object, name: str, where: str) -> str:
    """A str field."""
    value = field(record, name, where)
    if not isinstance(value, str):
        raise RecordError(f"{where}.{name}: expected a string, got {_type_name(value)}")
    return value


def items(record: object, name: str, where: str) -> list:
    """A list field."""
    value = field(record, name, where)
    if not isinstance(value, list):
        raise RecordError(f"{where}.{name}: expected a list ([...]), got {_type_name(value)}")
    return value


def integers(record: object, name: str, where: str, length: int | None = None) -> list[int]:
    """A list field of ints (of exactly ``length`` ints when given)."""
    return int_list(items(record, name, where), f"{where}.{name}", length)


def int_list(values: object, where: str, length: int | None = None) -> list[int]:
    """``values`` itself, which must be a list of ints (of exactly ``length`` when given)."""
    if not isinstance(values, list):
        raise RecordError(f"{where}: expected a list ([...]), got {_type_name(values)}")
    for index, value in enumerate(values):
        if not isinstance(value, int) or isinstance(value, bool):
            raise RecordError(f"{where}[{index}]: expected an integer, got {_type_name(value)}")
    if length is not None and len(values) != length:
        raise RecordError(f"{where}: expected {length} integers, got {len(values)}")
    return values


def numbers(record: object, name: str, where: str) -> list[float]:
    """A list field of finite numbers (ints accepted), as floats."""
    values = items(record, name, where)
    out = []
    for index, value in enumerate(values):
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            found = _type_name(value)
            raise RecordError(f"{where}.{name}[{index}]: expected a number, got {found}")
        if not math.isfinite(value):
            raise RecordError(f"{where}.{name}[{index}]: expected a finite number, got {value}")
        out.append(float(value))
    return out
