"""A full disk, for real: the server's data dir on a 16 MiB tmpfs (mounted here; needs root).

The cache keeps its free-space reserve for the store and gives room back when the store needs
it; a thumbnail is served even when it cannot be cached; a write that finds the disk full is
answered 507 with a JSON error naming the cause, and nothing acknowledged is lost.
"""

from __future__ import annotations

import base64
import os
import shutil
from pathlib import Path
from typing import Iterator

import numpy as np
import pytest
from live_server import LiveServer, start_server

from ndfshade_core.imageio import encode_png8
from ndfshade_core.material import MATERIAL_FORMAT

from .conftest import small_tmpfs

MIB = 1024 * 1024
RESERVE = 3 * MIB


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    """A 16 MiB tmpfs, unmounted afterwards."""
    with small_tmpfs(tmp_path / "disk") as mount_point:
        yield mount_point


def free_bytes(path: Path) -> int:
    return shutil.disk_usage(path).free


def fill(path: Path, name: str, leave: int = 0) -> None:
    """Write a file until the disk has at most `leave` bytes free (or is full)."""
    with open(path / name, "wb") as stream:
        while free_bytes(path) > leave:
            try:
                stream.write(b"\0" * min(256 * 1024, max(4096, free_bytes(path) - leave)))
                stream.flush()
                os.fsync(stream.fileno())
            except OSError:
                break


def noisy_material(seed: int) -> dict:
    """A material with an incompressible 256² NDF image (about 200 KiB to store)."""
    noise = np.random.default_rng(seed).integers(1, 255, (256, 256, 3), dtype=np.uint8)
    uri = "data:image/png;base64," + base64.b64encode(encode_png8(noise)).decode("ascii")
    return {"format": MATERIAL_FORMAT, "name": f"noise {seed}", "ndf": {"image": uri}}


def cached_files(live: LiveServer) -> int:
    return sum(1 for path in (live.data_dir / "cache").rglob("*") if path.is_file())


def test_full_disk_is_507_and_the_cache_gives_way(small_disk: Path) -> None:
    live = start_server(small_disk / "data", disk_reserve_bytes=str(RESERVE), workers="1")
    try:
        first = live.client.post("/api/materials", json=noisy_material(0))
        assert first.status_code == 201, first.text
        material_id = first.json()["id"]

        # Thumbnails stop caching before they eat into the reserve: the cache evicts, every answer is served.
        fill(small_disk, "filler-1", leave=RESERVE + MIB)
        for size in range(300, 324):
            answer = live.client.get(f"/api/materials/{material_id}/thumbnail.png?size={size}&tier=pixel&env_samples=4")
            assert answer.status_code == 200 and answer.content.startswith(b"\x89PNG")
        assert free_bytes(small_disk) >= RESERVE - 256 * 1024, free_bytes(small_disk)
        assert 0 < cached_files(live) < 24  # some evicted to keep the reserve

        # Disk wholly full (something else filled it): a store write makes the cache give its room.
        fill(small_disk, "filler-2")
        cached = cached_files(live)
        second = live.client.post("/api/materials", json=noisy_material(1))
        assert second.status_code == 201, second.text
        assert cached_files(live) < cached

        # Full again: a thumbnail that cannot be cached is served all the same.
        fill(small_disk, "filler-3")
        uncached = live.client.get(f"/api/materials/{material_id}/thumbnail.png?size=123&tier=pixel&env_samples=4")
        assert uncached.status_code == 200 and uncached.content.startswith(b"\x89PNG")

        # Nothing left to evict: the store's writes are refused with 507 naming the cause.
        answers = []
        for seed in range(2, 40):
            fill(small_disk, f"filler-{seed + 2}")
            answer = live.client.post("/api/materials", json=noisy_material(seed))
            answers.append(answer.status_code)
            if answer.status_code == 507:
                break
        print(f"\ndisk full: writes answered {answers}; the last said {answer.json()}")
        assert answer.status_code == 507, answers
        assert answer.json() == {"error": "the server's disk is full: nothing was stored", "field": None}
        health = live.client.get("/healthz")
        assert health.status_code == 200  # still live: reads are served
        assert health.json()["status"] == "degraded", health.json()
        assert any("disk is full" in problem for problem in health.json()["problems"]), health.json()
        assert live.client.get(f"/api/materials/{material_id}").status_code == 200
        assert live.client.get(f"/api/materials/{second.json()['id']}").status_code == 200

        # Room again: the refused write goes through.
        for filler in small_disk.glob("filler-*"):
            filler.unlink()
        retried = live.client.post("/api/materials", json=noisy_material(len(answers) + 1))
        assert retried.status_code == 201, retried.text
        assert live.client.get("/healthz").json() | {"workers": None, "ingest": None} == {
            "status": "ok",
            "problems": [],
            "workers": None,
            "ingest": None,
        }
    finally:
        live.stop()
