"""Trickled bodies (issue 23, item 1): a body must keep a mean rate and finish within a deadline, and
slow file uploads hold upload slots only, never the slots JSON writes are received in.

The probe: 8 sockets sending 1 byte every 10 s held all 8 body slots, and 30 of 30 material writes
answered 503 for 60 s. Scaled down here: short timeouts and a few slots."""

from __future__ import annotations

import json
import select
import socket
import time
from pathlib import Path
from urllib.parse import urlsplit

import pytest
from live_server import start_server

from .live import material_json

MULTIPART = "multipart/form-data; boundary=b"


def start_body(url: str, path: str, content_type: str, declared: int, first: bytes = b"") -> socket.socket:
    """A connection that has sent a request head declaring `declared` body bytes, and `first` of them."""
    parts = urlsplit(url)
    sock = socket.create_connection((parts.hostname, parts.port))
    sock.sendall(
        f"POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: {content_type}\r\n"
        f"Content-Length: {declared}\r\n\r\n".encode()
        + first
    )
    return sock


def status_and_error(sock: socket.socket) -> tuple[int, str]:
    """The status and JSON error of the answer on `sock` (the server closes after an early answer)."""
    sock.settimeout(60)
    data = b""
    while chunk := sock.recv(65536):
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    return int(head.split(b" ", 2)[1]), json.loads(body)["error"] if body else ""


def trickle_until_answered(url: str, path: str, declared: int, seconds: float) -> tuple[float, int, str]:
    """Send a `declared`-byte JSON body 10 bytes every 0.5 s (never a gap the body timeout would
    catch) until the server answers or `seconds` pass: (seconds taken, status, error text)."""
    sock = start_body(url, path, "application/json", declared)
    try:
        began = time.monotonic()
        while time.monotonic() - began < seconds:
            if select.select([sock], [], [], 0.5)[0]:
                return (time.monotonic() - began, *status_and_error(sock))
            sock.sendall(b" " * 10)
        return time.monotonic() - began, 0, "no answer"
    finally:
        sock.close()


@pytest.mark.parametrize(
    "limits, message",
    [
        ({"NDFSHADE_BODY_TIMEOUT_S": "2", "NDFSHADE_BODY_MIN_RATE": "1024"}, "slower than 1024 bytes/s"),
        (
            {"NDFSHADE_BODY_TIMEOUT_S": "2", "NDFSHADE_BODY_MIN_RATE": "1", "NDFSHADE_BODY_DEADLINE_S": "4"},
            "took longer than 4 s in all",
        ),
    ],
)
def test_a_trickled_body_is_cut_off(tmp_path: Path, limits: dict[str, str], message: str) -> None:
    """20 bytes/s never trips the 2 s gap timeout; the rate floor or the total deadline does."""
    live = start_server(tmp_path / "data", limits)
    try:
        taken, status, error = trickle_until_answered(live.url, "/api/materials", 100_000, 30.0)
        print(f"\ntrickled body ({limits}): {status} after {taken:.1f} s: {error}")
        assert status == 408 and message in error, (status, error)
        with live.new_client() as client:
            assert client.post("/api/materials", json=material_json(name="after")).status_code == 201
    finally:
        live.stop()


def test_slow_uploads_do_not_starve_json_writes(tmp_path: Path) -> None:
    """Both upload slots held by stalled mesh uploads: another upload is turned away, a material write is not."""
    live = start_server(tmp_path / "data", uploads=2, body_timeout_s=30)
    try:
        holders = [start_body(live.url, "/api/meshes", MULTIPART, 1024 * 1024, bytes(1000)) for _ in range(2)]
        deadline = time.monotonic() + 20
        while True:  # until both holders' bodies are being received: the next upload is then turned away
            status, error = status_and_error(start_body(live.url, "/api/meshes", MULTIPART, 1024 * 1024))
            if status == 503 or time.monotonic() > deadline:
                break
        assert status == 503 and "2 uploads" in error, error
        with live.new_client() as client:
            written = [
                client.post("/api/materials", json=material_json(name=f"write {i}")).status_code for i in range(5)
            ]
        for holder in holders:
            holder.close()
        assert written == [201] * 5, written
    finally:
        live.stop()
