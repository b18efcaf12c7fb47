"""Derived bytes (thumbnails, packed meshes, exports) shared by every app server through PostgreSQL.

Each app server keeps its own bounded disk cache (`cache.DiskCache`, per node); behind it is the
``ndfshade_derived`` table, keyed by the same content-addressed digest (`cache.key_digest`), so a
thumbnail one server rendered is served by all. Single flight across servers: the server that
misses takes a transaction-scoped advisory lock on the digest before asking a worker, and the
others wait on that lock and then find the row; a server that dies releases its lock with its
connection, so the next one in line renders instead.
"""

from __future__ import annotations

import logging
import time
from typing import Awaitable, Callable

import psycopg
from psycopg_pool import AsyncConnectionPool

log = logging.getLogger("ndfshade.cache")
FLIGHT_CONNECTIONS = 16  # distinct keys one server can be making at once (more wait for a connection)


class SharedCache:
    """The shared table on the database at `url`; `open()` and `close()` inside the event loop."""

    def __init__(self, url: str) -> None:
        self.pool = AsyncConnectionPool(url, min_size=1, max_size=FLIGHT_CONNECTIONS, open=False,
                                        kwargs={"autocommit": True})
        self.made = 0  # derived results this server had made (not found in the table)

    async def open(self) -> None:
        await self.pool.open()

    async def close(self) -> None:
        await self.pool.close()

    async def get_or_make(self, digest: str, make: Callable[[], Awaitable[bytes]]) -> bytes:
        """The bytes stored under `digest`, else made by `make()` once across every server and stored."""
        async with self.pool.connection() as connection:
            found = await (await connection.execute("SELECT data FROM ndfshade_derived WHERE key = %s",
                                                    (digest,))).fetchone()
            if found is not None:
                return bytes(found[0])
            async with connection.transaction():
                await connection.execute("SELECT pg_advisory_xact_lock(hashtextextended(%s, 0))", (digest,))
                found = await (await connection.execute("SELECT data FROM ndfshade_derived WHERE key = %s",
                                                        (digest,))).fetchone()
                if found is not None:
                    return bytes(found[0])
                data = await make()
                self.made += 1
                try:
                    async with connection.transaction():  # a savepoint: a full disk rolls back only this
                        await connection.execute("INSERT INTO ndfshade_derived (key, data, created) "
                                                 "VALUES (%s, %s, %s) ON CONFLICT DO NOTHING",
                                                 (digest, data, time.time()))
                except psycopg.errors.DiskFull:
                    log.warning("shared cache: the database's disk is full; answer served unshared")
                return data
