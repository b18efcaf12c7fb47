"""Fixtures: a real `ndfshade serve` (uvicorn, SQLite, worker processes) on a free loopback port."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import httpx
import pytest
from queue_workers import QueueWorker, stop_process

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.ndf.presets import PRESETS

START_TIMEOUT_S = 60.0
CACHE_BYTES = 256 * 1024


def _copy_lines(stream, path: Path) -> None:
    """Append every line of `stream` to the file at `path` until the stream closes."""
    with open(path, "a") as log:
        for line in stream:
            log.write(line)


class LiveServer:
    """One server process on `data_dir`; `client` talks to it; `restart()` reuses the data dir.

    On PostgreSQL (NDFSHADE_DATABASE_URL in `env`) the server's jobs go through the queue, so it
    starts `queue_workers` (default: one render and one ingest worker) of its own beside it.
    """

    def __init__(
        self,
        data_dir: Path,
        env: dict[str, str] | None = None,
        python: str = sys.executable,
        cwd: Path | None = None,
        queue_workers: tuple[str, ...] = ("render", "ingest"),
    ) -> None:
        self.data_dir = data_dir
        self.python = python
        self.cwd = cwd
        self.env = {**os.environ, "PYOPENGL_PLATFORM": "egl", **(env or {})}
        self.process: subprocess.Popen | None = None
        self.url = ""
        self.client = httpx.Client(timeout=120.0)
        self.queue_workers = (
            [QueueWorker(role, self.env, data_dir.with_name(f"{data_dir.name}.{role}.log")) for role in queue_workers]
            if self.env.get("NDFSHADE_DATABASE_URL")
            else []
        )

    def start(self) -> "LiveServer":
        stopped = [
            worker.launch()
            for worker in self.queue_workers
            if worker.process is None or worker.process.poll() is not None
        ]
        for worker in stopped:
            worker.ready()
        log_path = self.data_dir.with_name(self.data_dir.name + ".log")
        log = open(log_path, "a")
        self.process = subprocess.Popen(
            [self.python, "-m", "ndfshade_core.cli", "serve", "--port", "0", "--data", str(self.data_dir)],
            stdout=subprocess.PIPE,
            stderr=log,
            text=True,
            env=self.env,
            cwd=self.cwd,
        )
        log.close()
        line = self.process.stdout.readline()
        if "http://" not in line:
            self.process.kill()
            raise RuntimeError(f"server did not print its URL: {line!r}")
        # Keep draining stdout (uvicorn's access log): a full pipe would block the server.
        threading.Thread(target=_copy_lines, args=(self.process.stdout, log_path), daemon=True).start()
        self.url = line.split("serving ", 1)[1].split(" ", 1)[0].rstrip("/")
        self.client = httpx.Client(base_url=self.url, timeout=120.0)
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            try:
                if self.client.get("/healthz").status_code == 200:
                    return self
            except httpx.TransportError:
                time.sleep(0.05)
        raise RuntimeError("server did not answer /healthz")

    def stop(self, keep_workers: bool = False) -> None:
        stop_process(self.process)
        self.client.close()
        if not keep_workers:
            for worker in self.queue_workers:
                worker.stop()

    def restart(self) -> None:
        self.stop(keep_workers=True)
        self.start()

    def worker_pids(self) -> list[int]:
        """Pids of the render worker processes (spawned children, not the resource tracker)."""
        assert self.process is not None
        pids = []
        for entry in Path("/proc").iterdir():
            if not entry.name.isdigit():
                continue
            try:
                stat = (entry / "stat").read_text()
                cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ")
            except OSError:
                continue
            parent = int(stat.rsplit(")", 1)[1].split()[1])
            if parent == self.process.pid and b"spawn_main" in cmdline and b"resource_tracker" not in cmdline:
                pids.append(int(entry.name))
        return pids


def kill_and_wait(pids: list[int], seconds: float = 20.0) -> None:
    """SIGKILL each pid and wait until it has wholly exited.

    A killed multi-threaded process (llvmpipe runs threads) shows its main thread as a zombie
    while the other threads are still tearing down; only when they are gone too is it dead
    to its parent, so wait for a zombie with a single task left (or for it to be reaped).
    """
    for pid in pids:
        os.kill(pid, signal.SIGKILL)
    deadline = time.monotonic() + seconds
    for pid in pids:
        while time.monotonic() < deadline:
            try:
                state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
                tasks = len(os.listdir(f"/proc/{pid}/task"))
            except (FileNotFoundError, ProcessLookupError):
                break
            if state in ("Z", "X") and tasks <= 1:
                break
            time.sleep(0.01)


def start_server(data_dir: Path, environment: dict[str, str] | None = None, **env: str) -> LiveServer:
    """Start a server with NDFSHADE_* limits from `env` (names without the prefix, e.g. WORKERS="1") and
    `environment` as it is (e.g. the `store_env` fixture's, for the store backend)."""
    return LiveServer(
        data_dir, {**(environment or {}), **{f"NDFSHADE_{key.upper()}": value for key, value in env.items()}}
    ).start()


# The shared server's small limits, so over-limit tests stay cheap.
SMALL_LIMITS = {
    "mesh_bytes": str(2 * 1024 * 1024),
    "json_bytes": str(1024 * 1024),
    "image_bytes": str(256 * 1024),
    "json_depth": "16",
    "cache_bytes": str(CACHE_BYTES),
}


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    """The shared server (SQLite store), with small limits so over-limit tests stay cheap."""
    live = start_server(tmp_path_factory.mktemp("data"), **SMALL_LIMITS)
    yield live
    live.stop()


@contextmanager
def small_tmpfs(mount_point: Path) -> Iterator[Path]:
    """A 16 MiB tmpfs at `mount_point` (made here), unmounted afterwards: a disk that fills up.

    CI runs as root and must run the tests that need it; only a developer's unprivileged
    checkout may skip them.
    """
    mount_point.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", str(mount_point)], capture_output=True, text=True
    )
    if mounted.returncode != 0:
        message = f"cannot mount a tmpfs here (needs root): {mounted.stderr.strip()}"
        if os.environ.get("CI") or os.geteuid() == 0:
            pytest.fail(message)
        pytest.skip(message)
    try:
        yield mount_point
    finally:
        subprocess.run(["umount", "-l", str(mount_point)], check=False)


def material_json(preset: str = "beckmann", size: int = 32, **fields: object) -> dict:
    """Material JSON built the way a client would: a preset NDF as a 16-bit PNG data URI."""
    return Material(ndf_image=encode_png16(PRESETS[preset](size)), **fields).to_json()
