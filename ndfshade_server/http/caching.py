"""HTTP caching: strong ETags for answers whose bytes a URL fixes, 304 on If-None-Match, static revalidation.

A content-addressed answer (a material, its NDF, a thumbnail or packed mesh of one) never
changes under its URL, so its ETag is derived from what determines its bytes (the cache key,
which carries the cache version) and a conditional GET is answered 304 without rendering or
reading anything but the id's presence.
"""

from __future__ import annotations

import hashlib

from fastapi import Request, Response
from fastapi.staticfiles import StaticFiles
from starlette.types import Scope

IMMUTABLE = "public, max-age=31536000, immutable"


def etag(*parts: object) -> str:
    """A strong entity tag for the answer that `parts` determine."""
    return '"' + hashlib.sha256(repr(parts).encode("utf-8")).hexdigest()[:32] + '"'


def matches(request: Request, tag: str) -> bool:
    """Whether the request's If-None-Match names `tag` (weak comparison, as RFC 9110 §13.1.2 asks)."""
    header = request.headers.get("if-none-match")
    if header is None:
        return False
    if header.strip() == "*":
        return True
    return tag in {candidate.strip().removeprefix("W/") for candidate in header.split(",")}


def validators(tag: str, cache_control: str = IMMUTABLE) -> dict[str, str]:
    """The caching headers of an answer tagged `tag`."""
    return {"etag": tag, "cache-control": cache_control}


def not_modified(tag: str, cache_control: str = IMMUTABLE) -> Response:
    """304 with the validators and no body."""
    return Response(status_code=304, headers=validators(tag, cache_control))


class RevalidatedStaticFiles(StaticFiles):
    """Static files that browsers revalidate on every use (ETag/Last-Modified give 304s): they are not fingerprinted."""

    async def get_response(self, path: str, scope: Scope) -> Response:
        response = await super().get_response(path, scope)
        response.headers.setdefault("cache-control", "no-cache")
        return response
