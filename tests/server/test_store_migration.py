"""Schema migrations: a store written by the first schema (no version, no lineage) opens in place,
keeps every material and image, and gains the gallery's ordering and remix lineage (a clock that
steps back is tested on both backends in test_store.py)."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from ndfshade_core.material import canonical_json
from ndfshade_server.store import Store
from ndfshade_server.store.sqlite import MIGRATIONS

from .conftest import material_json

# The schema every store had before versioning (the store's SCHEMA of that time), verbatim.
FIRST_SCHEMA = """
CREATE TABLE IF NOT EXISTS blobs (sha256 TEXT PRIMARY KEY, data BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS materials (id TEXT PRIMARY KEY, document TEXT NOT NULL, created REAL NOT NULL);
CREATE TABLE IF NOT EXISTS meshes (id TEXT PRIMARY KEY, file_type TEXT NOT NULL, data BLOB NOT NULL,
                                   created REAL NOT NULL);
"""


def old_store(directory: Path) -> None:
    """A store as the first schema wrote it: two materials (their images in blobs) and a mesh."""
    db = sqlite3.connect(directory / "store.sqlite3")
    db.executescript(FIRST_SCHEMA)
    db.execute("INSERT INTO blobs VALUES ('ab', x'0102')")
    for index, name in enumerate(("older", "newer")):
        document = {**material_json(name=name), "ndf": {"image": {"blob": "ab"}}}
        db.execute(
            "INSERT INTO materials VALUES (?, ?, ?)",
            (f"{index:032x}", canonical_json(document).decode(), 1000.0 + index),
        )
    db.execute("INSERT INTO meshes VALUES ('m', 'obj', x'00', 1.0)")
    db.commit()
    db.close()


def test_a_first_schema_store_is_upgraded_in_place(tmp_path: Path) -> None:
    old_store(tmp_path)
    store = Store(tmp_path)
    assert store.counts() == {"materials": 2, "meshes": 1, "environments": 0, "blobs": 1}
    listed = store.materials_page(None, 10)
    assert [(m["name"], m["parent"], m["remixes"]) for m in listed] == [("newer", None, 0), ("older", None, 0)]
    assert store.material_image(f"{0:032x}") == b"\x01\x02"
    # new writes get lineage and sort after the old ones even though the old clock values are tiny
    assert store.put_material("f" * 32, material_json(name="remix"), parent=f"{0:032x}")
    assert [m["id"] for m in store.materials_page(None, 10)][0] == "f" * 32
    assert store.materials_page(None, 10, parent=f"{0:032x}")[0]["id"] == "f" * 32
    version = sqlite3.connect(tmp_path / "store.sqlite3").execute("PRAGMA user_version").fetchone()[0]
    assert version == len(MIGRATIONS)
    again = Store(tmp_path)  # opening an upgraded store again changes nothing
    assert again.material_info("f" * 32)["parent"] == f"{0:032x}" and again.counts()["materials"] == 3


def test_a_new_store_starts_at_the_newest_schema(tmp_path: Path) -> None:
    Store(tmp_path)
    db = sqlite3.connect(tmp_path / "store.sqlite3")
    assert db.execute("PRAGMA user_version").fetchone()[0] == len(MIGRATIONS)
    columns = [row[1] for row in db.execute("PRAGMA table_info(materials)")]
    assert columns == ["id", "document", "created", "parent"]


def test_a_store_from_a_newer_ndfshade_is_refused_untouched(tmp_path: Path) -> None:
    old_store(tmp_path)
    db = sqlite3.connect(tmp_path / "store.sqlite3")
    db.execute(f"PRAGMA user_version = {len(MIGRATIONS) + 1}")
    db.commit()
    db.close()
    with pytest.raises(RuntimeError, match="newer than this ndfshade"):
        Store(tmp_path)
    columns = [row[1] for row in sqlite3.connect(tmp_path / "store.sqlite3").execute("PRAGMA table_info(materials)")]
    assert "parent" not in columns
