"""Slow readers (issue 23, item 2): a large answer is streamed from the cache a chunk at a time, a
client that stops reading is cut off after `send_timeout_s`, and readers that never read cannot
pin the answer in the server's memory.

The probe: 24 clients that never read a 100 MB `/api/environments/{id}/radiance` took the server
from 267 to 2 722 MiB, all still open at 60 s. Scaled down here: 12 clients, a 24 MiB radiance,
a 3 s send timeout."""

from __future__ import annotations

import io
import socket
import time
from pathlib import Path
from urllib.parse import urlsplit

import numpy as np
from live_server import start_server

READERS = 12
SEND_TIMEOUT_S = 3.0


def resident_mib(pid: int) -> float:
    """The process's resident memory (VmRSS) in MiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS line")


def stalled_reader(url: str, path: str) -> socket.socket:
    """A connection that asks for `path` and then reads nothing (a small receive buffer, as a stalled client has)."""
    parts = urlsplit(url)
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.connect((parts.hostname, parts.port))
    sock.sendall(f"GET {path} HTTP/1.1\r\nHost: x\r\n\r\n".encode())
    return sock


def read_until_closed(sock: socket.socket, seconds: float) -> tuple[int, bool]:
    """(bytes read, whether the server closed the connection) reading for at most `seconds`."""
    sock.settimeout(1.0)
    total, deadline = 0, time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            chunk = sock.recv(1 << 20)
        except TimeoutError:
            continue
        if not chunk:
            return total, True
        total += len(chunk)
    return total, False


def test_readers_that_never_read_are_bounded_and_cut_off(tmp_path: Path) -> None:
    sky = np.random.default_rng(2).uniform(0, 4, (1024, 2048, 3)).astype(np.float32)  # 24 MiB of radiance
    upload = io.BytesIO()
    np.save(upload, sky)
    server = start_server(tmp_path / "data", workers=1, send_timeout_s=SEND_TIMEOUT_S)
    try:
        with server.new_client(timeout=120) as client:
            answer = client.post("/api/environments", files={"file": ("sky.npy", upload.getvalue())})
            assert answer.status_code == 201, answer.text
            path = f"/api/environments/{answer.json()['id']}/radiance"
            whole = client.get(path)  # made once and cached; then every answer streams from the cache file
            assert whole.status_code == 200 and len(whole.content) > sky.nbytes
            assert whole.content.endswith(sky.tobytes())
            before = resident_mib(server.process.pid)
            readers = [stalled_reader(server.url, path) for _ in range(READERS)]
            time.sleep(1.5)
            held = resident_mib(server.process.pid) - before
            # meanwhile a reader that reads gets the whole answer
            assert client.get(path).content == whole.content
            time.sleep(SEND_TIMEOUT_S + 2)  # none of them reads for longer than the send timeout
            closed = [read_until_closed(sock, 20) for sock in readers]
        for sock in readers:
            sock.close()
        print(f"\n{READERS} stalled readers of a {len(whole.content) / 2**20:.0f} MiB answer: +{held:.0f} MiB resident")
        assert held < 48, f"{READERS} stalled readers pinned {held:.0f} MiB"  # whole answers: ≈ {READERS} × 24 MiB
        assert all(was_closed and total < len(whole.content) for total, was_closed in closed), closed
    finally:
        server.stop()
