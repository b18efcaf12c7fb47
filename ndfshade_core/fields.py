"""Small typed readers for JSON objects that name the offending field on every error."""

from __future__ import annotations

import math
from collections.abc import Collection
from typing import Any

from .errors import InputError


def require_object(value: Any, field: str, allowed: set[str], required: Collection[str] = ()) -> dict:
    """`value` must be a JSON object with only `allowed` keys and all `required` keys."""
    if not isinstance(value, dict):
        raise InputError(f"must be an object, got {type_name(value)}", field or None)
    for key in value:
        if key not in allowed:
            raise InputError(f"unknown field (allowed: {', '.join(sorted(allowed))})", join(field, key))
    for key in sorted(required):
        if key not in value:
            raise InputError("is required", join(field, key))
    return value


def read_number(value: Any, field: str, low: float = -math.inf, high: float = math.inf) -> float:
    """A finite JSON number in [low, high] (bools are not numbers)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"must be a number, got {type_name(value)}", field)
    number = float(value)
    if not math.isfinite(number):
        raise InputError("must be finite", field)
    if not low <= number <= high:
        raise InputError(f"must be in [{low:g}, {high:g}], got {number:g}", field)
    return number


def read_int(value: Any, field: str, low: int, high: int) -> int:
    """A JSON integer in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise InputError(f"must be an integer, got {type_name(value)}", field)
    if not low <= value <= high:
        raise InputError(f"must be in [{low}, {high}], got {value}", field)
    return value


def read_vec3(value: Any, field: str, low: float = -math.inf, high: float = math.inf) -> tuple[float, float, float]:
    """A list of exactly three finite numbers, each in [low, high]."""
    if not isinstance(value, list) or len(value) != 3:
        raise InputError("must be a list of 3 numbers", field)
    x, y, z = (read_number(c, f"{field}[{i}]", low, high) for i, c in enumerate(value))
    return (x, y, z)


def read_bool(value: Any, field: str) -> bool:
    """A JSON boolean."""
    if not isinstance(value, bool):
        raise InputError(f"must be true or false, got {type_name(value)}", field)
    return value


def read_str(value: Any, field: str, max_length: int, choices: tuple[str, ...] | None = None) -> str:
    """A JSON string of at most `max_length` characters, optionally one of `choices`."""
    if not isinstance(value, str):
        raise InputError(f"must be a string, got {type_name(value)}", field)
    if len(value) > max_length:
        raise InputError(f"is longer than {max_length} characters", field)
    if choices is not None and value not in choices:
        raise InputError(f"must be one of {', '.join(choices)}, got {value!r}", field)
    return value


def join(parent: str, key: str) -> str:
    """Dotted field path."""
    return f"{parent}.{key}" if parent else key


def type_name(value: Any) -> str:
    """JSON name of a Python value's type, for messages."""
    return {
        dict: "object",
        list: "array",
        str: "string",
        bool: "boolean",
        int: "number",
        float: "number",
        type(None): "null",
    }.get(type(value), type(value).__name__)
