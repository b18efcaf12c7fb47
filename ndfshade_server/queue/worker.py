"""`ndfshade worker --role ROLE`: one process that takes the role's jobs off the PostgreSQL queue.

The process warms up once (`jobs.warm_up`: a render worker creates its one pyrender EGL context)
and runs every job on that same thread, since an EGL context is current on one thread only; the
procrastinate worker's event loop stays free meanwhile to send heartbeats. One job at a time: run
as many processes as there are cores (or GPUs) to use. A job whose row is gone was abandoned by its
app server and is skipped. Every worker also runs the sweep (`database.sweep`), so a dead
worker's job is retried as long as any process of the deployment is up.

A job past the role's timeout (`render_timeout_s`, `ingest_timeout_s`) is answered as the pools
answer one (a timeout, 504) and, since its thread cannot be stopped, the worker then leaves the
queue and exits with HUNG_JOB_EXIT (75, EX_TEMPFAIL) for its supervisor to start it again, as a
pool replaces a killed worker.

A long job (`jobs.REPORTING`: a path-traced render) runs under `long_job_timeout_s` and is handed
a `progress.Reporter` that writes each record into the job's row and stops the job (JobCancelled,
answered ``{"cancelled": ...}``) once the app server has asked for a cancel (`database.report_progress`).
Another cooperative job (`jobs.COOPERATIVE`: a reference render, a fit) gets a reporter that sends
nothing and stops the job once its row is gone (its app server gave up on it: the client hung up),
looked up at most every ROW_CHECK_S, so the worker is free for the next job.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import functools
import os
import socket
import sys
import threading
import time
from typing import Any

from psycopg_pool import AsyncConnectionPool

from ndfshade_core.errors import InputError

from ..limits import Limits
from . import database
from .jobs import COOPERATIVE, JOBS, REPORTING, warm_up
from .progress import JobCancelled, Reporter

HUNG_JOB_EXIT = 75  # EX_TEMPFAIL: a job outlived its timeout and still holds the one job thread
ROW_CHECK_S = 0.5  # how often a cooperative job looks whether its row is still there


def run_worker(role: str, url: str, limits: Limits) -> int:
    """Warm up, print ``ndfshade: ROLE worker ready (pid N)``, and take jobs until SIGINT/SIGTERM
    (0) or until a job outlives its timeout (then the process ends at once with HUNG_JOB_EXIT)."""
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    database.check_schema(url)
    executor = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"{role}-job")
    executor.submit(warm_up, role).result()
    if asyncio.run(_serve(role, url, limits, executor)):
        print(
            f"ndfshade: the {role} worker stops: a job outlived its timeout and holds its thread; "
            "start the worker again (a supervisor does)",
            file=sys.stderr,
            flush=True,
        )
        os._exit(HUNG_JOB_EXIT)  # the stuck thread would block an orderly exit
    return 0


def _row_reporter(pool: AsyncConnectionPool, job_id: str, loop: asyncio.AbstractEventLoop) -> Reporter:
    """A reporter for a job running on the executor thread: each record is written to the job's row on
    the event loop (`database.report_progress`), and what that reads back decides whether to stop."""
    stop = threading.Event()

    def send(record: dict[str, Any]) -> None:
        if asyncio.run_coroutine_threadsafe(database.report_progress(pool, job_id, record), loop).result(timeout=30):
            stop.set()

    return Reporter(send, stop.is_set)


def _row_watch(pool: AsyncConnectionPool, job_id: str, loop: asyncio.AbstractEventLoop) -> Reporter:
    """A reporter for a cooperative job nobody follows: it sends nothing, and stops the job once its row is gone."""
    checked, gone = [0.0], threading.Event()

    async def row_exists() -> bool:
        async with pool.connection() as connection:
            query = await connection.execute("SELECT 1 FROM ndfshade_jobs WHERE id = %s", (job_id,))
            return await query.fetchone() is not None

    def cancelled() -> bool:
        if not gone.is_set() and time.monotonic() - checked[0] >= ROW_CHECK_S:
            checked[0] = time.monotonic()
            if not asyncio.run_coroutine_threadsafe(row_exists(), loop).result(timeout=30):
                gone.set()
        return gone.is_set()

    return Reporter(lambda record: None, cancelled)


async def _serve(role: str, url: str, limits: Limits, executor: concurrent.futures.Executor) -> bool:
    """Take jobs until stopped; True if a job hung (the worker must restart)."""
    app = database.make_app(url)
    pool = AsyncConnectionPool(url, min_size=1, max_size=2, open=False, kwargs={"autocommit": True})
    await pool.open()
    name = f"{role}@{socket.gethostname()}:{os.getpid()}"
    work = JOBS[role]
    timeout_s = limits.job_timeout_s(role)
    hung = asyncio.Event()

    @app.task(name=database.task_name(role), queue=role, pass_context=True)
    async def take(context: Any, id: str, kind: str) -> None:  # noqa: A002 - procrastinate passes kwargs by name
        async with pool.connection() as connection:
            row = await (
                await connection.execute(
                    "UPDATE ndfshade_jobs SET worker = %s, attempt = %s WHERE id = %s RETURNING payload",
                    (name, context.job.attempts + 1, id),
                )
            ).fetchone()
        if row is None:
            return  # its app server gave up on it (client gone, timeout) and deleted the row
        payload = database.decode(row[0])
        limit_s = timeout_s
        if kind in REPORTING:
            payload["report"] = _row_reporter(pool, id, asyncio.get_running_loop())
            limit_s = limits.long_job_timeout_s
        elif kind in COOPERATIVE:
            payload["report"] = _row_watch(pool, id, asyncio.get_running_loop())
        running = asyncio.get_running_loop().run_in_executor(executor, functools.partial(work[kind], **payload))
        try:
            value = await asyncio.wait_for(asyncio.shield(running), limit_s)
            result: dict[str, Any] = {"ok": value}
        except TimeoutError:
            result = {"timeout": f"the {role} job took longer than {limit_s:g} s and was stopped"}
            hung.set()
        except JobCancelled as exc:
            result = {"cancelled": str(exc)}
        except InputError as exc:
            result = {"input": [exc.message, exc.field]}
        except MemoryError:
            result = {"error": "out of memory"}
        except Exception as exc:  # noqa: BLE001 - reported to the request, the worker keeps serving
            result = {"error": f"{type(exc).__name__}: {exc}"}
        async with pool.connection() as connection:
            await database.finish(connection, id, result)

    async with app.open_async():
        sweeper = asyncio.create_task(database.sweep_forever(app, pool, limits))
        taking = asyncio.create_task(
            app.run_worker_async(
                queues=[role],
                name=name,
                concurrency=1,
                update_heartbeat_interval=limits.worker_heartbeat_s,
                stalled_worker_timeout=limits.worker_stalled_s,
            )
        )
        print(f"ndfshade: {role} worker ready (pid {os.getpid()})", flush=True)
        stuck = asyncio.create_task(hung.wait())
        try:
            await asyncio.wait({taking, stuck}, return_when=asyncio.FIRST_COMPLETED)
            if hung.is_set():
                taking.cancel()  # procrastinate leaves the queue in order: the hung job is already answered
            await asyncio.gather(taking, return_exceptions=True)
        finally:
            stuck.cancel()
            sweeper.cancel()
            await pool.close()
    return hung.is_set()
