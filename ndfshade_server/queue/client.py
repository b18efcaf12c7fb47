"""The app server's side of the job queue (`database`): submit a job and await its result.

`JobQueue.run` has the worker pools' contract (`pool.WorkerPool.run`): the result, or the
worker's InputError, JobFailed for an error inside the job or a job that killed its workers,
JobTimeout for a job that outlived its timeout on its worker or was not answered by the deadline,
PoolBusy (503 + Retry-After) when the role's queue is full. A LISTEN connection wakes the
waiting request when the worker's NOTIFY arrives; every `RECHECK_S` a waiter also reads its row,
so a notification lost with a dropped connection costs a delay, never an answer. A request that goes away
deletes its row, so a job not yet started is skipped by the worker that takes it.

A job with a `progress.Tracking` (a long job) waits under its own timeout; the progress records its
worker writes into the row reach `Tracking.on_progress` (the worker NOTIFYs after each), and a
cancel sets the row's ``cancel``, which the worker reads back at its next chunk. A worker on another
host cannot be killed: past the grace period the request stops waiting (JobCancelled) and the worker
stops at its next chunk, or at its timeout.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import math
import time
import uuid
from typing import Any

from psycopg import AsyncConnection
from psycopg_pool import AsyncConnectionPool

from ndfshade_core.errors import InputError

from ..limits import Limits
from ..store.sql import only_row
from . import database
from .pool import JobFailed, JobTimeout, PoolBusy
from .progress import JobCancelled, Tracking

RECHECK_S = 1.0
TRACKED_RECHECK_S = 0.2  # a tracked job's waiter also looks at its cancel flag this often
log = logging.getLogger("ndfshade.queue")


class JobQueue:
    """Jobs of both roles on the PostgreSQL queue at `url`; `start()` and `close()` inside the event loop."""

    def __init__(self, url: str, limits: Limits) -> None:
        database.check_schema(url)
        self.url = url
        self.limits = limits
        self.app = database.make_app(url)
        self.pool = AsyncConnectionPool(url, min_size=1, max_size=8, open=False, kwargs={"autocommit": True})
        self._waiting: dict[str, asyncio.Event] = {}
        self._tasks: list[asyncio.Task] = []

    async def start(self) -> None:
        """Open the connections and start listening and sweeping."""
        await self.pool.open()
        await self.app.open_async()
        self._tasks = [
            asyncio.create_task(self._listen()),
            asyncio.create_task(database.sweep_forever(self.app, self.pool, self.limits)),
        ]

    async def close(self) -> None:
        for task in self._tasks:
            task.cancel()
        for task in self._tasks:
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await task
        await self.app.close_async()
        await self.pool.close()

    async def run(
        self, role: str, kind: str, stoppable: bool = False, tracking: Tracking | None = None, **payload: Any
    ) -> Any:
        """Queue a `kind` job of `role` and await its result. (`stoppable` is the pools' notion: a job
        here is dropped if not started when its request goes away, never stopped midway; `tracking`:
        module docstring.)"""
        del stoppable
        await self._refuse_when_full(role)
        job_id = uuid.uuid4().hex
        woken = self._waiting[job_id] = asyncio.Event()
        try:
            async with self.pool.connection() as connection:
                await connection.execute(
                    "INSERT INTO ndfshade_jobs (id, role, kind, payload, created) VALUES (%s, %s, %s, %s, %s)",
                    (job_id, role, kind, database.encode(payload), time.time()),
                )
            await self.app.configure_task(database.task_name(role), queue=role).defer_async(id=job_id, kind=kind)
            result = await (
                self._result(job_id, woken, self._deadline(role))
                if tracking is None
                else self._tracked_result(job_id, woken, tracking)
            )
        finally:
            del self._waiting[job_id]
            await asyncio.shield(self._forget(job_id))
        if "ok" in result:
            return result["ok"]
        if "input" in result:
            raise InputError(*result["input"])
        if "timeout" in result:
            raise JobTimeout(result["timeout"])
        if "cancelled" in result:
            raise JobCancelled(result["cancelled"])
        raise JobFailed(result["error"])

    def _deadline(self, role: str) -> float:
        """How long a request waits: each attempt's run time and the time to notice its worker died."""
        limits = self.limits
        return time.monotonic() + database.MAX_ATTEMPTS * (
            limits.job_timeout_s(role) + limits.worker_stalled_s + limits.worker_heartbeat_s
        )

    async def _result(self, job_id: str, woken: asyncio.Event, deadline: float) -> dict[str, Any]:
        while True:
            async with self.pool.connection() as connection:
                row = await (
                    await connection.execute("SELECT result FROM ndfshade_jobs WHERE id = %s", (job_id,))
                ).fetchone()
            if row is not None and row[0] is not None:
                return database.decode(row[0])
            left = deadline - time.monotonic()
            if left <= 0:
                raise JobTimeout("the job was not answered in time (no worker took it, or it ran too long)")
            with contextlib.suppress(asyncio.TimeoutError):
                await asyncio.wait_for(woken.wait(), min(RECHECK_S, left))
            woken.clear()

    async def _tracked_result(self, job_id: str, woken: asyncio.Event, tracking: Tracking) -> dict[str, Any]:
        """`_result` for a tracked job: passes progress on, marks it started once a worker holds it, asks
        it to stop when `tracking.cancel` is set and gives up `grace_s` later (JobCancelled)."""
        limits = self.limits
        deadline = time.monotonic() + database.MAX_ATTEMPTS * (
            tracking.timeout_s + limits.worker_stalled_s + limits.worker_heartbeat_s
        )
        seen: bytes | None = None
        stop_by: float | None = None
        while True:
            async with self.pool.connection() as connection:
                row = await (
                    await connection.execute(
                        "SELECT result, progress, worker FROM ndfshade_jobs WHERE id = %s", (job_id,)
                    )
                ).fetchone()
                if row is not None and tracking.cancel.is_set() and stop_by is None:
                    await connection.execute("UPDATE ndfshade_jobs SET cancel = TRUE WHERE id = %s", (job_id,))
                    stop_by = time.monotonic() + tracking.grace_s
            if row is not None and row[0] is not None:
                return database.decode(row[0])
            if row is not None and row[2] is not None:
                tracking.started.set()
            if row is not None and row[1] is not None and row[1] != seen:
                seen = row[1]
                tracking.on_progress(database.decode(row[1]))
            now = time.monotonic()
            if stop_by is not None and now > stop_by:
                raise JobCancelled(f"the job did not stop within {tracking.grace_s:g} s of its cancel")
            if now > deadline:
                raise JobTimeout("the job was not answered in time (no worker took it, or it ran too long)")
            with contextlib.suppress(asyncio.TimeoutError):
                await asyncio.wait_for(woken.wait(), TRACKED_RECHECK_S)
            woken.clear()

    async def _forget(self, job_id: str) -> None:
        async with self.pool.connection() as connection:
            await connection.execute("DELETE FROM ndfshade_jobs WHERE id = %s", (job_id,))

    async def _refuse_when_full(self, role: str) -> None:
        """PoolBusy when `queue` jobs of the role already wait, with Retry-After from the waiting count."""
        async with self.pool.connection() as connection:
            waiting, workers = only_row(
                await (
                    await connection.execute(
                        "SELECT (SELECT count(*) FROM procrastinate_jobs WHERE queue_name = %s AND status = 'todo'), "
                        "(SELECT count(*) FROM procrastinate_workers)",
                        (role,),
                    )
                ).fetchone()
            )
        if waiting >= self.limits.queue:
            raise PoolBusy(max(1, math.ceil(waiting / max(1, workers))))

    async def stats(self) -> dict[str, dict[str, int]]:
        """Jobs per role and status, and the workers with a live heartbeat, for /healthz."""
        async with self.pool.connection() as connection:
            rows = await (
                await connection.execute(
                    "SELECT queue_name, status::text, count(*) FROM procrastinate_jobs GROUP BY 1, 2"
                )
            ).fetchall()
            workers = only_row(
                await (
                    await connection.execute(
                        "SELECT count(*) FROM procrastinate_workers"
                        " WHERE last_heartbeat > now() - make_interval(secs => %s)",
                        (self.limits.worker_stalled_s,),
                    )
                ).fetchone()
            )[0]
        answer: dict[str, dict[str, int]] = {role: {} for role in database.ROLES}
        for queue, status, count in rows:
            answer.setdefault(queue, {})[status] = count
        return {"workers": workers, "jobs": answer}

    async def _listen(self) -> None:
        """Wake waiters on NOTIFY; on a lost connection, wake them all (they re-read) and reconnect."""
        while True:
            try:
                async with await AsyncConnection.connect(self.url, autocommit=True) as connection:
                    await connection.execute(f"LISTEN {database.CHANNEL}")
                    self._wake_all()
                    async for note in connection.notifies():
                        woken = self._waiting.get(note.payload)
                        if woken is not None:
                            woken.set()
            except asyncio.CancelledError:
                raise
            except Exception as exc:  # noqa: BLE001 - the database went away; try again
                log.warning("queue: LISTEN connection lost (%s); reconnecting", exc)
                self._wake_all()
                await asyncio.sleep(RECHECK_S)

    def _wake_all(self) -> None:
        for woken in self._waiting.values():
            woken.set()
