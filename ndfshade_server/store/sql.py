"""What the store's two SQL backends share: the errors they raise and the versioned-migration rule.

Each backend (`sqlite`, `postgres`) keeps its own DDL as a tuple of versions, version n
reached by running the first n; the rule for which to run is here, once.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ContextManager, Protocol, TypeVar

Migrations = tuple[tuple[str, ...], ...]


class StoreFull(Exception):
    """The database found the disk full; the write was rolled back and nothing was stored."""


class StoreUnavailable(RuntimeError):
    """The store cannot be used as it is: unreachable, or its schema is not the one this ndfshade knows."""


def only_row(row: tuple | None) -> tuple:
    """The row of a query that always returns one (an aggregate, a function call); fetchone's None there is a bug."""
    if row is None:
        raise RuntimeError("a query that always returns a row returned none")
    return row


class Cursor(Protocol):
    rowcount: int

    def fetchone(self) -> tuple | None: ...

    def fetchall(self) -> list[tuple]: ...


class Writer(Protocol):
    """One open write transaction; SQL uses `?` placeholders on both backends."""

    def execute(self, sql: str, args: Sequence[Any] = ()) -> Cursor: ...


WriterT = TypeVar("WriterT")
"""A backend's own write handle (sqlite3's connection, PostgreSQL's `?`-marks adapter), which speaks `Writer`."""


class Database(Protocol[WriterT]):
    """A backend: reads, serialised write transactions, and its dialect's few differing expressions."""

    greatest: str  # the scalar maximum of two values: MAX (SQLite), GREATEST (PostgreSQL)
    name_sql: str  # a material's name from its document, formatted with {table}

    def read(self, sql: str, args: Sequence[Any] = ()) -> list[tuple]: ...

    def write(self) -> ContextManager[WriterT]: ...

    def insert_mesh(self, writer: WriterT, mesh_id: str, file_type: str, data: bytes, created: float) -> bool: ...

    def upgrade(self) -> tuple[int, int]: ...

    def close(self) -> None: ...


def pending(version: int, migrations: Migrations, where: str) -> Migrations:
    """The migrations a schema at `version` still needs; a schema newer than this ndfshade is refused."""
    if version > len(migrations):
        raise StoreUnavailable(f"{where} has schema version {version}, newer than this ndfshade ({len(migrations)})")
    return migrations[version:]
