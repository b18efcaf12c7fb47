"""`ndfshade worker` processes for tests on the PostgreSQL job queue (ndfshade_server/queue/database.py)."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
from pathlib import Path


def start_workers(roles: tuple[str, ...], env: dict[str, str], log_dir: Path) -> list["QueueWorker"]:
    """One started worker per role (a role twice: two workers), warming up side by side."""
    workers = [
        QueueWorker(role, env, log_dir / f"worker-{index}-{role}.log").launch() for index, role in enumerate(roles)
    ]
    return [worker.ready() for worker in workers]


def _copy_lines(stream, path: Path) -> None:
    with open(path, "a") as log:
        for line in stream:
            log.write(line)


def stop_process(process: subprocess.Popen | None, timeout_s: float = 20) -> None:
    """SIGTERM a running process, as a host shutting down would; SIGKILL it if it is not gone in `timeout_s`."""
    if process is not None and process.poll() is None:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


class QueueWorker:
    """One `ndfshade worker --role ROLE` process on the job queue of `env`'s database."""

    def __init__(self, role: str, env: dict[str, str], log_path: Path) -> None:
        self.role = role
        self.env = env
        self.log_path = log_path
        self.process: subprocess.Popen | None = None

    def start(self) -> "QueueWorker":
        """Start it and wait until it says it is warm and taking jobs."""
        return self.launch().ready()

    def launch(self) -> "QueueWorker":
        """Start the process (warming up takes a while: `ready` waits for it)."""
        with open(self.log_path, "a") as log:
            self.process = subprocess.Popen(
                [sys.executable, "-m", "ndfshade_core.cli", "worker", "--role", self.role],
                stdout=subprocess.PIPE,
                stderr=log,
                text=True,
                env=self.env,
            )
        return self

    def ready(self) -> "QueueWorker":
        """Wait for the line it prints once warm."""
        assert self.process is not None
        line = self.process.stdout.readline()
        if "worker ready" not in line:
            self.process.kill()
            raise RuntimeError(f"{self.role} worker did not start: {line!r}")
        threading.Thread(target=_copy_lines, args=(self.process.stdout, self.log_path), daemon=True).start()
        return self

    def kill(self) -> None:
        """SIGKILL it, as a host failing would, and reap it."""
        assert self.process is not None
        self.process.kill()
        self.process.wait()

    def stop(self) -> None:
        stop_process(self.process)
