"""The durable store: materials, meshes and environments by content id in one SQLite file (WAL, synchronous=FULL).

A material is kept as its canonical JSON with each embedded image replaced by
``{"blob": <sha256 of the image bytes>}``; the image bytes live in ``blobs``. Both go in one
transaction, so a write is either wholly there after a crash or not at all, and a 2xx answer
is only sent after the commit (fsynced: synchronous=FULL). Rows are never updated: a content
id names one immutable document, and storing it again is a no-op that reports "already there".
A write that finds the disk full is rolled back whole and raises `StoreFull`.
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

SCHEMA = """
CREATE TABLE IF NOT EXISTS blobs (sha256 TEXT PRIMARY KEY, data BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS materials (id TEXT PRIMARY KEY, document TEXT NOT NULL, created REAL NOT NULL);
CREATE TABLE IF NOT EXISTS meshes (id TEXT PRIMARY KEY, file_type TEXT NOT NULL, data BLOB NOT NULL,
                                   created REAL NOT NULL);
CREATE TABLE IF NOT EXISTS environments (id TEXT PRIMARY KEY, format TEXT NOT NULL, width INTEGER NOT NULL,
                                         height INTEGER NOT NULL, data BLOB NOT NULL, created REAL NOT NULL);
"""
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
        with self._connection() as db:
            db.executescript(SCHEMA)

    def _connection(self) -> sqlite3.Connection:
        """This thread's connection (sqlite3 connections must stay on one thread)."""
        db = getattr(self._local, "db", None)
        if db is None:
            db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=FULL")
            self._local.db = db
        return db

    def put_material(self, material_id: str, document: dict[str, Any]) -> bool:
        """Store validated material JSON (`Material.to_json()`) under its content id; True if new."""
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
            db.execute("INSERT INTO materials (id, document, created) VALUES (?, ?, ?)",
                       (material_id, canonical_json(document).decode("utf-8"), time.time()))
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

    def put_environment(self, environment_id: str, info: dict[str, Any], data: bytes) -> bool:
        """Store an uploaded environment image (its `format`, `width`, `height` as ingest found them); True if new."""
        db = self._connection()
        db.execute("BEGIN IMMEDIATE")
        try:
            cursor = db.execute(
                "INSERT OR IGNORE INTO environments (id, format, width, height, data, created) VALUES (?, ?, ?, ?, ?, ?)",
                (environment_id, info["format"], int(info["width"]), int(info["height"]), data, time.time()))
            db.execute("COMMIT")
        except BaseException as exc:
            if db.in_transaction:
                db.execute("ROLLBACK")
            _raise_if_full(exc)
            raise
        return cursor.rowcount == 1

    def environment(self, environment_id: str) -> bytes | None:
        """The bytes of an uploaded environment image, or None."""
        row = self._connection().execute("SELECT data FROM environments WHERE id = ?", (environment_id,)).fetchone()
        return None if row is None else bytes(row[0])

    def environment_info(self, environment_id: str) -> dict[str, Any] | None:
        """``{"id", "format", "width", "height", "bytes"}`` of an uploaded environment, or None."""
        row = self._connection().execute("SELECT format, width, height, length(data) FROM environments WHERE id = ?",
                                         (environment_id,)).fetchone()
        return None if row is None else {"id": environment_id, "format": row[0], "width": row[1], "height": row[2],
                                         "bytes": row[3]}

    def has_environment(self, environment_id: str) -> bool:
        """Whether an environment is stored under this id."""
        return self.environment_info(environment_id) is not None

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

    def counts(self) -> dict[str, int]:
        """How many materials, meshes, environments and image blobs are stored."""
        db = self._connection()
        return {table: db.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]
                for table in ("materials", "meshes", "environments", "blobs")}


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
