"""Hostile-load benchmark (a script, not a test): the numbers behind the server's DoS bounds.

    .venv/bin/python -m tests.hardening.bench_hostile [--only NAME ...] [--scale 1.0]

Each part starts its own `ndfshade serve` (default limits, 2 render workers) on a temporary data
dir and prints one line:

- stalled: 20 uploads declaring 60 MiB that stop one byte short; server peak RSS and the answers
- unknown: 60 × 7.9 MiB bodies to a route that does not exist; server RSS growth
- uploads: 16 distinct ≈57 MiB binary PLY meshes, 4 at a time; peak RSS of the server and of
  the ingest worker (sampled every 20 ms), worker recycles
- idle: /healthz latency on fresh connections with 2000 idle (half slowloris) connections open
- abandoned: 64 thumbnail requests sent and dropped → renders run; then 12 dropped reference
  renders → seconds until both workers are idle again
- conditional: 200 conditional GETs of a thumbnail → share answered 304
- spares: uncached thumbnails served in 40 s, quiet and while 2 reference renders are sent and dropped
  every 2 s (issue 23 item 6: 105 quiet, 8 under churn); then, on a server of one render worker, its
  worker SIGKILLed mid-job → seconds until the next job is answered and the pool's kill-to-ready
  time, with a warm spare and without

`--scale` shrinks the byte sizes (0.1 for a quick run); the issue's numbers are scale 1.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import signal
import socket
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Callable, Iterator
from urllib.parse import urlsplit

if __package__ in (None, ""):  # run as a file: make `tests.hardening` importable from the repo root
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # and `live_server`, as pytest makes it

import httpx  # noqa: E402
import numpy as np  # noqa: E402
from live_server import LiveServer, start_server  # noqa: E402

from tests.hardening.live import material_json  # noqa: E402
from tests.server.test_bodies import open_upload  # noqa: E402

MIB = 1024 * 1024


def rss_mib(pid: int, field: str = "VmRSS") -> float:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return 0.0


class PeakSampler:
    """Samples the RSS of the server and of its workers every 20 ms; keeps the peaks."""

    def __init__(self, server: LiveServer) -> None:
        self.server = server
        self.server_peak = 0.0
        self.worker_peak = 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def __enter__(self) -> "PeakSampler":
        self._thread.start()
        return self

    def __exit__(self, *_: object) -> None:
        self._stop.set()
        self._thread.join()

    def _run(self) -> None:
        assert self.server.process is not None
        while not self._stop.wait(0.02):
            self.server_peak = max(self.server_peak, rss_mib(self.server.process.pid))
            try:
                workers = self.server.worker_pids()
            except OSError:
                continue
            for pid in workers:
                self.worker_peak = max(self.worker_peak, rss_mib(pid))


def connect(url: str) -> socket.socket:
    parts = urlsplit(url)
    return socket.create_connection((parts.hostname, parts.port))


def status_of(sock: socket.socket, timeout: float = 120.0) -> int | str:
    sock.settimeout(timeout)
    try:
        head = sock.recv(64)
    except OSError as exc:
        return type(exc).__name__
    return int(head.split(b" ", 2)[1]) if head.startswith(b"HTTP/") else "closed"


def counts(values: list) -> str:
    return ", ".join(f"{value}×{values.count(value)}" for value in sorted(set(values), key=str))


def stalled(server: LiveServer, scale: float) -> str:
    declared = int(60 * MIB * scale)
    before = rss_mib(server.process.pid)
    with PeakSampler(server) as peak:
        socks = [open_upload(server.url, declared, declared - 1) for _ in range(20)]
        held = rss_mib(server.process.pid)
        statuses = [status_of(sock) for sock in socks]
    for sock in socks:
        sock.close()
    return (
        f"20 stalled {declared / MIB:.0f} MiB uploads: server RSS {before:.0f} MiB before, {held:.0f} MiB "
        f"holding them, peak {peak.server_peak:.0f} MiB; answers {counts(statuses)}"
    )


def unknown(server: LiveServer, scale: float) -> str:
    size = int(7.9 * MIB * scale)
    before = rss_mib(server.process.pid)
    with PeakSampler(server) as peak:
        socks = [open_upload(server.url, size, size, "/no-such-route", "application/octet-stream") for _ in range(60)]
        statuses = [status_of(sock) for sock in socks]
    for sock in socks:
        sock.close()
    return (
        f"60 × {size / MIB:.1f} MiB to /no-such-route: server RSS {before:.0f} → peak {peak.server_peak:.0f} MiB; "
        f"answers {counts(statuses)}"
    )


def ply_mesh(seed: int, target_bytes: int) -> bytes:
    """A distinct binary PLY of about `target_bytes`: float64 positions and normals, random triangles."""
    rng = np.random.default_rng(seed)
    vertices = max(3, target_bytes * 3 // 4 // 48)
    faces = max(1, (target_bytes - vertices * 48) // 13)
    head = (
        f"ply\nformat binary_little_endian 1.0\nelement vertex {vertices}\n"
        "property double x\nproperty double y\nproperty double z\n"
        "property double nx\nproperty double ny\nproperty double nz\n"
        f"element face {faces}\nproperty list uchar int vertex_indices\nend_header\n"
    ).encode()
    points = rng.standard_normal((vertices, 6))
    corners = rng.integers(0, vertices, (faces, 3), dtype="<i4")
    face_rows = np.zeros(faces, dtype=[("n", "u1"), ("v", "<i4", 3)])
    face_rows["n"], face_rows["v"] = 3, corners
    return head + points.astype("<f8").tobytes() + face_rows.tobytes()


def uploads(server: LiveServer, scale: float) -> str:
    meshes = [ply_mesh(seed, int(57 * MIB * scale)) for seed in range(16)]
    answers: list[int | str] = []
    before = rss_mib(server.process.pid)

    def upload(data: bytes) -> None:
        try:
            answer = httpx.post(server.url + "/api/meshes", files={"file": ("m.ply", data)}, timeout=300)
            answers.append(answer.status_code)
        except httpx.HTTPError as exc:
            answers.append(type(exc).__name__)

    began = time.perf_counter()
    with PeakSampler(server) as peak:
        for start in range(0, len(meshes), 4):
            threads = [threading.Thread(target=upload, args=(data,)) for data in meshes[start : start + 4]]
            for thread in threads:
                thread.start()
            for thread in threads:
                thread.join()
    health = httpx.get(server.url + "/healthz").json()["ingest"]
    return (
        f"16 distinct {len(meshes[0]) / MIB:.0f} MiB PLY uploads, 4 at a time, {time.perf_counter() - began:.0f} s: "
        f"answers {counts(answers)}; peak RSS server {peak.server_peak:.0f} MiB ({before:.0f} before, "
        f"{rss_mib(server.process.pid):.0f} after), workers {peak.worker_peak:.0f} MiB; ingest workers recycled "
        f"{health['recycled']}×"
    )


def healthz_ms(url: str, count: int) -> list[float]:
    times = []
    for _ in range(count):
        began = time.perf_counter()
        with connect(url) as sock:
            sock.settimeout(30)
            sock.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
            assert sock.recv(65536).startswith(b"HTTP/1.1 200")
        times.append((time.perf_counter() - began) * 1000.0)
    return times


def idle(server: LiveServer, scale: float) -> str:
    alone = healthz_ms(server.url, 100)
    socks = []
    for index in range(2000):
        sock = connect(server.url)
        if index % 2:
            sock.sendall(b"GET / HTTP/1.1\r\nHost: x\r\nX-Slow: ")
        socks.append(sock)
    time.sleep(1.0)  # let the server accept the backlog
    held = sorted(healthz_ms(server.url, 100))
    for sock in socks:
        sock.close()
    return (
        f"/healthz on fresh connections: median {statistics.median(alone):.1f} ms alone; with 2000 idle "
        f"connections median {statistics.median(held):.1f} ms, p99 {held[98]:.1f} ms, max {held[-1]:.1f} ms"
    )


def wait_pool(server: LiveServer, done: Callable[[dict], bool], seconds: float = 300.0) -> dict:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        state = httpx.get(server.url + "/healthz").json()["workers"]
        if done(state):
            return state
        time.sleep(0.02)
    raise RuntimeError(f"pool did not settle: {state}")


def send(server: LiveServer, method: str, path: str, body: bytes = b"") -> socket.socket:
    sock = connect(server.url)
    head = f"{method} {path} HTTP/1.1\r\nHost: x\r\nContent-Length: {len(body)}\r\n"
    head += "Content-Type: application/json\r\n" if body else ""
    sock.sendall(head.encode() + b"\r\n" + body)
    return sock


def abandoned(server: LiveServer, scale: float) -> str:
    material_id = httpx.post(server.url + "/api/materials", json=material_json(name="bench")).json()["id"]
    before = wait_pool(server, lambda w: w["ready"] == w["size"])
    socks = [send(server, "GET", f"/api/materials/{material_id}/thumbnail.png?size={256 + i}") for i in range(64)]
    wait_pool(server, lambda w: w["busy"] >= 1)
    for sock in socks:
        sock.close()
    after = wait_pool(server, lambda w: w["busy"] == 0 and w["queued"] == 0)
    began = time.perf_counter()
    fresh = httpx.get(f"{server.url}/api/materials/{material_id}/thumbnail.png?size=500", timeout=300)
    fresh_s = time.perf_counter() - began
    assert fresh.status_code == 200
    render = {
        "scene": {"width": 1024, "height": 1024, "mesh": {"builtin": "sphere", "subdivisions": 4}},
        "material": material_json(name="ref"),
        "tier": "reference",
    }
    socks = [send(server, "POST", "/api/render", json.dumps(render).encode()) for _ in range(12)]
    wait_pool(server, lambda w: w["busy"] >= 1)
    dropped_at = time.perf_counter()
    for sock in socks:
        sock.close()
    final = wait_pool(server, lambda w: w["busy"] == 0 and w["queued"] == 0 and w["ready"] == w["size"])
    return (
        f"64 abandoned thumbnails: {after['completed'] - before['completed']} rendered, "
        f"{after['cancelled'] - before['cancelled']} dropped queued; next uncached thumbnail {fresh_s:.2f} s. "
        f"12 abandoned 1024² reference renders: workers idle and warm {time.perf_counter() - dropped_at:.1f} s "
        f"after the drop ({final['stopped']} stopped mid-render, {final['cancelled'] - after['cancelled']} "
        "dropped queued)"
    )


def conditional(server: LiveServer, scale: float) -> str:
    material_id = httpx.post(server.url + "/api/materials", json=material_json(name="etag")).json()["id"]
    path = f"{server.url}/api/materials/{material_id}/thumbnail.png?size=256"
    with httpx.Client(timeout=60) as client:
        tag = client.get(path).headers["etag"]
        statuses = [client.get(path, headers={"if-none-match": tag}).status_code for _ in range(200)]
    return f"200 conditional GETs of a thumbnail: {statuses.count(304)} answered 304 ({statuses.count(304) / 2:.0f}%)"


def busy_render_worker(server: LiveServer) -> int:
    """The render worker using the CPU now (the one running the job): its CPU ticks grow over 0.3 s."""

    def ticks(pid: int) -> int:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return int(fields[11]) + int(fields[12])

    pids = server.render_worker_pids()
    first = {pid: ticks(pid) for pid in pids}
    time.sleep(0.3)
    return max(pids, key=lambda pid: ticks(pid) - first[pid])


def killed_mid_job(server: LiveServer) -> tuple[float, float]:
    """SIGKILL the worker of a running reference render; (seconds until a queued 32² render is answered,
    the pool's kill-to-ready `last_restart_s`)."""
    wait_pool(server, lambda w: w["ready"] == w["size"] and w["spares"] == server_spares(server))
    render = {
        "scene": {"width": 1024, "height": 1024, "mesh": {"builtin": "sphere", "subdivisions": 4}},
        "material": material_json(name="victim"),
        "tier": "reference",
    }
    victim = send(server, "POST", "/api/render", json.dumps(render).encode())
    wait_pool(server, lambda w: w["busy"] >= 1)
    pid = busy_render_worker(server)
    os.kill(pid, signal.SIGKILL)
    killed = time.perf_counter()
    small = dict(render, scene=dict(render["scene"], width=32, height=32))
    answer = httpx.post(server.url + "/api/render", json=small, timeout=120)
    answered_s = time.perf_counter() - killed
    assert answer.status_code == 200, answer.text
    victim.close()
    state = wait_pool(server, lambda w: w["ready"] == w["size"])
    return answered_s, state["last_restart_s"]


def server_spares(server: LiveServer) -> int:
    return int(server.env.get("NDFSHADE_WARM_SPARES", "1"))


def thumbnails_in(server: LiveServer, seconds: float, churn: bool) -> int:
    """Uncached thumbnails (a fresh material, each a new size) served one after another in `seconds`,
    optionally while another thread sends 2 reference renders and drops them every 2 s."""
    material_id = httpx.post(server.url + "/api/materials", json=material_json(name=f"t{churn}")).json()["id"]
    stop = threading.Event()

    def drop_renders() -> None:
        render = {
            "scene": {"width": 1024, "height": 1024, "mesh": {"builtin": "sphere", "subdivisions": 4}},
            "material": material_json(name="dropped"),
            "tier": "reference",
        }
        while not stop.is_set():
            socks = [send(server, "POST", "/api/render", json.dumps(render).encode()) for _ in range(2)]
            stop.wait(2.0)
            for sock in socks:
                sock.close()

    dropper = threading.Thread(target=drop_renders, daemon=True)
    if churn:
        dropper.start()
    served, deadline = 0, time.monotonic() + seconds
    with httpx.Client(timeout=120) as client:
        while time.monotonic() < deadline:
            if client.get(f"{server.url}/api/materials/{material_id}/thumbnail.png?size={100 + served}").is_success:
                served += 1
    stop.set()
    if churn:
        dropper.join()
    return served


def kills(scratch: Path, warm_spares: int) -> list[tuple[float, float]]:
    """`killed_mid_job` three times on a server of one render worker (so the next job must wait for its slot)."""
    server = start_server(scratch / f"kills-{warm_spares}", workers=1, warm_spares=warm_spares)
    try:
        server.wait_workers_ready()
        return [killed_mid_job(server) for _ in range(3)]
    finally:
        server.stop()


def spares(server: LiveServer, scale: float) -> str:
    quiet, churned = thumbnails_in(server, 40.0, churn=False), thumbnails_in(server, 40.0, churn=True)
    warm, cold = kills(server.data_dir.parent, 1), kills(server.data_dir.parent, 0)

    def figures(runs: list[tuple[float, float]]) -> str:
        answered = ", ".join(f"{a:.2f}" for a, _ in runs)
        return f"next job answered {answered} s after the kill (kill to ready {max(r for _, r in runs):.3f} s at most)"

    return (
        f"render worker killed mid-job: with a warm spare {figures(warm)}; without {figures(cold)}. "
        f"Uncached thumbnails per 40 s: {quiet} quiet, {churned} while 2 reference renders are dropped every 2 s"
    )


PARTS: dict[str, Callable[[LiveServer, float], str]] = {
    "stalled": stalled,
    "unknown": unknown,
    "uploads": uploads,
    "idle": idle,
    "abandoned": abandoned,
    "conditional": conditional,
    "spares": spares,
}


def servers(scratch: Path, names: list[str]) -> Iterator[tuple[str, LiveServer]]:
    for name in names:
        server = start_server(scratch / name, workers=2, warm_spares=1)  # the default limits
        try:
            server.wait_workers_ready()
            yield name, server
        finally:
            server.stop()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", choices=sorted(PARTS), help="parts to run (default: all)")
    parser.add_argument("--scale", type=float, default=1.0, help="byte sizes × this (default 1: the issue's)")
    args = parser.parse_args(argv)
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (max(soft, min(hard, 8192)), hard))
    with tempfile.TemporaryDirectory(prefix="ndfshade-hostile-") as scratch:
        for name, server in servers(Path(scratch), args.only or list(PARTS)):
            print(f"{name}: {PARTS[name](server, args.scale)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
