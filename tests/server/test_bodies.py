"""Request bodies against a live server: refused unread, early errors readable, bounded memory, stalls timed out."""

from __future__ import annotations

import json
import socket
import time
import urllib.error
import urllib.request
from pathlib import Path
from urllib.parse import urlsplit

import pytest
from live_server import LiveServer, start_server

from .conftest import material_json

MIB = 1024 * 1024


def resident_mib(pid: int, field: str = "VmRSS") -> float:
    """A process's resident memory (or its peak, field VmHWM) in MiB, from /proc."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    raise AssertionError(f"no {field} for pid {pid}")


def urllib_post(url: str, body: bytes, content_type: str = "application/json") -> tuple[int, dict]:
    """POST the way Python's urllib does it: the whole body is sent before the answer is read."""
    request = urllib.request.Request(url, data=body, method="POST", headers={"content-type": content_type})
    try:
        with urllib.request.urlopen(request, timeout=60) as answer:
            return answer.status, json.loads(answer.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())


def open_upload(
    url: str, declared: int, sent: int, path: str = "/api/meshes", content_type: str = "multipart/form-data; boundary=b"
) -> socket.socket:
    """A connection that declares a `declared`-byte body, sends `sent` bytes of it and stops."""
    parts = urlsplit(url)
    sock = socket.create_connection((parts.hostname, parts.port))
    sock.sendall(
        f"POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: {content_type}\r\n"
        f"Content-Length: {declared}\r\n\r\n".encode()
    )
    chunk = b"\0" * MIB
    while sent > 0:
        sock.sendall(chunk[:sent])
        sent -= len(chunk)
    return sock


def answer_of(sock: socket.socket, timeout: float = 60.0) -> tuple[int, dict[str, str], bytes]:
    """Status, headers and body of the (connection-closing) answer on `sock`."""
    sock.settimeout(timeout)
    data = b""
    while True:
        chunk = sock.recv(65536)
        if not chunk:
            break
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    if not head:
        raise AssertionError("connection closed without an answer")
    lines = head.decode("latin-1").split("\r\n")
    headers = dict(line.split(": ", 1) for line in lines[1:])
    return int(lines[0].split(" ", 2)[1]), {k.lower(): v for k, v in headers.items()}, body


def status_of(sock: socket.socket) -> int:
    return answer_of(sock)[0]


def test_naive_client_reads_early_413_404_and_405(server: LiveServer) -> None:
    """urllib sends everything, then reads: the early answers must still reach it (7 of 7, not a reset)."""
    too_big = json.dumps(material_json(name="x" * (1024 * 1024 + 10))).encode()
    for _ in range(7):
        status, answer = urllib_post(server.url + "/api/materials", too_big)
        assert status == 413 and answer["field"] == "body", answer
    status, answer = urllib_post(server.url + "/no-such-route", b"x" * (3 * MIB))
    assert status == 404 and "error" in answer
    status, answer = urllib_post(server.url + "/healthz", b"x" * (3 * MIB))
    assert status == 405 and "error" in answer
    status, answer = urllib_post(server.url + "/api/meshes", b"x" * (3 * MIB), "multipart/form-data; boundary=b")
    assert status == 413 and answer["field"] == "body"


@pytest.mark.parametrize(
    "method, path, body, allow",
    [
        ("DELETE", "/api/materials", None, "GET, HEAD, POST"),  # no body: answered by the router
        ("PUT", "/api/materials", b"{}", "GET, HEAD, POST"),  # a body: refused at the head (BodyGate)
        ("DELETE", "/healthz", None, "GET, HEAD"),
        ("PATCH", "/api/meshes", b"x", "POST"),
    ],
)
def test_405_allow_names_every_method_of_the_path(
    server: LiveServer, method: str, path: str, body: bytes | None, allow: str
) -> None:
    """Issue 23 item 9: /api/materials' 405 said `Allow: POST`, leaving out its GET (another route)."""
    answer = server.client.request(
        method, path, content=body, headers={"content-type": "application/json"} if body else {}
    )
    assert answer.status_code == 405, answer.text
    assert answer.headers["allow"] == allow
    assert answer.json()["error"] == "method not allowed"


def test_unknown_routes_do_not_buffer_bodies(server: LiveServer) -> None:
    """Bodies to a path that does not exist are refused at the head; the server's memory does not grow by them."""
    before = resident_mib(server.process.pid)
    socks = [open_upload(server.url, 8 * MIB, 8 * MIB, path="/no-such-route") for _ in range(12)]
    try:
        assert [status_of(sock) for sock in socks] == [404] * len(socks)
        grown = resident_mib(server.process.pid) - before
    finally:
        for sock in socks:
            sock.close()
    print(f"\n12 × 8 MiB to an unknown route: server RSS grew {grown:.1f} MiB")
    assert grown < 32, f"server RSS grew {grown:.1f} MiB for 96 MiB sent to an unknown route"
    assert server.client.get("/healthz").status_code == 200


def test_stalled_uploads_are_spooled_capped_and_timed_out(tmp_path: Path) -> None:
    """20 uploads stopping one byte short (scaled: 6 MiB each): at most `uploads` are taken at once (the rest
    503 + Retry-After), those time out with 408, memory stays bounded, and a real upload then succeeds."""
    live = start_server(tmp_path / "data", uploads="4", body_timeout_s="4")
    try:
        pid = live.process.pid
        before = resident_mib(pid)
        socks = [open_upload(live.url, 6 * MIB, 6 * MIB - 1) for _ in range(20)]
        held = resident_mib(pid) - before
        statuses = sorted(status_of(sock) for sock in socks)
        for sock in socks:
            sock.close()
        print(
            f"\n20 stalled 6 MiB uploads: server RSS +{held:.1f} MiB while held, peak "
            f"{resident_mib(pid, 'VmHWM'):.0f} MiB; answers {statuses}"
        )
        # a slot freed by a timeout may go to a connection still sending, so 408s can exceed 4 on a slow machine
        assert set(statuses) == {408, 503} and statuses.count(408) >= 4 and statuses.count(503) >= 10, statuses
        assert held < 48, f"server RSS grew {held:.1f} MiB holding 120 MiB of stalled bodies"
        busy = live.client.post("/api/meshes", files={"file": ("t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")})
        assert busy.status_code == 201, busy.text
    finally:
        live.stop()


def test_over_capacity_answer_carries_retry_after(tmp_path: Path) -> None:
    live = start_server(tmp_path / "data", uploads="1", body_timeout_s="30")
    try:
        holder = open_upload(live.url, MIB, 1000)
        deadline = time.monotonic() + 30
        while True:  # wait until the holder's body is being received: the next one is then turned away
            status, headers, body = answer_of(open_upload(live.url, MIB, MIB))
            if status == 503 or time.monotonic() > deadline:
                break
        holder.close()
        assert status == 503 and int(headers["retry-after"]) >= 1
        assert json.loads(body)["error"].startswith("the server is receiving 1 uploads")
    finally:
        live.stop()
