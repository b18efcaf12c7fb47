"""The embedded store backend: one SQLite file (WAL, synchronous=FULL), one connection per thread.

The schema is versioned with `PRAGMA user_version`; opening a store runs the missing `MIGRATIONS`
in place, in one transaction. A write is one `BEGIN IMMEDIATE` transaction, so writers are
serialised and commit in the order they took the lock.
"""

from __future__ import annotations

import sqlite3
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .sql import Migrations, StoreFull, pending

# Schema version n is reached by running MIGRATIONS[:n]; a store without a version (user_version 0)
# may be one made before versioning (version 1's tables, hence IF NOT EXISTS there).
MIGRATIONS: Migrations = (
    (
        "CREATE TABLE IF NOT EXISTS blobs (sha256 TEXT PRIMARY KEY, data BLOB NOT NULL)",
        "CREATE TABLE IF NOT EXISTS materials (id TEXT PRIMARY KEY, document TEXT NOT NULL, created REAL NOT NULL)",
        "CREATE TABLE IF NOT EXISTS meshes (id TEXT PRIMARY KEY, file_type TEXT NOT NULL, data BLOB NOT NULL, "
        "created REAL NOT NULL)",
    ),
    # 2: remix lineage, and the indexes the gallery and the remix list page along
    (
        "ALTER TABLE materials ADD COLUMN parent TEXT",
        "CREATE INDEX materials_newest ON materials (created, id)",
        "CREATE INDEX materials_remixes ON materials (parent, created, id)",
    ),
    # 3: uploaded environment images (environment lighting)
    (
        "CREATE TABLE environments (id TEXT PRIMARY KEY, format TEXT NOT NULL, width INTEGER NOT NULL, "
        "height INTEGER NOT NULL, data BLOB NOT NULL, created REAL NOT NULL)",
    ),
)
BLOB_SLICE = 1024 * 1024


class SqliteDatabase:
    """`directory`/store.sqlite3, brought to the newest schema when opened."""

    greatest = "MAX"
    name_sql = "json_extract({table}.document, '$.name')"

    def __init__(self, directory: str | Path) -> None:
        self.path = Path(directory) / "store.sqlite3"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._local = threading.local()
        self.upgrade()

    def _connection(self) -> sqlite3.Connection:
        """This thread's connection (sqlite3 connections must stay on one thread)."""
        db = getattr(self._local, "db", None)
        if db is None:
            db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=FULL")
            self._local.db = db
        return db

    def upgrade(self) -> tuple[int, int]:
        """Bring the schema to the newest version in place, in one transaction; (version before, after)."""
        with self.write() as db:
            version = db.execute("PRAGMA user_version").fetchone()[0]
            for statements in pending(version, MIGRATIONS, str(self.path)):
                for statement in statements:
                    db.execute(statement)
            db.execute(f"PRAGMA user_version = {len(MIGRATIONS)}")
        return version, len(MIGRATIONS)

    def read(self, sql: str, args: Sequence[Any] = ()) -> list[tuple]:
        return self._connection().execute(sql, args).fetchall()

    @contextmanager
    def write(self) -> Iterator[sqlite3.Connection]:
        """One write transaction, committed when the block ends; a full disk raises `StoreFull`."""
        db = self._connection()
        db.execute("BEGIN IMMEDIATE")
        try:
            yield db
            db.execute("COMMIT")
        except BaseException as exc:
            if db.in_transaction:  # SQLite rolls back by itself on some errors (a full disk among them)
                db.execute("ROLLBACK")
            if isinstance(exc, sqlite3.Error) and getattr(exc, "sqlite_errorcode", None) == sqlite3.SQLITE_FULL:
                raise StoreFull("the server's disk is full: nothing was stored") from exc
            raise

    def insert_mesh(
        self, writer: sqlite3.Connection, mesh_id: str, file_type: str, data: bytes, created: float
    ) -> bool:
        """Insert a mesh unless its id is there; the bytes go into a zeroblob in slices, so SQLite never
        takes a whole copy of a large upload in memory."""
        cursor = writer.execute(
            "INSERT OR IGNORE INTO meshes (id, file_type, data, created) VALUES (?, ?, zeroblob(?), ?)",
            (mesh_id, file_type, len(data), created),
        )
        if cursor.rowcount != 1:
            return False
        assert cursor.lastrowid is not None  # the row this INSERT just made
        view = memoryview(data)
        with writer.blobopen("meshes", "data", cursor.lastrowid) as blob:
            for start in range(0, len(data), BLOB_SLICE):
                blob.write(view[start : start + BLOB_SLICE])
        return True

    def close(self) -> None:
        """Nothing to release: each thread's connection closes with the thread."""
