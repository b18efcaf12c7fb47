"""Idle and slow connections (slowloris) against a live server: bounded in time and number, logged sparingly."""

from __future__ import annotations

import resource
import socket
import statistics
import time
from pathlib import Path
from urllib.parse import urlsplit

import httpx
from live_server import LiveServer, start_server

IDLE = 2000


def raise_open_files(needed: int) -> None:
    """Raise this process's soft open-file limit so it can hold `needed` sockets (the hard limit must allow it)."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft < needed:
        assert hard == resource.RLIM_INFINITY or hard >= needed, f"ulimit -Hn is {hard}, below the {needed} needed"
        resource.setrlimit(resource.RLIMIT_NOFILE, (needed, hard))


def idle_connections(url: str, count: int) -> list[socket.socket]:
    """`count` loopback connections; every other one sends half a request head and then nothing (slowloris)."""
    parts = urlsplit(url)
    socks = []
    for index in range(count):
        sock = socket.create_connection((parts.hostname, parts.port))
        if index % 2:
            sock.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: ")
        socks.append(sock)
    return socks


def closed_by_server(sock: socket.socket, timeout: float = 30.0) -> bool:
    """Whether the server closes `sock` (EOF or reset) within `timeout` seconds; data before that is skipped."""
    sock.settimeout(timeout)
    try:
        while sock.recv(65536):
            pass
        return True
    except ConnectionResetError:
        return True
    except socket.timeout:
        return False


def log_lines(live: LiveServer, text: str) -> int:
    return sum(text in line for line in live.log_path.read_text(errors="replace").splitlines())


def healthz_ms(url: str, count: int = 20) -> list[float]:
    """Latencies of `count` /healthz requests, each on a fresh connection (raw socket: no client set-up cost)."""
    parts = urlsplit(url)
    times = []
    for _ in range(count):
        began = time.perf_counter()
        with socket.create_connection((parts.hostname, parts.port), timeout=10.0) as sock:
            sock.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
            assert sock.recv(65536).startswith(b"HTTP/1.1 200")
        times.append((time.perf_counter() - began) * 1000.0)
    return times


def wait_warm(url: str) -> None:
    """Wait until every worker has started (their start-up competes for the CPU with what is measured)."""
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        health = httpx.get(url + "/healthz", timeout=10.0).json()
        if all(health[pool]["ready"] == health[pool]["size"] for pool in ("workers", "ingest")):
            return
        time.sleep(0.1)
    raise AssertionError("workers did not start")


def test_healthz_answers_with_2000_idle_connections(tmp_path: Path) -> None:
    raise_open_files(IDLE + 256)
    live = start_server(tmp_path / "data", header_timeout_s="60")
    wait_warm(live.url)
    alone = healthz_ms(live.url)
    socks = idle_connections(live.url, IDLE)
    try:
        times = healthz_ms(live.url)
        print(
            f"\n/healthz on a fresh connection: median {statistics.median(alone):.1f} ms alone, "
            f"{statistics.median(times):.1f} ms (max {max(times):.1f}) with {IDLE} idle connections open"
        )
        assert not any(closed_by_server(sock, 0.001) for sock in socks[-100:])  # under the cap, all are kept
    finally:
        for sock in socks:
            sock.close()
        live.stop()


def test_heads_that_never_finish_are_closed_and_logged_once(tmp_path: Path) -> None:
    live = start_server(tmp_path / "data", header_timeout_s="1")
    try:
        socks = idle_connections(live.url, 60)
        kept_alive = socket.create_connection((urlsplit(live.url).hostname, urlsplit(live.url).port))
        kept_alive.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        assert kept_alive.recv(65536).startswith(b"HTTP/1.1 200")
        kept_alive.sendall(b"GET /healthz HTTP/1.1\r\nHost")  # a second request head that never finishes
        assert all(closed_by_server(sock) for sock in [*socks, kept_alive])
        assert httpx.get(live.url + "/healthz", timeout=10.0).status_code == 200
        assert 1 <= log_lines(live, "sent no complete request head") <= 3
        assert log_lines(live, "Traceback") == 0
    finally:
        live.stop()


def test_past_the_connection_cap_the_longest_idle_is_closed(tmp_path: Path) -> None:
    raise_open_files(600)
    live = start_server(tmp_path / "data", header_timeout_s="60", connections="100")
    socks = idle_connections(live.url, 300)
    try:
        assert httpx.get(live.url + "/healthz", timeout=10.0).status_code == 200
        assert all(closed_by_server(sock) for sock in socks[:150])  # the oldest made room
        assert not any(closed_by_server(sock, 0.001) for sock in socks[-50:])
        assert 1 <= log_lines(live, "connection limit (100) reached") <= 3
        assert log_lines(live, "Traceback") == 0
    finally:
        for sock in socks:
            sock.close()
        live.stop()


def test_past_the_cap_a_served_keep_alive_client_outlives_sockets_that_sent_nothing(tmp_path: Path) -> None:
    raise_open_files(600)
    live = start_server(tmp_path / "data", header_timeout_s="60", connections="100")
    parts = urlsplit(live.url)
    client = socket.create_connection((parts.hostname, parts.port), timeout=10.0)
    request = b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"
    flood: list[socket.socket] = []
    try:
        client.sendall(request)
        assert client.recv(65536).startswith(b"HTTP/1.1 200")
        flood += [socket.create_connection((parts.hostname, parts.port)) for _ in range(300)]  # a reconnect flood
        assert all(closed_by_server(sock) for sock in flood[:150]), "the flood's oldest made room"
        client.sendall(request)  # the same keep-alive connection, idle the longest of all
        assert client.recv(65536).startswith(b"HTTP/1.1 200"), "the served client was closed for the flood"
    finally:
        client.close()
        for sock in flood:
            sock.close()
        live.stop()


def test_more_idle_connections_than_open_files_under_ulimit_1024(tmp_path: Path) -> None:
    """The issue's case: 1100 idle sockets against `ulimit -n 1024` (soft and hard) must not stop /healthz."""
    raise_open_files(1100 + 256)

    def low_limit() -> None:
        resource.setrlimit(resource.RLIMIT_NOFILE, (1024, 1024))

    live = LiveServer(tmp_path / "data", preexec_fn=low_limit).start()
    try:
        url = live.url
        wait_warm(url)
        socks = idle_connections(url, 1100)
        try:
            times = healthz_ms(url)
            print(f"\nulimit -n 1024, 1100 idle connections: /healthz median {statistics.median(times):.1f} ms")
        finally:
            for sock in socks:
                sock.close()
    finally:
        live.stop()
    text = live.log_path.read_text()
    assert "Traceback" not in text and "Too many open files" not in text, text[-2000:]
    assert "connection limit (640) reached" in text
