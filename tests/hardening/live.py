"""Hardening helpers: store counts, cache files, material builders.

Every hardening test talks HTTP to a live server on loopback (tests/live_server.py, no app
objects in process), so what is tested is what a hostile client sees; the store is checked by
reading its SQLite file directly.
"""

from __future__ import annotations

import base64
import sqlite3
from pathlib import Path
from typing import Any

import numpy as np

from ndfshade_core.imageio import encode_png8
from ndfshade_core.material import MATERIAL_FORMAT, canonical_json
from ndfshade_core.ndf.presets import beckmann


def store_counts(data_dir: Path) -> dict[str, int]:
    """Rows per table in the server's SQLite store, read through a read-only connection."""
    path = data_dir / "store.sqlite3"
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=30.0)
    try:
        tables = [row[0] for row in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
        return {table: db.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0] for table in tables}
    finally:
        db.close()


def cache_files(data_dir: Path) -> int:
    """Files in the server's derived-data cache."""
    return sum(1 for path in (data_dir / "cache").rglob("*") if path.is_file())


def png_uri(data: bytes) -> str:
    """Image bytes as the data URI a material embeds."""
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def ndf_png(size: int = 16, roughness: float = 0.3) -> bytes:
    """A small valid Beckmann NDF as 8-bit PNG bytes."""
    image = beckmann(size, roughness)
    return encode_png8(np.clip(np.rint(image / image.max() * 255.0), 0, 255).astype(np.uint8))


def material_json(
    name: str = "test", kd: tuple[float, float, float] = (0.2, 0.2, 0.2), image: bytes | None = None, **overrides: Any
) -> dict[str, Any]:
    """A valid material JSON document; distinct names or kd give distinct content ids."""
    document: dict[str, Any] = {
        "format": MATERIAL_FORMAT,
        "name": name,
        "kd": list(kd),
        "ndf": {"image": png_uri(image if image is not None else ndf_png())},
    }
    document.update(overrides)
    return document


def canonical(document: Any) -> bytes:
    """The canonical JSON bytes of a document (the core's definition)."""
    return canonical_json(document)
