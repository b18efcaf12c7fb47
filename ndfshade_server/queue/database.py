"""Render and ingest jobs on a PostgreSQL queue (procrastinate), for the deployment with many hosts.

With ``NDFSHADE_DATABASE_URL`` set, app servers do not run worker pools: each job is one row of
``ndfshade_jobs`` (its arguments, later its result, msgpack-encoded so bytes stay bytes) and one
procrastinate job on the queue named after the role, which an ``ndfshade worker --role ROLE``
anywhere takes. The worker writes the result into the row and sends ``NOTIFY ndfshade_job_done``
with the row's id in the same transaction; the app server that asked is LISTENing (`client`).
Procrastinate gives the queue itself: LISTEN/NOTIFY wake-ups, and heartbeats of workers, from
which `sweep` finds the jobs of a dead worker and retries each at most once more (`MAX_ATTEMPTS`);
a job whose worker died on every attempt is failed with a message saying so (a poison job).
A long job (`jobs.REPORTING`) writes each progress record into its row's ``progress`` and reads
back ``cancel``, which the app server sets to ask it to stop (`report_progress`).

This module holds what both sides share: the schema, the procrastinate app, the encoding, the sweep.
"""

from __future__ import annotations

import asyncio
import logging
import time
from typing import Any

import msgpack
import procrastinate
import psycopg
from procrastinate.jobs import Status
from procrastinate.schema import SchemaManager
from psycopg import AsyncConnection
from psycopg_pool import AsyncConnectionPool

from ..limits import Limits
from ..store.sql import Migrations, StoreUnavailable, only_row, pending

ROLES = ("render", "ingest")
MAX_ATTEMPTS = 2  # a job whose worker dies is retried once, on whichever worker takes it
CHANNEL = "ndfshade_job_done"
SWEEP_LOCK = 0x6E646671  # advisory lock key ("ndfq"): one sweep at a time across every host
ABANDONED_AFTER_S = 3600.0  # job rows nobody collected (their app server died) are deleted after this
PRUNE_EVERY_S = 600.0
MIGRATIONS: Migrations = (
    (
        'CREATE TABLE ndfshade_jobs (id TEXT COLLATE "C" PRIMARY KEY, role TEXT NOT NULL, kind TEXT NOT NULL, '
        "payload BYTEA NOT NULL, result BYTEA, worker TEXT, attempt INTEGER NOT NULL DEFAULT 0, "
        "created DOUBLE PRECISION NOT NULL)",
        'CREATE TABLE ndfshade_derived (key TEXT COLLATE "C" PRIMARY KEY, data BYTEA NOT NULL, '
        "created DOUBLE PRECISION NOT NULL)",
    ),
    (
        "ALTER TABLE ndfshade_jobs ADD COLUMN progress BYTEA",
        "ALTER TABLE ndfshade_jobs ADD COLUMN cancel BOOLEAN NOT NULL DEFAULT FALSE",
    ),
)
log = logging.getLogger("ndfshade.queue")


def task_name(role: str) -> str:
    """The procrastinate task (and queue) of a role's jobs."""
    return f"ndfshade.{role}"


def make_app(url: str) -> procrastinate.App:
    """A procrastinate app on the database at `url` (opened by the caller)."""
    return procrastinate.App(connector=procrastinate.PsycopgConnector(conninfo=url, min_size=1, max_size=4))


def encode(value: Any) -> bytes:
    """Job arguments or results as msgpack: JSON-like values with byte strings kept as bytes."""
    return msgpack.packb(value, use_bin_type=True)


def decode(data: bytes) -> Any:
    """What `encode` encoded."""
    return msgpack.unpackb(data, raw=False)


def upgrade(url: str) -> tuple[int, int]:
    """Install procrastinate's schema where it is missing and run the job tables' migrations, in one
    transaction under the migration lock; (version before, after) of the job tables."""
    from ..store.postgres import MIGRATE_LOCK

    with psycopg.connect(url, autocommit=True) as connection, connection.transaction():
        connection.execute("SELECT pg_advisory_xact_lock(%s)", (MIGRATE_LOCK,))
        if only_row(connection.execute("SELECT to_regclass('procrastinate_jobs')").fetchone())[0] is None:
            connection.execute(SchemaManager.get_schema())
        connection.execute("CREATE TABLE IF NOT EXISTS ndfshade_queue_schema (version INTEGER NOT NULL)")
        version = _version(connection)
        for statements in pending(version, MIGRATIONS, "the job queue"):
            for statement in statements:
                connection.execute(statement)
        connection.execute("DELETE FROM ndfshade_queue_schema")
        connection.execute("INSERT INTO ndfshade_queue_schema (version) VALUES (%s)", (len(MIGRATIONS),))
    return version, len(MIGRATIONS)


def check_schema(url: str) -> None:
    """Refuse a database whose job tables are not this ndfshade's (`ndfshade db upgrade` makes them so)."""
    try:
        with psycopg.connect(url, autocommit=True, connect_timeout=10) as connection:
            version = _version(connection)
            installed = only_row(connection.execute("SELECT to_regclass('procrastinate_jobs')").fetchone())[0]
    except psycopg.OperationalError as exc:
        raise StoreUnavailable(f"cannot connect to the database: {str(exc).strip().splitlines()[-1]}") from None
    if version != len(MIGRATIONS) or installed is None:
        pending(version, MIGRATIONS, "the job queue")
        raise StoreUnavailable(
            f"the job queue has schema version {version}, this ndfshade needs "
            f"{len(MIGRATIONS)}: run `ndfshade db upgrade`"
        )


def _version(connection: psycopg.Connection) -> int:
    if only_row(connection.execute("SELECT to_regclass('ndfshade_queue_schema')").fetchone())[0] is None:
        return 0
    row = connection.execute("SELECT version FROM ndfshade_queue_schema").fetchone()
    return 0 if row is None else row[0]


async def report_progress(pool: AsyncConnectionPool, job_id: str, record: dict[str, Any]) -> bool:
    """Write a long job's progress record into its row and wake whoever waits for it; True when the job
    should stop (a cancel was asked, or the row is gone: its app server gave up on it)."""
    async with pool.connection() as connection, connection.transaction():
        row = await (
            await connection.execute(
                "UPDATE ndfshade_jobs SET progress = %s WHERE id = %s RETURNING cancel", (encode(record), job_id)
            )
        ).fetchone()
        await connection.execute("SELECT pg_notify(%s, %s)", (CHANNEL, job_id))
    return row is None or bool(row[0])


async def finish(connection: AsyncConnection, job_id: str, result: dict[str, Any]) -> None:
    """Write a job's result (``{"ok": value}``, ``{"input": [message, field]}``, ``{"timeout": message}``,
    ``{"cancelled": message}`` or ``{"error": message}``)
    and wake whoever waits for it, in one transaction."""
    async with connection.transaction():
        await connection.execute("UPDATE ndfshade_jobs SET result = %s WHERE id = %s", (encode(result), job_id))
        await connection.execute("SELECT pg_notify(%s, %s)", (CHANNEL, job_id))


async def sweep(app: procrastinate.App, pool: AsyncConnectionPool, stalled_s: float, prune: bool = False) -> int | None:
    """Retry the jobs of workers without a heartbeat for `stalled_s`, or fail those out of attempts;
    the number handled, or None when another sweep was running. One sweep runs at a time on the
    database (a session advisory lock), so no job is retried twice; any app server or worker may
    run it. `prune` also deletes finished jobs (succeeded after an hour, failed after a day) and
    job rows nobody collected."""
    async with pool.connection() as connection:
        if not only_row(await (await connection.execute("SELECT pg_try_advisory_lock(%s)", (SWEEP_LOCK,))).fetchone())[
            0
        ]:
            return None
        try:
            handled = 0
            for job in await app.job_manager.get_stalled_jobs(seconds_since_heartbeat=stalled_s):
                role = job.task_name.removeprefix("ndfshade.")
                if role not in ROLES:
                    continue
                handled += 1
                if job.attempts + 1 < MAX_ATTEMPTS:
                    log.warning("%s job %s: its worker stopped sending heartbeats; retrying it", role, job.id)
                    await app.job_manager.retry_job(job)
                    continue
                log.warning("%s job %s: its worker died on each of %d attempts; failing it", role, job.id, MAX_ATTEMPTS)
                await app.job_manager.finish_job(job, Status.FAILED, delete_job=False)
                await finish(
                    connection,
                    str(job.task_kwargs["id"]),
                    {
                        "error": (
                            f"the {role} worker died during this job on each of its {MAX_ATTEMPTS} attempts; "
                            "it is not tried again"
                        )
                    },
                )
            if prune:
                await connection.execute(
                    "DELETE FROM ndfshade_jobs WHERE created < %s", (time.time() - ABANDONED_AFTER_S,)
                )
                await app.job_manager.delete_old_jobs(nb_hours=1)
                await app.job_manager.delete_old_jobs(nb_hours=24, include_failed=True)
            return handled
        finally:
            await connection.execute("SELECT pg_advisory_unlock(%s)", (SWEEP_LOCK,))


async def sweep_forever(app: procrastinate.App, pool: AsyncConnectionPool, limits: Limits) -> None:
    """`sweep` every `worker_heartbeat_s` until cancelled, pruning every PRUNE_EVERY_S; a failed sweep
    is tried again at the next beat."""
    pruned = time.monotonic()
    while True:
        await asyncio.sleep(limits.worker_heartbeat_s)
        prune = time.monotonic() - pruned > PRUNE_EVERY_S
        try:
            await sweep(app, pool, limits.worker_stalled_s, prune)
        except Exception:  # noqa: BLE001 - the database may be away for a moment
            log.exception("queue: sweep failed")
        else:
            pruned = time.monotonic() if prune else pruned
