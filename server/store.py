"""The durable store: materials and meshes by content id in one SQLite file (WAL, synchronous=FULL).

A material is kept as its canonical JSON with each embedded image replaced by
``{"blob": <sha256 of the image bytes>}``; the image bytes live in ``blobs``. Both go in one
transaction, so a write is either wholly there after a crash or not at all, and a 2xx answer
is only sent after the commit (fsynced: synchronous=FULL). Rows are never updated: a content
id names one immutable document, and storing it again is a no-op that reports "already there".
A write that finds the disk full is rolled back whole and raises `StoreFull`.

Beside each material the store keeps metadata that is not part of its content id: `created`
(strictly increasing in commit order, so the gallery's keyset on (created, id) never moves an
existing material) and `parent`, the material it was remixed from, set by the first write of
that id and never changed. The schema is versioned with `PRAGMA user_version`; opening a store
runs the missing `MIGRATIONS` in place, in one transaction.
"""

from __future__ import annotations

import copy
import hashlib
import json
import sqlite3
import threading
import time
from pathlib import Path
from typing import Any

from ndfshade_core.material import canonical_json, data_uri_bytes, encode_image_uri

# Schema version n is reached by running MIGRATIONS[:n]; a store without a version (user_version 0)
# may be one made before versioning (version 1's tables, hence IF NOT EXISTS there).
MIGRATIONS: tuple[tuple[str, ...], ...] = (
    ("CREATE TABLE IF NOT EXISTS blobs (sha256 TEXT PRIMARY KEY, data BLOB NOT NULL)",
     "CREATE TABLE IF NOT EXISTS materials (id TEXT PRIMARY KEY, document TEXT NOT NULL, created REAL NOT NULL)",
     "CREATE TABLE IF NOT EXISTS meshes (id TEXT PRIMARY KEY, file_type TEXT NOT NULL, data BLOB NOT NULL, "
     "created REAL NOT NULL)"),
    # 2: remix lineage, and the indexes the gallery and the remix list page along
    ("ALTER TABLE materials ADD COLUMN parent TEXT",
     "CREATE INDEX materials_newest ON materials (created, id)",
     "CREATE INDEX materials_remixes ON materials (parent, created, id)"),
)
# A new material's `created` is the clock, or just after the newest one when the clock is behind
# (a clock step back must not put a new material behind a gallery cursor).
CREATED_STEP = 1e-6
_IMAGE_FIELDS = (("ndf", "image"), ("diffuse_texture",))
BLOB_SLICE = 1024 * 1024


class StoreFull(Exception):
    """SQLite found the disk full; the write was rolled back and nothing was stored."""


class Store:
    """Materials, their images and uploaded meshes under `directory`/store.sqlite3."""

    def __init__(self, directory: str | Path) -> None:
        self.path = Path(directory) / "store.sqlite3"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._local = threading.local()
        self._migrate()

    def _migrate(self) -> None:
        """Bring the schema to the newest version in place, in one transaction."""
        db = self._connection()
        db.execute("BEGIN IMMEDIATE")
        try:
            version = db.execute("PRAGMA user_version").fetchone()[0]
            if version > len(MIGRATIONS):
                raise RuntimeError(f"{self.path} has schema version {version}, newer than this ndfshade "
                                   f"({len(MIGRATIONS)})")
            for statements in MIGRATIONS[version:]:
                for statement in statements:
                    db.execute(statement)
            db.execute(f"PRAGMA user_version = {len(MIGRATIONS)}")
            db.execute("COMMIT")
        except BaseException:
            if db.in_transaction:
                db.execute("ROLLBACK")
            raise

    def _connection(self) -> sqlite3.Connection:
        """This thread's connection (sqlite3 connections must stay on one thread)."""
        db = getattr(self._local, "db", None)
        if db is None:
            db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=FULL")
            self._local.db = db
        return db

    def put_material(self, material_id: str, document: dict[str, Any], parent: str | None = None) -> bool:
        """Store validated material JSON (`Material.to_json()`) under its content id; True if new.

        `parent` (a stored material's id) is recorded only when the material is new: a material
        shared again, from whatever parent, keeps the parent of its first write.
        """
        document = copy.deepcopy(document)
        images: list[bytes] = []
        for path in _IMAGE_FIELDS:
            uri = _get(document, path)
            if isinstance(uri, str):
                data = data_uri_bytes(uri)
                _set(document, path, {"blob": hashlib.sha256(data).hexdigest()})
                images.append(data)
        db = self._connection()
        db.execute("BEGIN IMMEDIATE")
        try:
            if db.execute("SELECT 1 FROM materials WHERE id = ?", (material_id,)).fetchone():
                db.execute("ROLLBACK")
                return False
            for data in images:
                db.execute("INSERT OR IGNORE INTO blobs (sha256, data) VALUES (?, ?)",
                           (hashlib.sha256(data).hexdigest(), data))
            db.execute("INSERT INTO materials (id, document, created, parent) VALUES (?, ?, "
                       "MAX(?, COALESCE((SELECT MAX(created) FROM materials), 0) + ?), ?)",
                       (material_id, canonical_json(document).decode("utf-8"), time.time(), CREATED_STEP, parent))
            db.execute("COMMIT")
        except BaseException as exc:
            if db.in_transaction:  # SQLite rolls back by itself on some errors (a full disk among them)
                db.execute("ROLLBACK")
            _raise_if_full(exc)
            raise
        return True

    def material_json(self, material_id: str) -> dict[str, Any] | None:
        """The stored material JSON with images embedded as data URIs, or None."""
        row = self._connection().execute("SELECT document FROM materials WHERE id = ?", (material_id,)).fetchone()
        if row is None:
            return None
        document = json.loads(row[0])
        for path in _IMAGE_FIELDS:
            reference = _get(document, path)
            if isinstance(reference, dict):
                _set(document, path, encode_image_uri(self._blob(reference["blob"])))
        return document

    def material_image(self, material_id: str, path: tuple[str, ...] = ("ndf", "image")) -> bytes | None:
        """The bytes of one of a stored material's images (default: the NDF), or None."""
        row = self._connection().execute("SELECT document FROM materials WHERE id = ?", (material_id,)).fetchone()
        if row is None:
            return None
        reference = _get(json.loads(row[0]), path)
        return self._blob(reference["blob"]) if isinstance(reference, dict) else None

    def _blob(self, digest: str) -> bytes:
        row = self._connection().execute("SELECT data FROM blobs WHERE sha256 = ?", (digest,)).fetchone()
        if row is None:
            raise LookupError(f"store is missing image blob {digest}")
        return bytes(row[0])

    def put_mesh(self, mesh_id: str, file_type: str, data: bytes) -> bool:
        """Store an uploaded mesh file under its content id; True if it was new.

        The bytes are written into a zeroblob in slices, so SQLite never takes a whole copy of a
        large upload in memory.
        """
        db = self._connection()
        db.execute("BEGIN IMMEDIATE")
        try:
            cursor = db.execute(
                "INSERT OR IGNORE INTO meshes (id, file_type, data, created) VALUES (?, ?, zeroblob(?), ?)",
                (mesh_id, file_type, len(data), time.time()))
            created = cursor.rowcount == 1
            if created:
                view = memoryview(data)
                with db.blobopen("meshes", "data", cursor.lastrowid) as blob:
                    for start in range(0, len(data), BLOB_SLICE):
                        blob.write(view[start:start + BLOB_SLICE])
            db.execute("COMMIT")
        except BaseException as exc:
            if db.in_transaction:
                db.execute("ROLLBACK")
            _raise_if_full(exc)
            raise
        return created

    def has_material(self, material_id: str) -> bool:
        """Whether a material is stored under this id (without reading it)."""
        return self._connection().execute("SELECT 1 FROM materials WHERE id = ?", (material_id,)).fetchone() is not None

    def has_mesh(self, mesh_id: str) -> bool:
        """Whether a mesh is stored under this id (without reading it)."""
        return self._connection().execute("SELECT 1 FROM meshes WHERE id = ?", (mesh_id,)).fetchone() is not None

    def mesh(self, mesh_id: str) -> tuple[str, bytes] | None:
        """(file type, file bytes) of an uploaded mesh, or None."""
        row = self._connection().execute("SELECT file_type, data FROM meshes WHERE id = ?", (mesh_id,)).fetchone()
        return None if row is None else (row[0], bytes(row[1]))

    def material_info(self, material_id: str) -> dict[str, Any] | None:
        """{"id", "name", "created", "parent"} of a stored material (metadata, no images), or None."""
        row = self._connection().execute(f"SELECT {_info_columns('materials')} FROM materials WHERE id = ?",
                                         (material_id,)).fetchone()
        return None if row is None else _info(row)

    def newest_key(self) -> tuple[float, str] | None:
        """(created, id) of the newest material, or None when there is none."""
        row = self._connection().execute("SELECT created, id FROM materials ORDER BY created DESC, id DESC "
                                         "LIMIT 1").fetchone()
        return None if row is None else (row[0], row[1])

    def materials_page(self, before: tuple[float, str] | None, limit: int,
                       parent: str | None = None) -> list[dict[str, Any]]:
        """Up to `limit` materials newest first, strictly older than the key `before` (created, id) when
        given, only remixes of `parent` when given; each with its parent's name and its own remix count.

        A keyset page: rows are never updated or deleted and new ones sort first, so paging on
        from the last key neither repeats nor skips a material whatever is written meanwhile.
        """
        where, arguments = [], []
        if parent is not None:
            where.append("m.parent = ?")
            arguments.append(parent)
        if before is not None:
            where.append("(m.created, m.id) < (?, ?)")
            arguments += list(before)
        clause = f"WHERE {' AND '.join(where)}" if where else ""
        db = self._connection()
        rows = db.execute(f"SELECT {_info_columns('m')}, {_NAME.format(table='p')} FROM materials m "
                          f"LEFT JOIN materials p ON p.id = m.parent {clause} "
                          "ORDER BY m.created DESC, m.id DESC LIMIT ?", (*arguments, limit)).fetchall()
        items = [{**_info(row), "parent_name": row[4] if row[3] is not None else None} for row in rows]
        counts = self.remix_counts([item["id"] for item in items])
        for item in items:
            item["remixes"] = counts.get(item["id"], 0)
        return items

    def remix_counts(self, material_ids: list[str]) -> dict[str, int]:
        """How many stored materials name each of these ids as their parent (ids without remixes left out)."""
        if not material_ids:
            return {}
        marks = ",".join("?" * len(material_ids))
        rows = self._connection().execute(f"SELECT parent, COUNT(*) FROM materials WHERE parent IN ({marks}) "
                                          "GROUP BY parent", material_ids).fetchall()
        return dict(rows)

    def counts(self) -> dict[str, int]:
        """How many materials, meshes and image blobs are stored."""
        db = self._connection()
        return {table: db.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]
                for table in ("materials", "meshes", "blobs")}


_NAME = "COALESCE(json_extract({table}.document, '$.name'), 'untitled')"


def _info_columns(table: str) -> str:
    """The columns `_info` reads, of `table` (a table name or alias)."""
    return f"{table}.id, {_NAME.format(table=table)}, {table}.created, {table}.parent"


def _info(row: tuple) -> dict[str, Any]:
    return {"id": row[0], "name": row[1], "created": row[2], "parent": row[3]}


def _raise_if_full(exc: BaseException) -> None:
    if isinstance(exc, sqlite3.Error) and getattr(exc, "sqlite_errorcode", None) == sqlite3.SQLITE_FULL:
        raise StoreFull("the server's disk is full: nothing was stored") from exc


def _get(document: dict, path: tuple[str, ...]) -> Any:
    for key in path:
        document = document.get(key) if isinstance(document, dict) else None
    return document


def _set(document: dict, path: tuple[str, ...], value: Any) -> None:
    for key in path[:-1]:
        document = document[key]
    document[path[-1]] = value
