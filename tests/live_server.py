"""The one way tests start a real `ndfshade serve`: a subprocess on a free loopback port over a data dir.

Every server, hardening and browser test talks HTTP to such a process (uvicorn, the real store, real
worker processes), so what is tested is what a client sees. Limits go in as NDFSHADE_* variables.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import IO, Callable

import httpx
from queue_workers import QueueWorker, stop_process

REPO_ROOT = Path(__file__).resolve().parent.parent
START_TIMEOUT_S = 60.0
BANNER = "ndfshade: serving "


class LiveServer:
    """One server process on `data_dir`; `client` talks to it; `restart()` reuses the data dir.

    Its stderr and access log go to `log_path`, beside the data dir. On PostgreSQL
    (NDFSHADE_DATABASE_URL in `env`) the server's jobs go through the queue, so it starts
    `queue_workers` (default: one render and one ingest worker) of its own beside it.
    `preexec_fn` runs in the server's process before it starts (e.g. to lower its limits).
    """

    def __init__(
        self,
        data_dir: Path,
        env: dict[str, str] | None = None,
        python: str = sys.executable,
        cwd: Path | None = REPO_ROOT,
        queue_workers: tuple[str, ...] = ("render", "ingest"),
        preexec_fn: Callable[[], None] | None = None,
    ) -> None:
        self.data_dir = data_dir
        self.preexec_fn = preexec_fn
        self.python = python
        self.cwd = cwd
        self.env = {**os.environ, "PYOPENGL_PLATFORM": "egl", "PYTHONUNBUFFERED": "1", **(env or {})}
        self.log_path = data_dir.with_name(data_dir.name + ".log")
        self.process: subprocess.Popen | None = None
        self.url = ""
        self.client = httpx.Client(timeout=120.0)
        self.queue_workers = (
            [QueueWorker(role, self.env, data_dir.with_name(f"{data_dir.name}.{role}.log")) for role in queue_workers]
            if self.env.get("NDFSHADE_DATABASE_URL")
            else []
        )

    def start(self) -> "LiveServer":
        """Start the server (and its queue workers) and wait until /healthz answers 200."""
        stopped = [
            worker.launch()
            for worker in self.queue_workers
            if worker.process is None or worker.process.poll() is not None
        ]
        for worker in stopped:
            worker.ready()
        with open(self.log_path, "a") as log:
            self.process = subprocess.Popen(
                [self.python, "-m", "ndfshade_core.cli", "serve", "--host", "127.0.0.1", "--port", "0"]
                + ["--data", str(self.data_dir)],
                stdout=subprocess.PIPE,
                stderr=log,
                text=True,
                env=self.env,
                cwd=self.cwd,
                preexec_fn=self.preexec_fn,
            )
        assert self.process.stdout is not None
        line = self.process.stdout.readline()
        if not line.startswith(BANNER):
            self.process.kill()
            raise RuntimeError(f"server did not print its URL: {line!r} (log in {self.log_path})")
        # Keep draining stdout (uvicorn's access log): a full pipe would block the server.
        threading.Thread(target=_copy_lines, args=(self.process.stdout, self.log_path), daemon=True).start()
        self.url = line[len(BANNER) :].split()[0].rstrip("/")
        self.client = httpx.Client(base_url=self.url, timeout=120.0)
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            try:
                if self.client.get("/healthz").status_code == 200:
                    return self
            except httpx.TransportError:
                time.sleep(0.05)
        raise RuntimeError(f"{self.url}/healthz did not answer within {START_TIMEOUT_S} s")

    def new_client(self, timeout: float = 60.0) -> httpx.Client:
        """A client of its own (a connection pool apart from `client`), bound to this server."""
        return httpx.Client(base_url=self.url, timeout=timeout)

    def stop(self, keep_workers: bool = False) -> None:
        """SIGTERM and wait (SIGKILL if it does not stop in time); its queue workers too unless kept."""
        stop_process(self.process)
        self.client.close()
        if not keep_workers:
            for worker in self.queue_workers:
                worker.stop()

    def restart(self) -> None:
        """Stop and start again on the same data dir (the queue workers keep running)."""
        self.stop(keep_workers=True)
        self.start()

    def kill(self) -> None:
        """SIGKILL the server (its workers are its children and die with their pipes)."""
        assert self.process is not None
        self.process.send_signal(signal.SIGKILL)
        self.process.wait(timeout=30)

    def wait_workers_ready(self, pools: tuple[str, ...] | None = None, timeout: float = START_TIMEOUT_S) -> None:
        """Wait until every worker of the named /healthz pools (default: all) has warmed up."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            health = self.client.get("/healthz", timeout=5.0).json()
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

    def worker_pids(self) -> list[int]:
        """Pids of the worker processes: spawned children that are not the resource tracker."""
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


def _copy_lines(stream: IO[str], path: Path) -> None:
    """Append every line of `stream` to the file at `path` until the stream closes."""
    with open(path, "a") as log:
        for line in stream:
            log.write(line)


def start_server(
    data_dir: Path,
    environment: dict[str, str] | None = None,
    queue_workers: tuple[str, ...] = ("render", "ingest"),
    **limits: object,
) -> LiveServer:
    """A started server with NDFSHADE_* limits from `limits` (names without the prefix, e.g. workers=1) and
    `environment` as it is (e.g. the `store_env` fixture's, for the store backend). It keeps no warm
    spare workers unless asked (`warm_spares=1`): the suite's servers start faster without them."""
    data_dir.mkdir(parents=True, exist_ok=True)
    limits.setdefault("warm_spares", 0)
    env = {**(environment or {}), **{f"NDFSHADE_{key.upper()}": str(value) for key, value in limits.items()}}
    return LiveServer(data_dir, env, queue_workers=queue_workers).start()
