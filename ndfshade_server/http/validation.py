"""Pydantic's validation errors as this server's errors: the dotted field name and a message in the core's words.

Only the first error is reported, as the core's parsers report the first problem they meet.
Its `loc` (``("body", "scene", "lights", 1, "direction")``) becomes ``scene.lights[1].direction``;
its type picks a message worded like `ndfshade_core.fields` ("must be a number, got string").
An `InputError` raised by a model's own rule names its field relative to that model.
"""

from __future__ import annotations

import types
from typing import Annotated, Any, Sequence, Union, get_args, get_origin, get_type_hints

from pydantic import BaseModel
from typing_extensions import is_typeddict

from ndfshade_core.errors import InputError
from ndfshade_core.fields import type_name

SOURCES = ("body", "query", "path", "header", "cookie")  # FastAPI's first loc part: where the value came from
# each error type's requirement, and what follows "got": the value's JSON type, the value when it is a
# number, or nothing (user text is never echoed back: a query string could carry markup)
TYPES = {
    "float_type": ("must be a number", "type"),
    "int_type": ("must be an integer", "type"),
    "bool_type": ("must be true or false", "type"),
    "string_type": ("must be a string", "type"),
    "model_type": ("must be an object", "type"),
    "model_attributes_type": ("must be an object", "type"),
    "dict_type": ("must be an object", "type"),
    "list_type": ("must be an array", "type"),
    "tuple_type": ("must be an array", "type"),
    "float_parsing": ("must be a number", None),
    "int_parsing": ("must be an integer", None),
    "int_from_float": ("must be an integer", "number"),
    "bool_parsing": ("must be true or false", None),
    "finite_number": ("must be finite", None),
    "missing": ("is required", None),
    "literal_error": ("must be {expected}", None),
    "too_short": ("must have at least {min_length} items, got {actual_length}", None),
    "too_long": ("must have at most {max_length} items, got {actual_length}", None),
    "string_too_short": ("must be at least {min_length} characters long", None),
    "string_too_long": ("is longer than {max_length} characters", None),
    "string_pattern_mismatch": ("must match {pattern}", None),
    "greater_than_equal": ("must be at least {ge}", "number"),
    "less_than_equal": ("must be at most {le}", "number"),
    "greater_than": ("must be above {gt}", "number"),
    "less_than": ("must be below {lt}", "number"),
}


def first_error(errors: Sequence[Any], body_type: Any = None) -> tuple[str, str | None]:
    """The message and field of the first of FastAPI's validation `errors`; `body_type` is the route's body
    model, which names the fields allowed where an unknown one was sent."""
    if not errors:
        return "invalid request", None
    error = errors[0]
    loc = list(error.get("loc", ()))
    source = loc.pop(0) if loc and loc[0] in SOURCES else None
    cause = (error.get("ctx") or {}).get("error")
    if isinstance(cause, InputError):
        return cause.message, _join(field_name(loc), cause.field)
    if error.get("type") == "extra_forbidden":
        allowed = _keys_at(body_type, loc[:-1]) if source == "body" else []
        return "unknown field" + (f" (allowed: {', '.join(sorted(allowed))})" if allowed else ""), field_name(loc)
    return message(error), field_name(loc)


def field_name(loc: Sequence[str | int]) -> str | None:
    """``("scene", "lights", 1, "direction")`` → ``scene.lights[1].direction``; None for the whole body."""
    name = ""
    for part in loc:
        name += f"[{part}]" if isinstance(part, int) else f".{part}"
    return name.lstrip(".") or None


def message(error: dict[str, Any]) -> str:
    """One error's message in the core's wording; for a type not listed, its own (first letter lowered)."""
    listed = TYPES.get(error.get("type", ""))
    if listed is None:
        text = str(error.get("msg", "invalid value"))
        return text[:1].lower() + text[1:]
    template, got = listed
    text = template.format(**{key: _number(value) for key, value in (error.get("ctx") or {}).items()})
    value = error.get("input")
    if got == "type":
        return f"{text}, got {type_name(value)}"
    if got == "number" and isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{text}, got {_number(value)}"
    return text


def _join(parent: str | None, child: str | None) -> str | None:
    """A field named relative to `parent` (``sphere[2]`` or ``scene.width``) from the request's top."""
    if not parent or not child:
        return parent or child
    return f"{parent}{child}" if child.startswith("[") else f"{parent}.{child}"


def _number(value: Any) -> Any:
    """A bound from an error's context as the core writes it (1000, not 1000.0)."""
    return f"{value:g}" if isinstance(value, float) else value


def _keys_at(kind: Any, loc: Sequence[str | int]) -> list[str]:
    """The keys the object at `loc` inside a value of type `kind` may have (empty where that is unknown)."""
    for part in loc:
        kind = _bare(kind)
        if isinstance(part, int):
            args = get_args(kind)
            kind = args[0] if get_origin(kind) is list and args else None
        else:
            kind = _members(kind).get(part)
    return list(_members(_bare(kind)))


def _members(kind: Any) -> dict[str, Any]:
    """The fields of a model or a TypedDict, by name, with their types."""
    if isinstance(kind, type) and issubclass(kind, BaseModel):
        return {name: info.annotation for name, info in kind.model_fields.items()}
    if is_typeddict(kind):
        return get_type_hints(kind)
    return {}


def _bare(kind: Any) -> Any:
    """`kind` without Annotated metadata and without the None of an optional."""
    while True:
        origin = get_origin(kind)
        if origin is Annotated:
            kind = get_args(kind)[0]
        elif origin in (Union, types.UnionType):
            present = [arg for arg in get_args(kind) if arg is not type(None)]
            if len(present) != 1:
                return kind
            kind = present[0]
        else:
            return kind
