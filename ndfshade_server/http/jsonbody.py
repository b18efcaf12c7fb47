"""Parse a JSON request body within the limits: strict numbers, bounded depth and lengths.

`LimitedJsonRoute` makes this the decoder of every JSON body a route's model validates:
FastAPI's own (`json.loads`) takes NaN, recurses without bound and turns any failure into a
message that names nothing.
"""

from __future__ import annotations

import json
from typing import Any, Callable, Coroutine

from fastapi import Request, Response
from fastapi.params import Form
from fastapi.routing import APIRoute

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


_UNREAD = object()


class LimitedJsonRequest(Request):
    """A request whose `json()` is `parse_json` under the app's limits (`services.Services`), decoded once."""

    decoded: Any = _UNREAD

    async def json(self) -> Any:
        if self.decoded is _UNREAD:
            limits: Limits = self.app.state.services.limits
            self.decoded = parse_json(await self.body(), limits)
        return self.decoded


class LimitedJsonRoute(APIRoute):
    """A route whose JSON body is decoded by `parse_json` before FastAPI validates it against the route's model,
    so a body that is no JSON, or too deep or long, is refused in its own words (InputError) naming `body`."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handler = super().get_route_handler()
        if self.body_field is None or isinstance(self.body_field.field_info, Form):
            return handler

        async def decode_first(request: Request) -> Response:
            limited = LimitedJsonRequest(request.scope, request.receive)
            await limited.json()
            return await handler(limited)

        return decode_first


def _reject_constant(name: str) -> None:
    raise InputError(f"{name} is not a valid JSON number", "body")
