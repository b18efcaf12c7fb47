"""oEmbed (https://oembed.com, §2) for share links: which URLs are ours, and the `rich` answer with the iframe.

A share link `{base}/m/{id}` (with or without its `#view=` fragment) is embedded as an iframe
of `{base}/embed/{id}` carrying the same fragment, so the embed shows the shared view. `base`
is the server's public URL (or the address the request reached), compared exactly: scheme,
host and port. The answer honours `maxwidth`/`maxheight` by scaling the default 4:3 frame down.
"""

from __future__ import annotations

import html
import re
from typing import Any
from urllib.parse import urlsplit

from ndfshade_core.errors import InputError

DEFAULT_WIDTH, DEFAULT_HEIGHT = 480, 360
MAX_URL_LENGTH = 8192
THUMBNAIL_MAX = 512
_SHARE_PATH = re.compile(r"^/m/([0-9a-f]{32})$")
# encodeURIComponent's output (static/js/app/state.js encodeViewFragment): safe inside an attribute too
_VIEW_FRAGMENT = re.compile(r"^view=[A-Za-z0-9%._~!*'()-]*$")


def share_link_id(url: str, base: str) -> tuple[str, str]:
    """(material id, fragment or "") of a share link on this server; anything else is refused naming `url`."""
    if len(url) > MAX_URL_LENGTH:
        raise InputError(f"is longer than {MAX_URL_LENGTH} characters", "url")
    try:
        parts, ours = urlsplit(url), urlsplit(base)
        port, our_port = parts.port, ours.port
    except ValueError as exc:
        raise InputError("is not a URL", "url") from exc
    if (
        (parts.scheme, parts.hostname, port) != (ours.scheme, ours.hostname, our_port)
        or parts.username
        or parts.password
    ):
        raise InputError(f"is not a share link of this server (expected {base}/m/<id>)", "url")
    match = _SHARE_PATH.match(parts.path)
    if match is None or parts.query:
        raise InputError(f"is not a share link (expected {base}/m/<id>)", "url")
    if parts.fragment and not _VIEW_FRAGMENT.match(parts.fragment):
        raise InputError("has a fragment that is not a share link's #view=", "url")
    return match.group(1), parts.fragment


def frame_size(maxwidth: int | None, maxheight: int | None) -> tuple[int, int]:
    """The iframe's size: the default 4:3 frame, scaled down (never up) to fit maxwidth × maxheight."""
    limits = ((maxwidth, DEFAULT_WIDTH), (maxheight, DEFAULT_HEIGHT))
    scale = min([1.0, *(limit / default for limit, default in limits if limit is not None)])
    return max(1, int(DEFAULT_WIDTH * scale)), max(1, int(DEFAULT_HEIGHT * scale))


def rich_answer(
    base: str,
    material_id: str,
    fragment: str,
    name: str,
    maxwidth: int | None,
    maxheight: int | None,
    thumbnail_min: int,
) -> dict[str, Any]:
    """The oEmbed 1.0 `rich` answer: an iframe of the embed viewer, its size and a square thumbnail
    (the frame's smaller side, within [thumbnail_min, 512])."""
    width, height = frame_size(maxwidth, maxheight)
    src = f"{base}/embed/{material_id}" + (f"#{fragment}" if fragment else "")
    frame = (
        f'<iframe src="{html.escape(src, quote=True)}" width="{width}" height="{height}" '
        f'title="{html.escape(name, quote=True)} · ndfshade" style="border:0" loading="lazy" '
        'allow="fullscreen"></iframe>'
    )
    thumbnail = max(thumbnail_min, min(THUMBNAIL_MAX, width, height))
    return {
        "version": "1.0",
        "type": "rich",
        "provider_name": "ndfshade",
        "provider_url": f"{base}/",
        "title": name,
        "html": frame,
        "width": width,
        "height": height,
        "thumbnail_url": f"{base}/api/materials/{material_id}/thumbnail.png?size={thumbnail}",
        "thumbnail_width": thumbnail,
        "thumbnail_height": thumbnail,
    }
