"""Hardening helpers: a real `ndfshade serve` subprocess, store counts, material builders.

Every hardening test talks HTTP to a live uvicorn server on loopback (no app objects in
process), so what is tested is what a hostile client sees; the store is checked by reading
its SQLite file directly.
"""

from __future__ import annotations

import base64
import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import httpx
import numpy as np

from ndfshade_core.imageio import encode_png8
from ndfshade_core.material import MATERIAL_FORMAT, canonical_json
from ndfshade_core.ndf.presets import beckmann

REPO_ROOT = Path(__file__).resolve().parents[2]
STARTUP_TIMEOUT_S = 60.0
BANNER = "ndfshade: serving "


@dataclass
class LiveServer:
    """One `ndfshade serve` process on a free loopback port over `data_dir`."""

    data_dir: Path
    workers: int = 1
    env: dict[str, str] = field(default_factory=dict)
    process: subprocess.Popen | None = None
    url: str = ""

    def start(self) -> "LiveServer":
        """Start the server and wait until /healthz answers 200."""
        environment = {**os.environ, "PYOPENGL_PLATFORM": "egl", "PYTHONUNBUFFERED": "1", **self.env}
        log = open(self.data_dir.parent / f"{self.data_dir.name}-server.log", "ab")
        self.process = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "ndfshade_core.cli",
                "serve",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--data",
                str(self.data_dir),
                "--workers",
                str(self.workers),
            ],
            cwd=REPO_ROOT,
            env=environment,
            stdout=subprocess.PIPE,
            stderr=log,
            text=True,
        )
        assert self.process.stdout is not None
        line = self.process.stdout.readline()
        assert line.startswith(BANNER), f"server did not start: {line!r} (log in {log.name})"
        self.url = line[len(BANNER) :].split()[0].rstrip("/")
        # uvicorn's access log goes to stdout: keep draining it, or a full pipe stalls the server
        threading.Thread(target=_drain, args=(self.process.stdout, log), daemon=True).start()
        deadline = time.monotonic() + STARTUP_TIMEOUT_S
        while time.monotonic() < deadline:
            try:
                if httpx.get(self.url + "/healthz", timeout=2.0).status_code == 200:
                    return self
            except httpx.TransportError:
                pass
            time.sleep(0.1)
        raise AssertionError(f"{self.url}/healthz did not answer within {STARTUP_TIMEOUT_S} s")

    def client(self, timeout: float = 60.0) -> httpx.Client:
        """An HTTP client bound to this server."""
        return httpx.Client(base_url=self.url, timeout=timeout)

    def wait_workers_ready(self, pools: tuple[str, ...] | None = None, timeout: float = STARTUP_TIMEOUT_S) -> None:
        """Wait until every worker of the named /healthz pools (default: all) has warmed up."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            health = httpx.get(self.url + "/healthz", timeout=5.0).json()
            if "queue" in health and health["queue"]["workers"] > 0:
                return  # PostgreSQL: the jobs go to `ndfshade worker` processes of their own
            pools_state = [
                value
                for key, value in health.items()
                if isinstance(value, dict) and "size" in value and (pools is None or key in pools)
            ]
            if pools_state and all(pool.get("ready", pool["alive"]) == pool["size"] for pool in pools_state):
                return
            time.sleep(0.1)
        raise AssertionError("workers did not warm up")

    def kill(self) -> None:
        """SIGKILL the server (workers are its children and die with their pipes)."""
        assert self.process is not None
        self.process.send_signal(signal.SIGKILL)
        self.process.wait(timeout=30)

    def stop(self) -> None:
        """SIGTERM and wait; SIGKILL if it does not stop in time."""
        if self.process is None or self.process.poll() is not None:
            return
        self.process.terminate()
        try:
            self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.kill()

    def worker_pids(self) -> list[int]:
        """PIDs of the worker processes: spawned children that are not the resource tracker."""
        assert self.process is not None
        pids: set[int] = set()
        for task in Path(f"/proc/{self.process.pid}/task").iterdir():
            for pid in (task / "children").read_text().split():
                try:
                    command = Path(f"/proc/{pid}/cmdline").read_bytes()
                except OSError:
                    continue
                if b"spawn_main" in command and b"resource_tracker" not in command:
                    pids.add(int(pid))
        return sorted(pids)

    def render_worker_pids(self) -> list[int]:
        """The render workers among the workers: the processes that hold an EGL context (libEGL mapped)."""
        found = []
        for pid in self.worker_pids():
            try:
                if b"libEGL" in Path(f"/proc/{pid}/maps").read_bytes():
                    found.append(pid)
            except OSError:
                continue
        return found


def _drain(stream: IO[str], log: IO[bytes]) -> None:
    for line in stream:
        log.write(line.encode())
    log.close()


def start_server(data_dir: Path, workers: int = 1, **env: str) -> LiveServer:
    """A started LiveServer; `env` holds NDFSHADE_* limit overrides."""
    data_dir.mkdir(parents=True, exist_ok=True)
    return LiveServer(data_dir=data_dir, workers=workers, env=env).start()


def store_counts(data_dir: Path) -> dict[str, int]:
    """Rows per table in the server's SQLite store, read through a read-only connection."""
    path = data_dir / "store.sqlite3"
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=30.0)
    try:
        tables = [row[0] for row in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
        return {table: db.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0] for table in tables}
    finally:
        db.close()


def cache_files(data_dir: Path) -> int:
    """Files in the server's derived-data cache."""
    return sum(1 for path in (data_dir / "cache").rglob("*") if path.is_file())


def png_uri(data: bytes) -> str:
    """Image bytes as the data URI a material embeds."""
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def ndf_png(size: int = 16, roughness: float = 0.3) -> bytes:
    """A small valid Beckmann NDF as 8-bit PNG bytes."""
    image = beckmann(size, roughness)
    return encode_png8(np.clip(np.rint(image / image.max() * 255.0), 0, 255).astype(np.uint8))


def material_json(
    name: str = "test", kd: tuple[float, float, float] = (0.2, 0.2, 0.2), image: bytes | None = None, **overrides: Any
) -> dict[str, Any]:
    """A valid material JSON document; distinct names or kd give distinct content ids."""
    document: dict[str, Any] = {
        "format": MATERIAL_FORMAT,
        "name": name,
        "kd": list(kd),
        "ndf": {"image": png_uri(image if image is not None else ndf_png())},
    }
    document.update(overrides)
    return document


def canonical(document: Any) -> bytes:
    """The canonical JSON bytes of a document (the core's definition)."""
    return canonical_json(document)
