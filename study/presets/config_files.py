"""TOML settings files, read and written generically over a dataclass's fields.

A file is a flat table: one key per dataclass field, with the field's name. Reading checks
every key and value against the field's type hint (``int``, ``float``, ``str``, ``bool``,
``X | None``, ``tuple[X, ...]``, ``list[X]``, ``Literal[...]``) and, where given, a range
(``Bounds``) or a set of choices, so a field added to the dataclass (with a default) is
settable from a file with no other change. Every refusal is a ``ConfigFileError`` naming the
file, the key, what was expected and what the file holds.

A leaf module: the standard library only (``tomllib``; ``tomli`` on Python 3.10).
"""

from __future__ import annotations

import difflib
import json
import math
import re
import sys
import types
import typing
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Literal, Union, get_args, get_origin

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


class ConfigFileError(ValueError):
    """A settings file (or setting) that cannot be used; the message names the file and key."""


@dataclass(frozen=True)
class Bounds:
    """The allowed range of a number: ``low <= value <= high`` (either end may be open)."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False  #: ``low < value`` instead of ``low <= value``

    def __contains__(self, value: float) -> bool:
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            return False
        return self.high is None or value <= self.high

    def __str__(self) -> str:
        if self.high is None:
            return f"{'greater than' if self.low_open else 'at least'} {self.low:g}"
        if self.low is None:
            return f"at most {self.high:g}"
        return f"in {'(' if self.low_open else '['}{self.low:g}, {self.high:g}]"


class _Mismatch(Exception):
    """A value that does not have the type a field wants (internal to ``convert``)."""


def read_toml(path: str | Path) -> dict[str, Any]:
    """The table of a TOML file.

    Raises:
        ConfigFileError: the file cannot be read, or is not valid TOML (naming the line).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigFileError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigFileError(f"{path}: cannot read it: {exc}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigFileError(
            f"{path}: {_where(exc, text)}not valid TOML: {_reason(exc)}"
        ) from None


def _where(exc: Exception, text: str) -> str:
    """``line L, column C: `` of a TOML error (``tomllib`` puts it in its message)."""
    found = re.search(r"\(at line (\d+), column (\d+)\)", str(exc))
    if found:
        return f"line {found.group(1)}, column {found.group(2)}: "
    if "(at end of document)" in str(exc):
        return f"line {max(1, len(text.splitlines()))} (the end of the file): "
    return ""


def _reason(exc: Exception) -> str:
    return re.sub(r"\s*\(at (line \d+, column \d+|end of document)\)", "", str(exc))


def field_hints(cls: type) -> dict[str, Any]:
    """Field name -> resolved type hint, in the dataclass's field order."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in fields(cls)}


def convert_table(
    table: Mapping[str, Any],
    hints: Mapping[str, Any],
    source: str,
    bounds: Mapping[str, Bounds] | None = None,
    choices: Mapping[str, Collection[str]] | None = None,
) -> dict[str, Any]:
    """``table``'s values, each checked and converted to its key's type hint (an ``int`` for
    a ``float`` field becomes a float; an array for a tuple field becomes a tuple).

    Raises:
        ConfigFileError: naming ``source`` and the key: an unknown key (with the closest known
            one and the list of known keys), a value of the wrong type, out of ``bounds`` or
            not one of ``choices``.
    """
    unknown = [key for key in table if key not in hints]
    if unknown:
        message = unknown_key_message(unknown[0], hints, source)
        if isinstance(table[unknown[0]], dict):
            message += f" ([{unknown[0]}] is a table: the file takes flat keys, no tables)"
        raise ConfigFileError(message)
    return {
        key: check_value(key, value, hints[key], source, bounds, choices)
        for key, value in table.items()
    }


def unknown_key_message(key: str, known: Iterable[str], source: str) -> str:
    """``source: unknown key 'kye' (did you mean 'key'?); known keys: ...``."""
    known = list(known)
    close = difflib.get_close_matches(key, known, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"{source}: unknown key {key!r}{hint}; known keys: {', '.join(known)}"


def check_value(
    key: str,
    value: Any,
    hint: Any,
    source: str,
    bounds: Mapping[str, Bounds] | None = None,
    choices: Mapping[str, Collection[str]] | None = None,
) -> Any:
    """``value`` converted to ``hint``, inside ``bounds[key]`` and ``choices[key]`` if given.

    Raises:
        ConfigFileError: ``source: key must be <expected>, got <value> (<its type>)``.
    """
    try:
        converted = convert(hint, value)
    except _Mismatch:
        raise ConfigFileError(
            f"{source}: {key} must be {describe(hint)}, got {value!r} ({toml_type(value)})"
        ) from None
    limit = (bounds or {}).get(key)
    if limit is not None and converted is not None and converted not in limit:
        raise ConfigFileError(f"{source}: {key} must be {limit}, got {value!r}")
    allowed = (choices or {}).get(key)
    if allowed is not None and converted is not None:
        for item in converted if isinstance(converted, tuple | list) else [converted]:
            if item not in allowed:
                raise ConfigFileError(
                    f"{source}: {key} must be one of {', '.join(map(repr, allowed))}, got {item!r}"
                )
    return converted


def convert(hint: Any, value: Any) -> Any:
    """``value`` as the type ``hint`` names, or ``_Mismatch``; a non-finite float is refused."""
    origin = get_origin(hint)
    if hint is Any:
        return value
    if origin in (Union, types.UnionType):
        for arm in get_args(hint):
            if arm is type(None):
                continue
            try:
                return convert(arm, value)
            except _Mismatch:
                pass
        raise _Mismatch
    if origin is Literal:
        if value in get_args(hint):
            return value
        raise _Mismatch
    if origin in (tuple, list):
        if not isinstance(value, list | tuple):
            raise _Mismatch
        args = get_args(hint)
        if origin is tuple and args and args[-1] is not Ellipsis:  # a fixed-length tuple
            if len(args) != len(value):
                raise _Mismatch
            return tuple(convert(a, v) for a, v in zip(args, value))
        item = args[0] if args else Any
        items = [convert(item, v) for v in value]
        return tuple(items) if origin is tuple else items
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise _Mismatch
    if hint is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise _Mismatch
    if hint is float:
        if isinstance(value, int | float) and not isinstance(value, bool):
            if math.isfinite(value):
                return float(value)
        raise _Mismatch
    if hint is str:
        if isinstance(value, str):
            return value
        raise _Mismatch
    raise TypeError(f"a settings file cannot hold a field of type {hint!r}")


def describe(hint: Any) -> str:
    """What a type hint asks of a TOML value, in words (``an integer``, ``an array of ...``)."""
    origin = get_origin(hint)
    if origin in (Union, types.UnionType):
        return " or ".join(describe(a) for a in get_args(hint) if a is not type(None))
    if origin is Literal:
        return "one of " + ", ".join(map(repr, get_args(hint)))
    if origin in (tuple, list):
        args = [a for a in get_args(hint) if a is not Ellipsis]
        return f"an array of {_plural(describe(args[0]))}" if args else "an array"
    names = {bool: "true or false", int: "an integer", float: "a finite number", str: "a string"}
    return names.get(hint, str(hint))


def _plural(words: str) -> str:
    return {"an integer": "integers", "a finite number": "numbers", "a string": "strings",
            "true or false": "booleans"}.get(words, words)  # fmt: skip


def toml_type(value: Any) -> str:
    """The TOML name of a value's type (``a string``, ``a table``, ...)."""
    if isinstance(value, bool):
        return "a boolean"
    names = {int: "an integer", float: "a float", str: "a string", list: "an array",
             tuple: "an array", dict: "a table"}  # fmt: skip
    return names.get(type(value), f"a {type(value).__name__}")


def toml_value(value: Any) -> str:
    """One value written as TOML (a string quoted and escaped, a tuple as an array)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)  # repr keeps a float a float (10.0) and is exact
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # a JSON string is a TOML basic string
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} ({type(value).__name__}) to TOML")


def toml_lines(values: Mapping[str, Any]) -> list[str]:
    """``key = value`` lines; a key whose value is None (TOML has no null) becomes a comment
    saying it is not set, so reading the file back gives the field its default again."""
    return [
        f"# {key}: not set" if value is None else f"{key} = {toml_value(value)}"
        for key, value in values.items()
    ]
