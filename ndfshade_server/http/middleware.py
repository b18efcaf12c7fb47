"""ASGI middleware: security headers on every answer, HEAD as GET (bodies: `bodies.BodyGate`)."""

from __future__ import annotations

from typing import Any, Awaitable, Callable

Scope = dict[str, Any]
Message = dict[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]

_POLICY = (
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
    "connect-src 'self'; worker-src 'self' blob:; object-src 'none'; base-uri 'none'; "
    "frame-ancestors {ancestors}; form-action 'self'"
)
CSP = _POLICY.format(ancestors="'none'")
# The embed viewer (/embed/{id}) is the one page meant to be framed, by any site.
EMBED_PREFIX = "/embed/"
EMBED_CSP = _POLICY.format(ancestors="*")
# Headers every answer gets unless the route set its own. X-Frame-Options repeats the CSP's
# frame-ancestors for browsers that predate it; it is left off the embed viewer, which any site
# may frame (and fetch: its resource policy is cross-origin). Images are cross-origin readable
# (share previews embed thumbnails elsewhere) where the route says so.
DEFAULT_HEADERS = (
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"strict-origin-when-cross-origin"),
    (b"x-frame-options", b"DENY"),
    (b"permissions-policy", b"camera=(), microphone=(), geolocation=(), payment=(), usb=()"),
    (b"cross-origin-opener-policy", b"same-origin"),
    (b"cross-origin-resource-policy", b"same-origin"),
)
EMBED_HEADERS = tuple(
    (name, b"cross-origin" if name == b"cross-origin-resource-policy" else value)
    for name, value in DEFAULT_HEADERS
    if name != b"x-frame-options"
)


class SecurityHeaders:
    """Add the CSP and `DEFAULT_HEADERS` (on /embed/*: `EMBED_CSP` and `EMBED_HEADERS`), each unless the
    route set its own (e.g. /docs' CSP)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            return await self.app(scope, receive, send)

        embed = scope.get("path", "").startswith(EMBED_PREFIX)
        policy, defaults = (EMBED_CSP, EMBED_HEADERS) if embed else (CSP, DEFAULT_HEADERS)

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = list(message.get("headers", []))
                names = {name.lower() for name, _ in headers}
                headers += [
                    (name, value)
                    for name, value in ((b"content-security-policy", policy.encode()), *defaults)
                    if name not in names
                ]
                message = {**message, "headers": headers}
            await send(message)

        await self.app(scope, receive, send_with_headers)


class HeadAsGet:
    """Answer HEAD like GET without the body (link-preview bots probe og:image URLs with HEAD)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] != "HEAD":
            return await self.app(scope, receive, send)

        async def send_headers_only(message: Message) -> None:
            if message["type"] == "http.response.body":
                message = {**message, "body": b""}
            await send(message)

        await self.app({**scope, "method": "GET"}, receive, send_headers_only)
