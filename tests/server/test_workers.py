"""Render worker processes: concurrency, a killed worker, a full queue and a timed-out render.

Where a test needs a render still running at some moment (to kill its worker, or to let it
time out), it stops the worker processes with SIGSTOP before sending it: a stopped worker
cannot answer, so the outcome follows from events (the pool reports the job busy), not from
how long a render takes on this machine.
"""

from __future__ import annotations

import io
import os
import signal
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Callable, Iterator

import httpx
import numpy as np
import pytest
from live_server import LiveServer, start_server
from PIL import Image

from .conftest import kill_and_wait, material_json


def render_request(side: int, tier: str = "reference") -> dict:
    """A reference render of a sphere, side × side pixels."""
    return {
        "scene": {"width": side, "height": side, "mesh": {"builtin": "sphere", "subdivisions": 4}},
        "material": material_json(),
        "tier": tier,
    }


def wait_for(server: LiveServer, condition: Callable[[dict], bool], seconds: float = 60.0) -> dict:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        workers = server.client.get("/healthz").json()["workers"]
        if condition(workers):
            return workers
        time.sleep(0.02)
    raise AssertionError(f"pool never reached the state; last: {workers}")


def signal_all(pids: list[int], signum: int) -> None:
    """Send `signum` to each pid that still exists."""
    for pid in pids:
        try:
            os.kill(pid, signum)
        except ProcessLookupError:
            pass


@pytest.fixture(scope="module")
def pool_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    live = start_server(tmp_path_factory.mktemp("pool"), workers="2")
    wait_for(live, lambda w: w["ready"] == 2)
    yield live
    live.stop()


@pytest.fixture(scope="module")
def tight_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    """One worker, one queue slot, a one-second render timeout."""
    live = start_server(tmp_path_factory.mktemp("tight"), workers="1", queue="1", render_timeout_s="1.0")
    wait_for(live, lambda w: w["ready"] == 1)
    yield live
    live.stop()


def test_workers_are_separate_processes(pool_server: LiveServer) -> None:
    pids = pool_server.worker_pids()
    assert len(pids) == 2 + 1 and pool_server.process.pid not in pids  # render workers + one ingest worker


def test_two_concurrent_thumbnails_for_different_materials(pool_server: LiveServer) -> None:
    ids = [
        pool_server.client.post("/api/materials", json=material_json(preset, name=preset)).json()["id"]
        for preset in ("velvet", "brushed_metal")
    ]
    with ThreadPoolExecutor(2) as executor:
        answers = list(
            executor.map(
                lambda i: httpx.get(f"{pool_server.url}/api/materials/{i}/thumbnail.png?size=64", timeout=120), ids
            )
        )
    assert [a.status_code for a in answers] == [200, 200]
    images = [np.asarray(Image.open(io.BytesIO(a.content)).convert("RGB")) for a in answers]
    assert all(image.shape == (64, 64, 3) and image.max() > 32 for image in images)
    assert not np.array_equal(images[0], images[1])


def test_killed_worker_fails_that_request_and_the_next_succeeds(pool_server: LiveServer) -> None:
    before = pool_server.client.get("/healthz").json()["workers"]
    workers = pool_server.worker_pids()
    signal_all(workers, signal.SIGSTOP)  # the render cannot finish before the kill
    with ThreadPoolExecutor(1) as executor:
        pending = executor.submit(pool_server.client.post, "/api/render", json=render_request(64))
        wait_for(pool_server, lambda w: w["busy"] >= 1)
        kill_and_wait(workers)
        answer = pending.result()
    assert answer.status_code == 503, answer.text
    assert "worker died" in answer.json()["error"] and answer.headers["retry-after"]
    assert pool_server.client.get("/healthz").status_code == 200
    again = pool_server.client.post("/api/render", json=render_request(32))
    assert again.status_code == 200, again.text
    after = wait_for(pool_server, lambda w: w["ready"] == 2)
    assert after["restarts"] >= before["restarts"] + 1
    print(f"worker restart (kill → warm): {after['last_restart_s']} s")


def test_full_queue_answers_503_with_retry_after_and_slow_render_504(tight_server: LiveServer) -> None:
    url = f"{tight_server.url}/api/render"
    workers = tight_server.worker_pids()
    signal_all(workers, signal.SIGSTOP)  # the first render can only end by the 1 s timeout
    try:
        with ThreadPoolExecutor(2) as executor:
            running = executor.submit(httpx.post, url, json=render_request(64), timeout=120)
            wait_for(tight_server, lambda w: w["busy"] == 1)
            queued = executor.submit(httpx.post, url, json=render_request(16), timeout=120)
            wait_for(tight_server, lambda w: w["queued"] == 1)
            refused = tight_server.client.post("/api/render", json=render_request(16))
            assert refused.status_code == 503
            assert int(refused.headers["retry-after"]) >= 1 and "queue full" in refused.json()["error"]
            timed_out = running.result()
            assert timed_out.status_code == 504 and "longer than 1 s" in timed_out.json()["error"]
            # the stopped worker was killed and replaced; the queued job runs on the new one
            waited = queued.result()
            assert waited.status_code == 200, waited.text
    finally:
        signal_all(workers, signal.SIGCONT)
    small = tight_server.client.post("/api/render", json=render_request(16))
    assert small.status_code == 200, small.text


def test_data_dir_holds_all_state(pool_server: LiveServer) -> None:
    names = {path.name for path in Path(pool_server.data_dir).iterdir()}
    assert "store.sqlite3" in names and "cache" in names


def test_worker_past_its_memory_mark_is_replaced_after_its_job(tmp_path: Path) -> None:
    """With a mark below any worker's resident size, every job ends in a recycle, and the next job still works."""
    live = start_server(tmp_path / "data", workers="1", worker_memory_bytes=str(32 * 1024 * 1024))
    try:
        wait_for(live, lambda w: w["ready"] == 1)
        for side in (16, 24):
            answer = live.client.post("/api/render", json=render_request(side, "pixel"))
            assert answer.status_code == 200, answer.text
        wait_for(live, lambda w: w["recycled"] == 2 and w["ready"] == 1)
        again = live.client.post("/api/render", json=render_request(16, "pixel"))
        assert again.status_code == 200, again.text
    finally:
        live.stop()
