"""Long jobs on the PostgreSQL job queue: a path-traced render's progress travels through its job row to
the app server and on to the client, a cancel set on the row stops the `ndfshade worker` between chunks
(the worker lives on and takes the next job), and the migration adding those columns runs on a
database of the previous schema."""

from __future__ import annotations

import json
import time
from typing import Iterator

import psycopg
import pytest
from live_server import LiveServer, start_server

from ndfshade_server.queue import database

from .test_cancel import send_and_hold
from .test_jobs import CHUNK_RAYS, follow, job_request, running_with_progress
from .test_workers import render_request


@pytest.fixture(scope="module")
def queued(postgres, tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    """An app server on the queue with one render and one ingest `ndfshade worker`."""
    url = postgres.database("long_jobs")
    server = start_server(
        tmp_path_factory.mktemp("jobs-queue") / "data",
        {"NDFSHADE_DATABASE_URL": url},
        pathtraced_chunk_rays=CHUNK_RAYS,
        cancel_grace_s=5,
        pathtraced_spp=4096,
    )
    yield server
    server.stop()


def test_progress_comes_through_the_job_row_and_a_cancel_stops_the_worker(queued: LiveServer) -> None:
    job = queued.client.post("/api/jobs/pathtraced", json=job_request(spp=24, max_depth=2)).json()
    done, seen = follow(queued, job["id"], {"done", "failed", "cancelled"})
    assert done["state"] == "done", done
    fractions = [status["progress"] for status in seen if status["state"] == "running"]
    assert len({f for f in fractions if 0 < f < 1}) >= 2 and fractions == sorted(fractions)
    assert queued.client.get(done["result"]["npy"]).status_code == 200

    worker = queued.queue_workers[0]
    assert worker.role == "render"
    long = queued.client.post("/api/jobs/pathtraced", json=job_request(spp=4096)).json()
    running_with_progress(queued, long["id"])
    cancelled = queued.client.delete(f"/api/jobs/{long['id']}").json()
    assert cancelled["state"] == "cancelled" and cancelled["progress"] < 1
    assert worker.process.poll() is None  # it stopped the job and lives on
    following = queued.client.post("/api/jobs/pathtraced", json=job_request(spp=8)).json()
    assert follow(queued, following["id"], {"done", "failed"}, seconds=30.0)[0]["state"] == "done"


def test_an_abandoned_reference_render_frees_the_queue_worker(queued: LiveServer) -> None:
    """Its client hangs up and its app server deletes the row: the worker stops the render at a checkpoint
    (it would run for over a minute, past the 60 s timeout that makes a worker exit) and answers the next."""
    slow = render_request(128)
    slow["scene"]["environment"] = {"builtin": "studio"}
    sock = send_and_hold(queued.url, "POST", "/api/render", json.dumps(slow).encode())
    with psycopg.connect(queued.env["NDFSHADE_DATABASE_URL"], autocommit=True) as connection:
        deadline = time.monotonic() + 60
        while (
            connection.execute("SELECT 1 FROM ndfshade_jobs WHERE kind = 'render' AND worker IS NOT NULL").fetchone()
            is None
        ):
            assert time.monotonic() < deadline, "no worker took the render"
            time.sleep(0.05)
    time.sleep(1.0)  # into the render
    sock.close()
    began = time.monotonic()
    quick = queued.client.post("/api/render", json=render_request(16), timeout=90)
    waited = time.monotonic() - began
    print(f"\nqueue worker: the next render answered {waited:.1f} s after the abandoned one's client left")
    assert quick.status_code == 200, quick.text
    assert waited < 20.0
    assert queued.queue_workers[0].process.poll() is None  # the same worker, still running


def test_the_progress_migration_runs_on_a_database_of_the_first_schema(postgres) -> None:
    url = postgres.database("jobs_first_schema", upgrade=False)
    with psycopg.connect(url, autocommit=True) as connection:  # the queue as the first schema made it
        connection.execute("CREATE TABLE ndfshade_queue_schema (version INTEGER NOT NULL)")
        connection.execute("INSERT INTO ndfshade_queue_schema (version) VALUES (1)")
        for statement in database.MIGRATIONS[0]:
            connection.execute(statement)
        connection.execute(
            "INSERT INTO ndfshade_jobs (id, role, kind, payload, created) VALUES ('old', 'render', 'fit', '', 0)"
        )
    assert database.upgrade(url) == (1, len(database.MIGRATIONS))
    database.check_schema(url)
    with psycopg.connect(url, autocommit=True) as connection:
        assert connection.execute("SELECT progress, cancel FROM ndfshade_jobs WHERE id = 'old'").fetchone() == (
            None,
            False,
        )
