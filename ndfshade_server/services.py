"""The state every route shares (store, disk cache, worker pools or job queue, single flights), and its dependency.

One `Services` is opened per app and kept on ``app.state``; routes take it as the `Shared`
dependency. Its methods are what routes need of that state: run a job, derive cached bytes
once, write durably on a nearly full disk, read a stored id or answer 404 naming the field.
"""

from __future__ import annotations

import shutil
from typing import TYPE_CHECKING, Annotated, Any, Awaitable, Callable

from fastapi import Depends, Request
from fastapi.concurrency import run_in_threadpool

from .cache.disk import DiskCache, key_digest
from .config import ServerConfig
from .http import caching, errors
from .http.streaming import ByteBudget, StreamedAnswer, cached_answer
from .limits import Limits
from .queue.board import JobBoard
from .queue.flights import SingleFlight
from .queue.pool import WorkerPool
from .store import Store, StoreFull, store_url

if TYPE_CHECKING:  # imported where they are made: the embedded server never loads procrastinate
    from .cache.shared import SharedCache
    from .queue.client import JobQueue


class Services:
    """The shared state of one app, all of it under ``config.data_dir`` (or the database of ``NDFSHADE_DATABASE_URL``).

    On PostgreSQL, jobs go to the shared queue and derived bytes to the shared table (docs/deployment.md,
    "Deployment"); on SQLite, to the embedded worker pools and the disk cache alone.
    """

    def __init__(self, config: ServerConfig) -> None:
        limits = self.limits = config.limits
        self.config = config
        self.store = Store(config.data_dir)
        self.cache = DiskCache(config.data_dir / "cache", limits.cache_bytes, limits.disk_reserve_bytes)
        url = store_url()
        self.queue: JobQueue | None
        self.shared: SharedCache | None
        self.queue, self.shared = _shared_services(url, limits) if url else (None, None)
        self.pools = (
            {}
            if self.queue
            else {
                role: WorkerPool(
                    role,
                    size,
                    limits.queue,
                    limits.job_timeout_s(role),
                    limits.worker_memory_bytes,
                    limits.cancel_grace_s,
                    limits.warm_spares,
                )
                for role, size in (("render", limits.workers), ("ingest", limits.ingest_workers))
            }
        )
        self.flights = SingleFlight()
        self.board = JobBoard(limits.jobs_in_flight, limits.long_job_timeout_s, limits.cancel_grace_s)
        self.answer_budget = ByteBudget(limits.answer_bytes_in_flight)  # bytes of streamed answers in memory
        self.store_full = False  # the last store write was refused for a full disk (507)

    async def start(self) -> None:
        """Start the worker pools, or connect to the job queue and the shared table."""
        for pool in self.pools.values():
            pool.start()
        if self.queue and self.shared:
            await self.queue.start()
            await self.shared.open()

    async def close(self) -> None:
        """Cancel the long jobs, stop the pools (or disconnect), then close the store."""
        await self.board.close()
        for pool in self.pools.values():
            await run_in_threadpool(pool.close)
        if self.queue and self.shared:
            await self.queue.close()
            await self.shared.close()
        await run_in_threadpool(self.store.close)

    async def health(self) -> dict[str, Any]:
        """The state of the render and ingest pools, or of the job queue, and `problems`: what is degraded
        (status "degraded"; the server still answers, so /healthz stays 200)."""
        problems = await run_in_threadpool(self._disk_problems)
        if self.queue:
            state: dict[str, Any] = {"queue": await self.queue.stats()}
        else:
            state = {"workers": self.pools["render"].stats(), "ingest": self.pools["ingest"].stats()}
            problems += [
                f"no {role} worker process is alive" for role, pool in self.pools.items() if pool.stats()["alive"] == 0
            ]
        return {"status": "degraded" if problems else "ok", "problems": problems, **state}

    def _disk_problems(self) -> list[str]:
        """A write refused for a full disk (until a write succeeds again), and free disk below the reserve."""
        problems = []
        if self.store_full:
            problems.append("the store's disk is full: the last write was refused (507)")
        try:
            free = shutil.disk_usage(self.config.data_dir).free
        except OSError:
            return problems
        if free < self.limits.disk_reserve_bytes:
            problems.append(
                f"free disk under the data directory is {free} bytes, below the reserve of "
                f"{self.limits.disk_reserve_bytes}"
            )
        return problems

    async def job(self, role: str, kind: str, **payload: Any) -> Any:
        """Run one job in a worker of the `role` pool, or of the role's queue."""
        return await (self.queue.run(role, kind, **payload) if self.queue else self.pools[role].run(kind, **payload))

    async def cached(self, key: tuple, make: Callable[[], Awaitable[bytes]]) -> bytes:
        """Derived bytes from the disk cache, or made once (however many ask at once) and cached."""
        hit = await run_in_threadpool(self.cache.get, key)
        if hit is not None:
            return hit

        async def compute() -> bytes:
            result = await (self.shared.get_or_make(key_digest(key), make) if self.shared else make())
            await run_in_threadpool(self.cache.put, key, result)  # not cached on a full disk; served all the same
            return result

        return await self.flights.run(key, compute)

    async def streamed(
        self, key: tuple, make: Callable[[], Awaitable[bytes]], media_type: str, headers: dict[str, str]
    ) -> StreamedAnswer:
        """`cached` bytes as an answer streamed from the cache file, chunk by chunk (`http.streaming`)."""
        limits = self.limits
        return await cached_answer(
            lambda: self.cache.open(key),
            lambda: self.cached(key, make),
            self.answer_budget,
            limits.answer_chunk_bytes,
            limits.send_timeout_s,
            media_type,
            headers,
        )

    async def durable(self, write: Callable[..., bool], *args: Any) -> bool:
        """A store write; on a full disk the cache gives up room and the write is tried once more.
        A write refused (507) marks the store full for /healthz until one succeeds."""
        try:
            written = await self._write_once_more_on_full(write, *args)
        except StoreFull:
            self.store_full = True
            raise
        self.store_full = False
        return written

    async def _write_once_more_on_full(self, write: Callable[..., bool], *args: Any) -> bool:
        try:
            return await run_in_threadpool(write, *args)
        except StoreFull:
            if not await run_in_threadpool(self.cache.make_room, self.limits.disk_reserve_bytes):
                raise
            return await run_in_threadpool(write, *args)

    async def unchanged(self, request: Request, tag: str, exists: Callable[[str], bool], key: str) -> bool:
        """Whether a conditional GET names `tag` of a stored id (answer 304 without doing the work)."""
        return caching.matches(request, tag) and await run_in_threadpool(exists, key)

    async def stored_material(self, material_id: str) -> dict[str, Any]:
        """A stored material's JSON, or 404."""
        document = await run_in_threadpool(self.store.material_json, material_id)
        if document is None:
            raise errors.not_found("material")
        return document

    def mesh_file(self, file_type: str, data: bytes) -> dict[str, Any]:
        """A mesh file as a worker job argument, with the limits it is parsed under."""
        return {
            "file_type": file_type,
            "data": data,
            "max_bytes": self.limits.mesh_bytes,
            "max_triangles": self.limits.triangles,
            "max_parts": self.limits.mesh_parts,
        }

    async def stored_mesh(self, mesh_id: str, field_name: str = "id") -> dict[str, Any]:
        """A stored mesh as a job argument (`mesh_file`), or 404 naming `field_name`."""
        found = await run_in_threadpool(self.store.mesh, mesh_id)
        if found is None:
            raise errors.not_found("mesh", field_name)
        return self.mesh_file(*found)

    async def stored_environment(self, environment_id: str, field_name: str = "id") -> bytes:
        """A stored environment's bytes, or 404 naming `field_name`."""
        data = await run_in_threadpool(self.store.environment, environment_id)
        if data is None:
            raise errors.not_found("environment", field_name)
        return data


def _shared_services(url: str, limits: Limits) -> tuple[JobQueue, SharedCache]:
    """The job queue and the shared derived-bytes table on the database at `url` (imported here: the
    embedded server never loads procrastinate)."""
    from .cache.shared import SharedCache
    from .queue.client import JobQueue

    return JobQueue(url, limits), SharedCache(url)


def services(request: Request) -> Services:
    """The app's `Services` (a FastAPI dependency)."""
    return request.app.state.services


Shared = Annotated[Services, Depends(services)]
