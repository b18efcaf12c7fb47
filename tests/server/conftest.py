"""Fixtures: the shared live server (tests/live_server.py) with small limits, a disk that fills up, materials."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

import pytest
from live_server import LiveServer, start_server

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.ndf.presets import PRESETS

START_TIMEOUT_S = 60.0
CACHE_BYTES = 256 * 1024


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
