"""What a rerun repeats: records without their wall-clock fields.

A module, not a fixture: the reliability and the study tests compare files with it, and plain
functions read more simply there than a fixture that returns a function."""


def without_seconds(value):
    """``value`` (JSON-like: dicts, lists, scalars) without its wall-clock fields, the keys
    that name seconds, at any depth: no rerun repeats them."""
    if isinstance(value, dict):
        return {k: without_seconds(v) for k, v in value.items() if "seconds" not in k}
    if isinstance(value, list):
        return [without_seconds(v) for v in value]
    return value
