"""The durable store: materials, meshes and environments by content id, in SQLite (the embedded default) or PostgreSQL.

A material is kept as its canonical JSON with each embedded image replaced by
``{"blob": <sha256 of the image bytes>}``; the image bytes live in ``blobs``. Both go in one
transaction, so a write is either wholly there after a crash or not at all, and a 2xx answer
is only sent after the commit (durable on both backends). Rows are never updated: a content
id names one immutable document, and storing it again is a no-op that reports "already there".
A write that finds the disk full is rolled back whole and raises `StoreFull`.

Beside each material the store keeps metadata that is not part of its content id: `created`
(strictly increasing in commit order, so the gallery's keyset on (created, id) never moves an
existing material) and `parent`, the material it was remixed from, set by the first write of
that id and never changed. Both backends serialise writers (see `store.sqlite`, `store.postgres`),
which is what makes both rules hold; the SQL here is shared, with `?` placeholders.
`NDFSHADE_DATABASE_URL=postgresql://...` picks PostgreSQL; unset, the store is
``store.sqlite3`` under the data directory.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import time
from pathlib import Path
from typing import Any

from ndfshade_core.material import canonical_json, data_uri_bytes, encode_image_uri

from .sql import Database, StoreFull, StoreUnavailable, only_row

__all__ = ["Store", "StoreFull", "StoreUnavailable", "DATABASE_URL_ENV", "open_database", "store_url"]
DATABASE_URL_ENV = "NDFSHADE_DATABASE_URL"

# A new material's `created` is the clock, or just after the newest one when the clock is behind
# (a clock step back must not put a new material behind a gallery cursor).
CREATED_STEP = 1e-6
_IMAGE_FIELDS = (("ndf", "image"), ("diffuse_texture",))


def open_database(directory: str | Path, url: str | None = None, migrate: bool = False) -> Database[Any]:
    """The backend for `url` (a postgresql:// URL), else SQLite under `directory`.

    SQLite migrates in place when opened (the embedded store has one user); PostgreSQL is shared by
    every app server, so its schema moves only with `ndfshade db upgrade` (`migrate=True`).
    """
    if not url:
        from .sqlite import SqliteDatabase

        return SqliteDatabase(directory)
    if not url.startswith(("postgresql://", "postgres://")):
        raise StoreUnavailable(f"{DATABASE_URL_ENV} must be a postgresql:// URL")
    from .postgres import PostgresDatabase

    return PostgresDatabase(url, migrate=migrate)


def store_url() -> str | None:
    """The PostgreSQL URL of ``NDFSHADE_DATABASE_URL``, or None for the embedded SQLite store."""
    return os.environ.get(DATABASE_URL_ENV) or None


class Store:
    """Materials, their images and uploaded meshes: under `directory`/store.sqlite3, or in the
    PostgreSQL database of `url` (default: ``NDFSHADE_DATABASE_URL``)."""

    def __init__(self, directory: str | Path, url: str | None = None) -> None:
        self.db = open_database(directory, url if url is not None else store_url())

    def close(self) -> None:
        """Release the backend's connections."""
        self.db.close()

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
        with self.db.write() as db:
            if db.execute("SELECT 1 FROM materials WHERE id = ?", (material_id,)).fetchone():
                return False
            for data in images:
                db.execute(
                    "INSERT INTO blobs (sha256, data) VALUES (?, ?) ON CONFLICT DO NOTHING",
                    (hashlib.sha256(data).hexdigest(), data),
                )
            db.execute(
                f"INSERT INTO materials (id, document, created, parent) VALUES (?, ?, {self.db.greatest}"
                "(?, COALESCE((SELECT MAX(created) FROM materials), 0) + ?), ?)",
                (material_id, canonical_json(document).decode("utf-8"), time.time(), CREATED_STEP, parent),
            )
        return True

    def material_json(self, material_id: str) -> dict[str, Any] | None:
        """The stored material JSON with images embedded as data URIs, or None."""
        row = self._one("SELECT document FROM materials WHERE id = ?", (material_id,))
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
        row = self._one("SELECT document FROM materials WHERE id = ?", (material_id,))
        if row is None:
            return None
        reference = _get(json.loads(row[0]), path)
        return self._blob(reference["blob"]) if isinstance(reference, dict) else None

    def _blob(self, digest: str) -> bytes:
        row = self._one("SELECT data FROM blobs WHERE sha256 = ?", (digest,))
        if row is None:
            raise LookupError(f"store is missing image blob {digest}")
        return bytes(row[0])

    def put_mesh(self, mesh_id: str, file_type: str, data: bytes) -> bool:
        """Store an uploaded mesh file under its content id; True if it was new."""
        with self.db.write() as db:
            return self.db.insert_mesh(db, mesh_id, file_type, data, time.time())

    def put_environment(self, environment_id: str, info: dict[str, Any], data: bytes) -> bool:
        """Store an uploaded environment image (its `format`, `width`, `height` as ingest found them); True if new."""
        with self.db.write() as db:
            return (
                db.execute(
                    "INSERT INTO environments (id, format, width, height, data, created) "
                    "VALUES (?, ?, ?, ?, ?, ?) ON CONFLICT DO NOTHING",
                    (environment_id, info["format"], int(info["width"]), int(info["height"]), data, time.time()),
                ).rowcount
                == 1
            )

    def environment(self, environment_id: str) -> bytes | None:
        """The bytes of an uploaded environment image, or None."""
        row = self._one("SELECT data FROM environments WHERE id = ?", (environment_id,))
        return None if row is None else bytes(row[0])

    def environment_info(self, environment_id: str) -> dict[str, Any] | None:
        """``{"id", "format", "width", "height", "bytes"}`` of an uploaded environment, or None."""
        row = self._one("SELECT format, width, height, length(data) FROM environments WHERE id = ?", (environment_id,))
        return (
            None
            if row is None
            else {"id": environment_id, "format": row[0], "width": row[1], "height": row[2], "bytes": row[3]}
        )

    def has_environment(self, environment_id: str) -> bool:
        """Whether an environment is stored under this id."""
        return self.environment_info(environment_id) is not None

    def has_material(self, material_id: str) -> bool:
        """Whether a material is stored under this id (without reading it)."""
        return self._one("SELECT 1 FROM materials WHERE id = ?", (material_id,)) is not None

    def has_mesh(self, mesh_id: str) -> bool:
        """Whether a mesh is stored under this id (without reading it)."""
        return self._one("SELECT 1 FROM meshes WHERE id = ?", (mesh_id,)) is not None

    def mesh(self, mesh_id: str) -> tuple[str, bytes] | None:
        """(file type, file bytes) of an uploaded mesh, or None."""
        row = self._one("SELECT file_type, data FROM meshes WHERE id = ?", (mesh_id,))
        return None if row is None else (row[0], bytes(row[1]))

    def material_info(self, material_id: str) -> dict[str, Any] | None:
        """{"id", "name", "created", "parent"} of a stored material (metadata, no images), or None."""
        row = self._one(f"SELECT {self._info_columns('materials')} FROM materials WHERE id = ?", (material_id,))
        return None if row is None else _info(row)

    def newest_key(self) -> tuple[float, str] | None:
        """(created, id) of the newest material, or None when there is none."""
        row = self._one("SELECT created, id FROM materials ORDER BY created DESC, id DESC LIMIT 1")
        return None if row is None else (row[0], row[1])

    def materials_page(
        self, before: tuple[float, str] | None, limit: int, parent: str | None = None
    ) -> list[dict[str, Any]]:
        """Up to `limit` materials newest first, strictly older than the key `before` (created, id) when
        given, only remixes of `parent` when given; each with its parent's name and its own remix count.

        A keyset page: rows are never updated or deleted and new ones sort first, so paging on
        from the last key neither repeats nor skips a material whatever is written meanwhile.
        """
        where: list[str] = []
        arguments: list[Any] = []
        if parent is not None:
            where.append("m.parent = ?")
            arguments.append(parent)
        if before is not None:
            where.append("(m.created, m.id) < (?, ?)")
            arguments += list(before)
        clause = f"WHERE {' AND '.join(where)}" if where else ""
        rows = self.db.read(
            f"SELECT {self._info_columns('m')}, {self._name('p')} FROM materials m "
            f"LEFT JOIN materials p ON p.id = m.parent {clause} "
            "ORDER BY m.created DESC, m.id DESC LIMIT ?",
            (*arguments, limit),
        )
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
        rows = self.db.read(
            f"SELECT parent, COUNT(*) FROM materials WHERE parent IN ({marks}) GROUP BY parent", material_ids
        )
        return dict(rows)

    def counts(self) -> dict[str, int]:
        """How many materials, meshes, environments and image blobs are stored."""
        return {
            table: only_row(self._one(f"SELECT COUNT(*) FROM {table}"))[0]
            for table in ("materials", "meshes", "environments", "blobs")
        }

    def _one(self, sql: str, args: tuple = ()) -> tuple | None:
        rows = self.db.read(sql, args)
        return rows[0] if rows else None

    def _name(self, table: str) -> str:
        """A material's name (or "untitled") from the document of `table` (a table name or alias)."""
        return f"COALESCE({self.db.name_sql.format(table=table)}, 'untitled')"

    def _info_columns(self, table: str) -> str:
        """The columns `_info` reads, of `table` (a table name or alias)."""
        return f"{table}.id, {self._name(table)}, {table}.created, {table}.parent"


def _info(row: tuple) -> dict[str, Any]:
    return {"id": row[0], "name": row[1], "created": row[2], "parent": row[3]}


def _get(document: dict, path: tuple[str, ...]) -> Any:
    value: Any = document
    for key in path:
        value = value.get(key) if isinstance(value, dict) else None
    return value


def _set(document: dict, path: tuple[str, ...], value: Any) -> None:
    for key in path[:-1]:
        document = document[key]
    document[path[-1]] = value
