"""Parse a JSON request body within the limits: strict numbers, bounded depth and lengths."""

from __future__ import annotations

import json
from typing import Any

from ndfshade_core.errors import InputError

from ..limits import Limits


def parse_json(body: bytes, limits: Limits) -> Any:
    """The decoded body; InputError (400) for invalid JSON, NaN/Infinity, too deep or too long."""
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError("request body is not UTF-8 JSON", "body") from None
    try:
        value = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"request body is not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}", "body"
        ) from None
    except RecursionError:
        raise InputError(f"JSON nesting is deeper than {limits.json_depth}", "body") from None
    check_shape(value, limits)
    return value


def check_shape(value: Any, limits: Limits) -> None:
    """Depth ≤ json_depth and every array/object ≤ json_items entries (iterative, no recursion)."""
    stack: list[tuple[Any, int, str]] = [(value, 1, "")]
    while stack:
        node, depth, path = stack.pop()
        if not isinstance(node, (dict, list)):
            continue
        if depth > limits.json_depth:
            raise InputError(f"JSON nesting is deeper than {limits.json_depth}", path or "body")
        if len(node) > limits.json_items:
            raise InputError(f"has {len(node)} entries, above the limit of {limits.json_items}", path or "body")
        items = node.items() if isinstance(node, dict) else enumerate(node)
        for key, child in items:
            child_path = f"{path}.{key}" if isinstance(node, dict) else f"{path}[{key}]"
            stack.append((child, depth + 1, child_path.lstrip(".")))


def _reject_constant(name: str) -> None:
    raise InputError(f"{name} is not a valid JSON number", "body")
