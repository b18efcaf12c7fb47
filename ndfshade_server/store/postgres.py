"""The shared store backend: PostgreSQL through a psycopg 3 connection pool (NDFSHADE_DATABASE_URL).

Every write transaction first takes one transaction-scoped advisory lock, so writers are
serialised as SQLite's `BEGIN IMMEDIATE` serialises them: a material's `created` (the newest one's
plus a step, at least the clock) is then strictly increasing in commit order across every app
server on the database, which the gallery's keyset on (created, id) needs. A sequence would not do:
its numbers are handed out at insert time, not commit time. Commits are durable with PostgreSQL's
defaults (fsync, synchronous_commit on). Ids are TEXT COLLATE "C", so (created, id) sorts as Python
compares the cursor keys.

The schema lives in `ndfshade_schema` (one row: its version); `ndfshade db upgrade` runs the
missing `MIGRATIONS` in one transaction (PostgreSQL's DDL is transactional) under a second advisory
lock, and a server refuses a database whose schema is not this ndfshade's.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import psycopg
from psycopg_pool import ConnectionPool

from .sql import Migrations, StoreFull, StoreUnavailable, only_row, pending

MIGRATIONS: Migrations = (
    (
        'CREATE TABLE blobs (sha256 TEXT COLLATE "C" PRIMARY KEY, data BYTEA NOT NULL)',
        'CREATE TABLE materials (id TEXT COLLATE "C" PRIMARY KEY, document TEXT NOT NULL, '
        'created DOUBLE PRECISION NOT NULL, parent TEXT COLLATE "C")',
        'CREATE TABLE meshes (id TEXT COLLATE "C" PRIMARY KEY, file_type TEXT NOT NULL, data BYTEA NOT NULL, '
        "created DOUBLE PRECISION NOT NULL)",
        "CREATE INDEX materials_newest ON materials (created, id)",
        "CREATE INDEX materials_remixes ON materials (parent, created, id)",
    ),
    # 2: uploaded environment images (environment lighting)
    (
        'CREATE TABLE environments (id TEXT COLLATE "C" PRIMARY KEY, format TEXT NOT NULL, width INTEGER NOT NULL, '
        "height INTEGER NOT NULL, data BYTEA NOT NULL, created DOUBLE PRECISION NOT NULL)",
    ),
)
WRITE_LOCK = 0x6E646673  # advisory lock keys ("ndfs", "ndfm"): one for writes, one for migrations
MIGRATE_LOCK = 0x6E64666D
POOL_MAX = 16
CONNECT_TIMEOUT_S = 10


class _Marks:
    """A connection that takes the store's `?` placeholders (psycopg's are `%s`)."""

    def __init__(self, connection: psycopg.Connection) -> None:
        self.connection = connection

    def execute(self, sql: str, args: Sequence[Any] = ()) -> psycopg.Cursor:
        return self.connection.execute(sql.replace("?", "%s"), args)


class PostgresDatabase:
    """A pooled PostgreSQL database at `url`; `migrate=False` refuses a schema other than the newest."""

    greatest = "GREATEST"
    name_sql = "({table}.document::json ->> 'name')"

    def __init__(self, url: str, migrate: bool = False) -> None:
        self.url = url
        with self._connect() as connection:
            version = _version(_Marks(connection))
        if version != len(MIGRATIONS) and not migrate:
            pending(version, MIGRATIONS, "the database")  # refuses a newer schema with its own message
            raise StoreUnavailable(
                f"the database has schema version {version}, this ndfshade needs "
                f"{len(MIGRATIONS)}: run `ndfshade db upgrade`"
            )
        self.pool = ConnectionPool(
            url,
            min_size=1,
            max_size=POOL_MAX,
            open=True,
            name="ndfshade-store",
            kwargs={"autocommit": True, "connect_timeout": CONNECT_TIMEOUT_S},
        )

    def _connect(self) -> psycopg.Connection:
        try:
            return psycopg.connect(self.url, autocommit=True, connect_timeout=CONNECT_TIMEOUT_S)
        except psycopg.Error as exc:
            reason = (str(exc).strip().splitlines() or [type(exc).__name__])[-1]
            raise StoreUnavailable(f"cannot connect to the database: {reason}") from None

    def upgrade(self) -> tuple[int, int]:
        """Run the missing migrations in one transaction; (version before, after)."""
        with self._connect() as connection, connection.transaction():
            connection.execute("SELECT pg_advisory_xact_lock(%s)", (MIGRATE_LOCK,))
            connection.execute("CREATE TABLE IF NOT EXISTS ndfshade_schema (version INTEGER NOT NULL)")
            writer = _Marks(connection)
            version = _version(writer)
            for statements in pending(version, MIGRATIONS, "the database"):
                for statement in statements:
                    connection.execute(statement)
            connection.execute("DELETE FROM ndfshade_schema")
            connection.execute("INSERT INTO ndfshade_schema (version) VALUES (%s)", (len(MIGRATIONS),))
        return version, len(MIGRATIONS)

    def read(self, sql: str, args: Sequence[Any] = ()) -> list[tuple]:
        with self.pool.connection() as connection:
            return _Marks(connection).execute(sql, args).fetchall()

    @contextmanager
    def write(self) -> Iterator[_Marks]:
        """One write transaction under the write lock, committed when the block ends; a full disk raises
        `StoreFull`."""
        try:
            with self.pool.connection() as connection, connection.transaction():
                connection.execute("SELECT pg_advisory_xact_lock(%s)", (WRITE_LOCK,))
                yield _Marks(connection)
        except psycopg.errors.DiskFull as exc:
            raise StoreFull("the database's disk is full: nothing was stored") from exc

    def insert_mesh(self, writer: _Marks, mesh_id: str, file_type: str, data: bytes, created: float) -> bool:
        """Insert a mesh unless its id is there (bytes are sent as one binary parameter)."""
        return (
            writer.execute(
                "INSERT INTO meshes (id, file_type, data, created) VALUES (?, ?, ?, ?) ON CONFLICT DO NOTHING",
                (mesh_id, file_type, data, created),
            ).rowcount
            == 1
        )

    def close(self) -> None:
        self.pool.close()


def _version(writer: _Marks) -> int:
    """The schema version recorded in the database; 0 for an empty one."""
    exists = only_row(writer.execute("SELECT to_regclass('ndfshade_schema')").fetchone())[0]
    row = writer.execute("SELECT version FROM ndfshade_schema").fetchone() if exists else None
    return 0 if row is None else row[0]
