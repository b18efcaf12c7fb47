"""Derived bytes (thumbnails, packed meshes, exports) shared by every app server through PostgreSQL.

Each app server keeps its own bounded disk cache (`cache.disk.DiskCache`, per node); behind it is the
``ndfshade_derived`` table, keyed by the same content-addressed digest (`cache.disk.key_digest`), so a
thumbnail one server rendered is served by all. Single flight across servers: the server that
misses takes a transaction-scoped advisory lock on the digest before asking a worker, and the
others wait on that lock and then find the row; a server that dies releases its lock with its
connection, so the next one in line renders instead.
"""

from __future__ import annotations

import asyncio
import logging
import time
from typing import Awaitable, Callable

import psycopg
from psycopg import AsyncConnection
from psycopg_pool import AsyncConnectionPool

log = logging.getLogger("ndfshade.cache")
MAKERS = 8  # distinct keys one server makes at once, each holding a connection for its lock
CONNECTIONS = 2 * MAKERS


class SharedCache:
    """The shared table on the database at `url`; `open()` and `close()` inside the event loop."""

    def __init__(self, url: str) -> None:
        self.pool = AsyncConnectionPool(url, min_size=1, max_size=CONNECTIONS, open=False, kwargs={"autocommit": True})
        self._makers = asyncio.Semaphore(MAKERS)

    async def open(self) -> None:
        await self.pool.open()

    async def close(self) -> None:
        await self.pool.close()

    async def get_or_make(self, digest: str, make: Callable[[], Awaitable[bytes]]) -> bytes:
        """The bytes stored under `digest`, else made by `make()` once across every server and stored.

        At most `MAKERS` keys are made at once per server, each holding a connection for its lock, so
        the other connections stay free for lookups; more wait their turn.
        """
        found = await self._get(digest)
        if found is not None:
            return found
        async with self._makers:
            async with self.pool.connection() as connection:
                return await self._locked(connection, digest, make)

    async def _get(self, digest: str) -> bytes | None:
        async with self.pool.connection() as connection:
            found = await (
                await connection.execute("SELECT data FROM ndfshade_derived WHERE key = %s", (digest,))
            ).fetchone()
        return None if found is None else bytes(found[0])

    async def _locked(self, connection: AsyncConnection, digest: str, make: Callable[[], Awaitable[bytes]]) -> bytes:
        """Under the digest's advisory lock: the row another server made meanwhile, else made and stored."""
        async with connection.transaction():
            await connection.execute("SELECT pg_advisory_xact_lock(hashtextextended(%s, 0))", (digest,))
            found = await (
                await connection.execute("SELECT data FROM ndfshade_derived WHERE key = %s", (digest,))
            ).fetchone()
            if found is not None:
                return bytes(found[0])
            data = await make()
            try:
                async with connection.transaction():  # a savepoint: a full disk rolls back only this
                    await connection.execute(
                        "INSERT INTO ndfshade_derived (key, data, created) VALUES (%s, %s, %s) ON CONFLICT DO NOTHING",
                        (digest, data, time.time()),
                    )
            except psycopg.errors.DiskFull:
                log.warning("shared cache: the database's disk is full; answer served unshared")
            return data
