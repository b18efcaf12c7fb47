"""Request bodies, bounded before the app sees them, and requests cancelled when their client leaves.

`BodyGate` (ASGI middleware) matches the route first, so a body sent to an unknown path (404),
with the wrong method (405) or to a route that takes none (413) is refused without being read;
a body route checks the Content-Type (415) and the declared Content-Length (413). Bodies are
received in slots per kind (`BodyRule.slots`: file uploads, JSON), at most `slots[kind]` at once
(503 + Retry-After beyond), so slow mesh uploads cannot starve material writes. A body streams
into a temporary file past `SPOOL_BYTES`, so memory stays bounded however many arrive; one that
goes `body_timeout_s` without a byte, that averages less than `body_min_rate` bytes/s past its
first `body_timeout_s`, or that takes more than `body_deadline_s` in all is answered 408 (a
trickle of one byte every few seconds cannot hold a slot for long). Early answers go out at once and then
drain a bounded amount of the body before the connection closes, so a client that sends its
whole body before reading (Python's urllib) reads the JSON error instead of a reset.

With the body in, the app runs as a task that is cancelled when the client hangs up, so
work nobody waits for any more is dropped (`queue.flights`, `queue.pool` carry the cancellation on).
"""

from __future__ import annotations

import asyncio
import json
import tempfile
from dataclasses import dataclass
from typing import IO, Iterable, Iterator

from starlette.routing import BaseRoute, Match, Router

from ..cache.disk import DISK_FULL_ERRNOS
from .middleware import ASGIApp, Message, Receive, Scope, Send

SPOOL_BYTES = 1024 * 1024  # bodies past this go to a temporary file
REPLAY_CHUNK = 256 * 1024
DRAIN_BYTES = 128 * 1024 * 1024  # most body read (and dropped) after an early answer
DRAIN_S = 10.0  # longest time spent draining after an early answer
RETRY_AFTER_S = 5


@dataclass(frozen=True)
class BodyRule:
    """A route that reads a body: its byte limit, the media types it accepts, and the kind of slot it takes."""

    limit: int
    media_types: tuple[str, ...]
    slots: str = "upload"


@dataclass(frozen=True)
class BodyPace:
    """How slowly a body may arrive: the longest gap between bytes, the least mean rate past the
    first gap's length, and the longest time in all."""

    timeout_s: float
    min_rate: float
    deadline_s: float

    def allowed_s(self, size: int) -> float:
        """Seconds a body may have taken when `size` bytes of it have arrived."""
        return min(self.deadline_s, self.timeout_s + size / self.min_rate)


class _Refused(Exception):
    """An answer given before the app runs."""

    def __init__(
        self,
        status: int,
        message: str,
        field: str | None = "body",
        drain: bool = True,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(message)
        self.status, self.message, self.field, self.drain = status, message, field, drain
        self.headers = headers or {}


class BodyGate:
    """Check, bound and spool request bodies; run the app cancellable on disconnect (module docstring)."""

    def __init__(
        self, app: ASGIApp, router: Router, rules: dict[str, BodyRule], slots: dict[str, int], pace: BodyPace
    ) -> None:
        self.app = app
        self.router = router
        self.rules = rules
        self.slots = slots
        self.pace = pace
        self.receiving = {kind: 0 for kind in slots}

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        spool: IO[bytes] = tempfile.SpooledTemporaryFile(max_size=SPOOL_BYTES)
        try:
            try:
                size = await self._take_body(scope, receive, spool)
            except _Refused as refused:
                return await _answer_early(refused, receive, send, self.pace.timeout_s)
            if size is None:
                return  # the client went away while sending
            spool.seek(0)
            await _run_cancellable(self.app, scope, receive, send, spool, size)
        finally:
            spool.close()

    async def _take_body(self, scope: Scope, receive: Receive, spool: IO[bytes]) -> int | None:
        """Read the body into `spool` within its route's rule: its size, or None if the client left."""
        declared = _header(scope, b"content-length")
        announced = (declared is not None and declared != b"0") or _header(scope, b"transfer-encoding") is not None
        if not announced:
            return await self._receive(receive, spool, 0)
        rule = self._rule(scope)
        media_type = (_header(scope, b"content-type") or b"").split(b";")[0].strip().lower().decode("latin-1")
        if media_type not in rule.media_types:
            raise _Refused(
                415,
                f"request body must be {' or '.join(rule.media_types)}, not {media_type or 'untyped'}",
                "content-type",
            )
        if declared is not None and declared.isdigit() and int(declared) > rule.limit:
            raise _Refused(413, f"request body is larger than the limit of {rule.limit} bytes")
        kind = rule.slots
        if self.receiving[kind] >= self.slots[kind]:
            noun = "uploads" if kind == "upload" else f"{kind} bodies"
            raise _Refused(
                503,
                f"the server is receiving {self.slots[kind]} {noun} already; retry after {RETRY_AFTER_S} s",
                None,
                headers={"retry-after": str(RETRY_AFTER_S)},
            )
        self.receiving[kind] += 1
        try:
            return await self._receive(receive, spool, rule.limit)
        finally:
            self.receiving[kind] -= 1

    def _rule(self, scope: Scope) -> BodyRule:
        """The body rule of the route this request matches; refuses unknown paths, methods, body-less routes."""
        for route in flat_routes(self.router.routes):
            match, _ = route.matches(scope)
            if match is Match.FULL:
                rule = self.rules.get(getattr(route, "path", ""))
                if rule is None:
                    raise _Refused(413, f"{scope['method']} {scope['path']} takes no request body")
                return rule
        allowed = allowed_methods(self.router.routes, scope)
        if allowed:
            raise _Refused(405, "method not allowed", None, headers={"allow": allowed})
        raise _Refused(404, "not found", None)

    async def _receive(self, receive: Receive, spool: IO[bytes], limit: int) -> int | None:
        """Copy body chunks into `spool` up to `limit` bytes, each within the body timeout and the
        whole at the pace's rate and deadline."""
        loop = asyncio.get_running_loop()
        began, size = loop.time(), 0
        while True:
            left = began + self.pace.allowed_s(size) - loop.time()
            wait = min(self.pace.timeout_s, left)
            try:
                if wait <= 0:
                    raise asyncio.TimeoutError
                message = await asyncio.wait_for(receive(), wait)
            except asyncio.TimeoutError:
                # a body still trickling in is drained (bounded) so its client reads the 408, not a reset
                raise _Refused(408, self._too_slow(wait, size), drain=wait < self.pace.timeout_s) from None
            if message["type"] == "http.disconnect":
                return None
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > limit:
                if limit == 0:
                    raise _Refused(413, "this route takes no request body")
                raise _Refused(413, f"request body is larger than the limit of {limit} bytes")
            try:
                spool.write(chunk)
            except OSError as exc:
                if exc.errno in DISK_FULL_ERRNOS:
                    raise _Refused(507, "the server's disk is full: cannot hold the request body", None) from None
                raise
            if not message.get("more_body", False):
                return size

    def _too_slow(self, waited: float, size: int) -> str:
        """Why a body was cut off: a gap, its total time, or its mean rate."""
        if waited >= self.pace.timeout_s:
            return f"request body stopped arriving (nothing for {self.pace.timeout_s:g} s)"
        if self.pace.allowed_s(size) >= self.pace.deadline_s:
            return f"request body took longer than {self.pace.deadline_s:g} s in all"
        return (
            f"request body arrives slower than {self.pace.min_rate:g} bytes/s ({size} bytes in "
            f"{self.pace.allowed_s(size):.0f} s)"
        )


def allowed_methods(routes: Iterable[BaseRoute], scope: Scope) -> str:
    """The `Allow` header for the request's path: the methods of every route on it (HEAD with GET,
    which `middleware.HeadAsGet` answers); empty when no route has the path. Starlette's own 405
    names only the first route's methods (`POST` on /api/materials, whose GET is another route)."""
    methods: set[str] = set()
    for route in flat_routes(routes):
        if route.matches(scope)[0] is not Match.NONE:  # PARTIAL: the path matches, the method does not
            methods |= set(getattr(route, "methods", ()) or ())
    if "GET" in methods:
        methods.add("HEAD")
    return ", ".join(sorted(methods))


def flat_routes(routes: Iterable[BaseRoute]) -> Iterator[BaseRoute]:
    """The routes themselves, included routers opened: FastAPI from 0.16x keeps an included router
    as one entry holding it (`original_router`, no prefix here), where older ones copied its routes in."""
    for route in routes:
        included = getattr(route, "original_router", None)
        yield from flat_routes(included.routes) if included is not None else (route,)


async def _answer_early(refused: _Refused, receive: Receive, send: Send, idle_s: float) -> None:
    """Send the JSON error at once, then drain a bounded amount of body before the connection closes."""
    body = json.dumps({"error": refused.message, "field": refused.field}).encode()
    headers = [
        (b"content-type", b"application/json"),
        (b"content-length", str(len(body)).encode()),
        (b"connection", b"close"),
        *((k.encode(), v.encode()) for k, v in refused.headers.items()),
    ]
    await send({"type": "http.response.start", "status": refused.status, "headers": headers})
    await send({"type": "http.response.body", "body": body, "more_body": True})
    if refused.drain:
        await _drain(receive, idle_s)
    await send({"type": "http.response.body", "body": b""})


async def _drain(receive: Receive, idle_s: float) -> None:
    """Read and drop the rest of the body: at most DRAIN_BYTES, for at most DRAIN_S, none idle past `idle_s`."""
    loop = asyncio.get_running_loop()
    deadline = loop.time() + DRAIN_S
    dropped = 0
    while dropped <= DRAIN_BYTES:
        try:
            message = await asyncio.wait_for(receive(), min(idle_s, max(0.0, deadline - loop.time())))
        except asyncio.TimeoutError:
            return
        if message["type"] == "http.disconnect" or not message.get("more_body", False):
            return
        dropped += len(message.get("body", b""))


async def _run_cancellable(
    app: ASGIApp, scope: Scope, receive: Receive, send: Send, spool: IO[bytes], size: int
) -> None:
    """Run the app on the spooled body; cancel it if the client disconnects before the answer is sent."""
    gone = asyncio.Event()
    answered = False
    replayed = False
    sent = 0

    async def replay() -> Message:
        nonlocal replayed, sent
        if not replayed:
            chunk = spool.read(REPLAY_CHUNK)
            sent += len(chunk)
            replayed = sent >= size
            return {"type": "http.request", "body": chunk, "more_body": not replayed}
        await gone.wait()
        return {"type": "http.disconnect"}

    async def tracked_send(message: Message) -> None:
        nonlocal answered
        if message["type"] == "http.response.body" and not message.get("more_body", False):
            answered = True
        await send(message)

    task = asyncio.ensure_future(app(scope, replay, tracked_send))

    async def watch() -> None:
        while (await receive())["type"] != "http.disconnect":
            pass
        gone.set()
        if not answered:
            task.cancel()

    watcher = asyncio.ensure_future(watch())
    try:
        await asyncio.shield(task)
    except asyncio.CancelledError:
        if not gone.is_set():  # this request itself is being cancelled (server shutdown)
            task.cancel()
            raise
        try:
            await task
        except asyncio.CancelledError:
            pass
    finally:
        watcher.cancel()


def _header(scope: Scope, name: bytes) -> bytes | None:
    for key, value in scope.get("headers", []):
        if key.lower() == name:
            return value
    return None
