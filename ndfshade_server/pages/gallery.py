"""The gallery's wire format: opaque keyset cursors over (created, id) and the JSON of a listed material.

A cursor is the key of the last material a page showed, packed as a big-endian float64 and
the id's 16 bytes, base64url without padding (32 characters). Clients pass it back as they
got it; a cursor that does not decode, or names a key newer than every stored material (no
page ever issued it), is refused naming `cursor`.
"""

from __future__ import annotations

import base64
import binascii
import math
import re
import struct
from typing import Any

from ndfshade_core.errors import InputError

DEFAULT_LIMIT = 24
MAX_LIMIT = 100
THUMBNAIL_SIZE = 256
_KEY = struct.Struct(">d16s")
_CURSOR = re.compile(r"^[A-Za-z0-9_-]{32}$")

Key = tuple[float, str]


def encode_cursor(key: Key) -> str:
    """The opaque cursor of a (created, id) key."""
    return base64.urlsafe_b64encode(_KEY.pack(key[0], bytes.fromhex(key[1]))).decode("ascii").rstrip("=")


def decode_cursor(text: str, newest: Key | None) -> Key:
    """The key of a cursor; `newest` is the newest stored key (a cursor past it is from the future)."""
    if not _CURSOR.match(text):
        raise InputError("is not a cursor this server issued (32 base64url characters)", "cursor")
    try:
        created, raw_id = _KEY.unpack(base64.urlsafe_b64decode(text + "=" * (-len(text) % 4)))
    except (binascii.Error, struct.error) as exc:
        raise InputError("is not a cursor this server issued", "cursor") from exc
    if not math.isfinite(created) or created < 0:
        raise InputError("is not a cursor this server issued", "cursor")
    key = (created, raw_id.hex())
    if newest is None or key > newest:
        raise InputError("is from the future: it names a point after the newest material", "cursor")
    return key


def listed(item: dict[str, Any]) -> dict[str, Any]:
    """A material as the gallery lists it: id, name, created, parent ({"id", "name"} or None), remix count,
    share and thumbnail URLs."""
    parent = None if item["parent"] is None else {"id": item["parent"], "name": item["parent_name"]}
    return {
        "id": item["id"],
        "name": item["name"],
        "created": item["created"],
        "parent": parent,
        "remixes": item["remixes"],
        "url": f"/m/{item['id']}",
        "thumbnail_url": f"/api/materials/{item['id']}/thumbnail.png?size={THUMBNAIL_SIZE}",
    }


def page_answer(items: list[dict[str, Any]], limit: int) -> dict[str, Any]:
    """The answer for a page fetched with `limit + 1` rows: the first `limit`, and the cursor of the next page."""
    shown = items[:limit]
    more = len(items) > limit
    return {
        "materials": [listed(item) for item in shown],
        "next_cursor": encode_cursor((shown[-1]["created"], shown[-1]["id"])) if more else None,
    }
