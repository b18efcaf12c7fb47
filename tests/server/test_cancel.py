"""Abandoned requests: a queued job nobody waits for is dropped, a running reference render is stopped
(cooperatively: its worker lives on)."""

from __future__ import annotations

import json
import socket
import time
from typing import Callable, Iterator
from urllib.parse import urlsplit

import httpx
import pytest
from live_server import LiveServer, start_server

from .conftest import material_json
from .test_workers import render_request

DROPPED = 64


def pool(live: LiveServer) -> dict:
    return live.client.get("/healthz").json()["workers"]


def settle(live: LiveServer, done: Callable[[dict], bool], seconds: float = 60.0) -> dict:
    """Wait until the render pool's state satisfies `done`."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        state = pool(live)
        if done(state):
            return state
        time.sleep(0.05)
    raise AssertionError(f"render pool did not settle: {state}")


def send_and_hold(url: str, method: str, path: str, body: bytes = b"") -> socket.socket:
    """Send one request on a fresh connection and return the socket unread (closing it abandons the request)."""
    parts = urlsplit(url)
    sock = socket.create_connection((parts.hostname, parts.port))
    head = f"{method} {path} HTTP/1.1\r\nHost: x\r\nContent-Length: {len(body)}\r\n"
    if body:
        head += "Content-Type: application/json\r\n"
    sock.sendall(head.encode() + b"\r\n" + body)
    return sock


@pytest.fixture(scope="module")
def live(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    """One server with one render worker for the module's tests: each counts the pool's jobs from
    the counters as they were when it began, and leaves the pool idle and its worker ready."""
    server = start_server(tmp_path_factory.mktemp("cancel") / "data", workers="1")
    yield server
    server.stop()


def test_dropped_thumbnail_requests_are_not_rendered(live: LiveServer) -> None:
    """A long reference render holds the one worker while 64 thumbnail requests queue and hang up.

    The hang-ups are noticed in milliseconds, the render takes seconds: every abandoned job is
    dropped when the worker reaches it, and the count does not hang on a race between a short
    render finishing and a disconnect being noticed.
    """
    settle(live, lambda w: w["ready"] == 1)
    material_id = live.client.post("/api/materials", json=material_json()).json()["id"]
    before = pool(live)
    blocker = send_and_hold(live.url, "POST", "/api/render", json.dumps(render_request(1024)).encode())
    settle(live, lambda w: w["busy"] == 1)
    socks = [
        send_and_hold(live.url, "GET", f"/api/materials/{material_id}/thumbnail.png?size={16 + i}")
        for i in range(DROPPED)
    ]
    settle(live, lambda w: w["queued"] == DROPPED)
    for sock in socks:
        sock.close()
    blocker.settimeout(120)
    assert blocker.recv(64).startswith(b"HTTP/1.1 200")
    blocker.close()
    after = settle(live, lambda w: w["busy"] == 0 and w["queued"] == 0)
    rendered = after["completed"] - before["completed"] - 1  # less the blocking render
    print(
        f"\n{DROPPED} abandoned thumbnail requests: {rendered} rendered, "
        f"{after['cancelled'] - before['cancelled']} dropped from the queue"
    )
    assert rendered == 0, f"{rendered} renders ran for {DROPPED} abandoned requests"
    assert after["cancelled"] - before["cancelled"] == DROPPED
    fresh = live.client.get(f"/api/materials/{material_id}/thumbnail.png?size=200")
    assert fresh.status_code == 200 and fresh.content.startswith(b"\x89PNG")


def test_a_shared_thumbnail_keeps_rendering_for_the_caller_who_stays(live: LiveServer) -> None:
    settle(live, lambda w: w["ready"] == 1 and w["busy"] == 0)
    material_id = live.client.post("/api/materials", json=material_json()).json()["id"]
    path = f"/api/materials/{material_id}/thumbnail.png?size=300"  # not rendered before: no cache answers it
    leaver = send_and_hold(live.url, "GET", path)
    settle(live, lambda w: w["busy"] == 1)
    stayer = send_and_hold(live.url, "GET", path)
    leaver.close()
    stayer.settimeout(60)
    assert stayer.recv(64).startswith(b"HTTP/1.1 200")
    stayer.close()


def test_abandoned_reference_render_is_stopped(live: LiveServer) -> None:
    """Its client hangs up: the render stops at a checkpoint and the same warm worker serves the next job."""
    slow = render_request(128)  # under an environment: over a minute, past the 10 s grace a kill would need
    slow["scene"]["environment"] = {"builtin": "studio"}
    warm_up = json.loads(json.dumps(slow))
    warm_up["scene"].update(width=4, height=4)  # the worker builds the environment once (seconds, no checkpoint)
    assert httpx.post(live.url + "/api/render", json=warm_up, timeout=120).status_code == 200
    before = settle(live, lambda w: w["ready"] == 1 and w["busy"] == 0 and w["queued"] == 0)
    workers = live.render_worker_pids()
    body = json.dumps(slow).encode()
    socks = [send_and_hold(live.url, "POST", "/api/render", body) for _ in range(3)]
    settle(live, lambda w: w["busy"] == 1)
    for sock in socks:
        sock.close()
    after = settle(
        live,
        lambda w: w["stopped"] - before["stopped"] == 1 and w["busy"] == 0 and w["queued"] == 0 and w["ready"] == 1,
    )
    stopped, completed = after["stopped"] - before["stopped"], after["completed"] - before["completed"]
    print(
        f"\n3 abandoned 128² reference renders under an environment: {stopped} stopped mid-render, "
        f"{after['cancelled'] - before['cancelled']} dropped from the queue, {completed} completed"
    )
    assert completed == stopped  # the stopped one counts as ended; none ran to the end
    again = httpx.post(live.url + "/api/render", json=render_request(32), timeout=60)
    assert again.status_code == 200, again.text
    assert live.render_worker_pids() == workers and pool(live)["restarts"] == before["restarts"]  # no respawn
