"""The job queue (ndfshade_server/queue/database.py) against the private PostgreSQL: two app servers, real
`ndfshade worker` processes, kill -9 of a worker mid-job, a poison job, and a thundering herd of one new thumbnail.

Every test ends with the queue drained: no procrastinate job waiting or running, no job row left.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Iterator

import psycopg
import pytest
from async_run import run_coroutine
from live_server import LiveServer
from queue_workers import QueueWorker, start_workers

from .conftest import kill_and_wait, material_json
from .test_render import SCENE

# Heartbeats twice a second and a worker dead after 3 s without one: a killed worker's job is
# retried within seconds (the defaults, 5 s and 20 s, suit hosts on a network).
QUEUE_ENV = {"NDFSHADE_WORKER_HEARTBEAT_S": "0.5", "NDFSHADE_WORKER_STALLED_S": "3"}
LONG_SCENE = {**SCENE, "width": 320, "height": 320}  # a reference render of seconds: long enough to kill mid-job
HERD = 32


class Deployment:
    """Two app servers and their workers (two render, one ingest) on one database and queue."""

    def __init__(self, url: str, directory: Path) -> None:
        self.url = url
        self.directory = directory
        self.env = {**os.environ, "PYOPENGL_PLATFORM": "egl", "NDFSHADE_DATABASE_URL": url, **QUEUE_ENV}
        self.workers = start_workers(("render", "render", "ingest"), self.env, directory)
        self.servers = [
            LiveServer(directory / f"app{index}", {"NDFSHADE_DATABASE_URL": url, **QUEUE_ENV}, queue_workers=()).start()
            for index in range(2)
        ]

    def sql(self, query: str, args: tuple = ()) -> list[tuple]:
        with psycopg.connect(self.url, autocommit=True) as connection:
            return connection.execute(query, args).fetchall()

    def worker_of(self, job_row_id: str) -> tuple[int, int] | None:
        """(pid, attempt) of the worker running a job row, once one has taken it."""
        rows = self.sql("SELECT worker, attempt FROM ndfshade_jobs WHERE id = %s AND worker IS NOT NULL", (job_row_id,))
        return (int(rows[0][0].rsplit(":", 1)[1]), rows[0][1]) if rows else None

    def replace_dead_workers(self) -> None:
        for index, worker in enumerate(self.workers):
            if worker.process.poll() is not None:
                self.workers[index] = QueueWorker(worker.role, self.env, worker.log_path).start()

    def assert_drained(self) -> None:
        assert self.sql("SELECT count(*) FROM procrastinate_jobs WHERE status IN ('todo', 'doing')") == [(0,)]
        assert self.sql("SELECT count(*) FROM ndfshade_jobs") == [(0,)]

    def stop(self) -> None:
        for server in self.servers:
            server.stop()
        for worker in self.workers:
            worker.stop()


@pytest.fixture(scope="module")
def deployment(postgres, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Deployment]:
    live = Deployment(postgres.database("queue"), tmp_path_factory.mktemp("queue"))
    yield live
    live.stop()


@pytest.fixture
def fresh(deployment: Deployment) -> Iterator[Deployment]:
    """The deployment, with every worker alive before the test and the queue drained after it."""
    deployment.replace_dead_workers()
    yield deployment
    deployment.assert_drained()


def wait_for_job(deployment: Deployment, attempt: int) -> tuple[int, int]:
    """The (pid, attempt) of the worker that has taken the one render job in flight on its `attempt`."""
    while True:
        rows = deployment.sql("SELECT id FROM ndfshade_jobs WHERE role = 'render'")
        found = deployment.worker_of(rows[0][0]) if rows else None
        if found is not None and found[1] == attempt:
            return found
        time.sleep(0.02)


def render_body(material: dict) -> dict:
    return {"scene": LONG_SCENE, "material": material, "tier": "reference"}


def pixels(answer: bytes) -> tuple[dict, bytes]:
    """An ndfshade.image/1 answer as (header without its timing, pixel bytes)."""
    import json

    length = int.from_bytes(answer[:4], "little")
    header = json.loads(answer[4 : 4 + length])
    header.pop("render_ms")
    return header, answer[4 + length :]


def test_queue_answers_equal_the_embedded_pools_byte_for_byte(fresh: Deployment, server: LiveServer) -> None:
    material = material_json("velvet", name="queued")
    body = {"scene": SCENE, "material": material, "tier": "pixel"}
    ids = {live.client.post("/api/materials", json=material).json()["id"] for live in (*fresh.servers, server)}
    assert len(ids) == 1
    material_id = ids.pop()
    for path in (
        f"/api/materials/{material_id}",
        f"/api/materials/{material_id}/thumbnail.png?size=48&tier=pixel",
        "/api/builtin-meshes/sphere?attributes=normal,uv",
    ):
        answers = [live.client.get(path) for live in (*fresh.servers, server)]
        assert [answer.status_code for answer in answers] == [200] * 3, path
        assert answers[0].content == answers[1].content == answers[2].content, path
    renders = [pixels(live.client.post("/api/render", json=body).content) for live in (*fresh.servers, server)]
    assert renders[0] == renders[1] == renders[2]
    bad = fresh.servers[0].client.post("/api/render", json={**body, "scene": {**SCENE, "width": "wide"}})
    assert bad.status_code == 400 and bad.json()["field"].startswith("scene")  # the worker's InputError, as a 400
    assert fresh.servers[0].client.get("/healthz").json()["queue"]["workers"] == 3


def test_a_job_whose_worker_is_killed_is_retried_on_another(fresh: Deployment) -> None:
    material = material_json("ggx", name="retried")
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        answer = pool.submit(fresh.servers[0].client.post, "/api/render", json=render_body(material))
        pid, _ = wait_for_job(fresh, attempt=1)
        kill_and_wait([pid])
        survivor, _ = wait_for_job(fresh, attempt=2)
        assert survivor != pid
        response = answer.result()
    assert response.status_code == 200, response.text
    again = fresh.servers[1].client.post("/api/render", json=render_body(material))
    assert pixels(response.content) == pixels(again.content)
    assert fresh.sql(
        "SELECT attempts, status::text FROM procrastinate_jobs WHERE task_name = 'ndfshade.render' "
        "ORDER BY id DESC LIMIT 2"
    ) == [(1, "succeeded"), (2, "succeeded")]  # finished runs


def test_a_poison_job_fails_with_its_reason_after_its_attempts(fresh: Deployment) -> None:
    material = material_json("star", name="poison")
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        answer = pool.submit(fresh.servers[1].client.post, "/api/render", json=render_body(material))
        for attempt in (1, 2):
            pid, _ = wait_for_job(fresh, attempt)
            kill_and_wait([pid])  # this job kills every worker that takes it
        response = answer.result()
    assert response.status_code == 500
    assert response.json()["error"] == (
        "worker job failed: the render worker died during this job on each of its 2 attempts; it is not tried again"
    )
    assert fresh.sql(
        "SELECT attempts, status::text FROM procrastinate_jobs WHERE task_name = 'ndfshade.render' "
        "ORDER BY id DESC LIMIT 1"
    ) == [(2, "failed")]


def test_a_job_past_its_timeout_is_a_504_and_its_worker_restarts(fresh: Deployment) -> None:
    """The one render worker left has a 1 s render timeout: the long reference render is answered
    504 as the embedded pools answer it, the worker leaves the queue and exits 75 for its
    supervisor (the next test's fixture starts the two regular render workers again)."""
    kill_and_wait([worker.process.pid for worker in fresh.workers if worker.role == "render"])
    short = QueueWorker(
        "render", {**fresh.env, "NDFSHADE_RENDER_TIMEOUT_S": "1"}, fresh.directory / "worker-short.log"
    ).start()
    fresh.workers[0] = short
    began = time.monotonic()
    # a reference render in the studio environment: seconds of quadrature
    scene = {**SCENE, "width": 48, "height": 48, "environment": {"builtin": "studio"}}
    response = fresh.servers[0].client.post(
        "/api/render", json={"scene": scene, "tier": "reference", "material": material_json("ggx", name="too long")}
    )
    assert response.status_code == 504, response.text[:300]
    assert "the render job took longer than 1 s and was stopped" in response.json()["error"]
    assert short.process.wait(timeout=30) == 75
    assert time.monotonic() - began < 30
    assert "start the worker again" in short.log_path.read_text()
    # answered, so finished on the queue (not left running for the sweep to retry on another worker)
    assert fresh.sql(
        "SELECT attempts, status::text FROM procrastinate_jobs WHERE task_name = 'ndfshade.render' "
        "ORDER BY id DESC LIMIT 1"
    ) == [(1, "succeeded")]


def test_a_herd_of_one_new_thumbnail_on_two_servers_renders_it_once(fresh: Deployment) -> None:
    material_id = fresh.servers[0].client.post("/api/materials", json=material_json("silk", name="herd")).json()["id"]
    count = (
        "SELECT count(*) FROM procrastinate_jobs WHERE task_name = 'ndfshade.render' AND args->>'kind' = 'thumbnail'"
    )
    before = fresh.sql(count)[0][0]
    path = f"/api/materials/{material_id}/thumbnail.png?size=64"
    with concurrent.futures.ThreadPoolExecutor(HERD) as pool:
        answers = list(pool.map(lambda n: fresh.servers[n % 2].client.get(path), range(HERD)))
    assert [answer.status_code for answer in answers] == [200] * HERD
    assert len({answer.content for answer in answers}) == 1
    assert fresh.sql(count)[0][0] - before == 1
    assert fresh.sql("SELECT count(*) FROM ndfshade_derived") != [(0,)]


def test_a_worker_without_a_ready_queue_is_a_one_line_error(postgres) -> None:
    for url, reason in (
        ("", "needs NDFSHADE_DATABASE_URL"),
        ("postgresql://ndfshade@127.0.0.1:1/none", "cannot connect to the database"),
        (postgres.database("no_queue", upgrade=False), "run `ndfshade db upgrade`"),
    ):
        done = subprocess.run(
            [sys.executable, "-m", "ndfshade_core.cli", "worker", "--role", "render"],
            env={**os.environ, "NDFSHADE_DATABASE_URL": url},
            capture_output=True,
            text=True,
            timeout=120,
        )
        lines = done.stderr.strip().splitlines()
        assert done.returncode != 0 and len(lines) == 1 and reason in lines[0], done.stderr


def test_pruning_deletes_finished_jobs_after_their_time(fresh: Deployment) -> None:
    """Jobs aged past an hour: the succeeded ones go, a failed one stays for its day (the poison test's)."""
    from psycopg_pool import AsyncConnectionPool

    from ndfshade_server.queue import database

    fresh.sql("UPDATE procrastinate_events SET at = at - interval '2 hours' RETURNING 1")

    async def sweep() -> int:
        """One pruning sweep of our own: the deployment's sweepers take the lock every beat, so wait our turn."""
        pool = AsyncConnectionPool(fresh.url, open=False, kwargs={"autocommit": True})
        await pool.open()
        app = database.make_app(fresh.url)
        async with app.open_async():
            handled = None
            for _ in range(200):
                handled = await database.sweep(app, pool, stalled_s=3.0, prune=True)
                if handled is not None:
                    break
                await asyncio.sleep(0.05)
        await pool.close()
        return handled

    assert run_coroutine(sweep()) == 0
    assert fresh.sql("SELECT status::text, count(*) FROM procrastinate_jobs GROUP BY 1") == [("failed", 1)]
