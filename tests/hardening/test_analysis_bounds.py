"""Fit and masking of large NDFs are bounded (issue 23, item 4): analysis runs on the NDF area-averaged
to 512², answers are cached under the material's content, and an abandoned job gives its worker back."""

from __future__ import annotations

import json
import socket
import time
import tracemalloc
from collections.abc import Iterator
from urllib.parse import urlsplit

import numpy as np
import pytest
from live_server import LiveServer, start_server

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material, parse_material
from ndfshade_core.ndf.presets import ggx


def anisotropic(size: int) -> Material:
    """An anisotropic GGX painting (tabled by azimuth, the costlier masking) at size²."""
    return parse_material(
        Material(ndf_image=encode_png16(ggx(size, 0.5, 0.12)), shadowing=True, masking="ndf").to_json(),
        max_pixels=4096 * 4096,
    )


def masking_peak(size: int) -> int:
    """tracemalloc's peak while the masking table of a decoded size² NDF is computed."""
    material = anisotropic(size)
    material.normalized_ndf()  # decoding is the material's cost, the same for every request
    tracemalloc.start()
    try:
        table = material.masking_table()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert np.array(table).shape == (91, 36)
    return peak


def test_masking_of_a_large_ndf_costs_what_512_does() -> None:
    """A 2048² NDF's G1 table is computed from 512² (before: every texel, 4×4 samples each: ≈ 16× the memory)."""
    small, large = masking_peak(512), masking_peak(2048)
    print(f"\nmasking table peak: 512² {small / 2**20:.0f} MiB, 2048² {large / 2**20:.0f} MiB")
    assert large < 1.5 * small


def test_resampled_table_is_close_to_the_full_one() -> None:
    """Area averaging keeps G1: a 1024² GGX lobe tabled at 512² matches its own full-size table."""
    from ndfshade_core.ndf.masking import g1_table_by_azimuth

    material = anisotropic(1024)
    full = g1_table_by_azimuth(material.normalized_ndf().data)
    np.testing.assert_allclose(np.array(material.masking_table()), full, rtol=0, atol=2e-3)


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    live = start_server(tmp_path_factory.mktemp("analysis") / "data", workers=1)
    live.wait_workers_ready()
    yield live
    live.stop()


def render_pool(server: LiveServer) -> dict:
    with server.new_client() as client:
        return client.get("/healthz").json()["workers"]


def settle(server: LiveServer, done, seconds: float = 90.0) -> dict:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        state = render_pool(server)
        if done(state):
            return state
        time.sleep(0.05)
    raise AssertionError(f"render pool did not settle: {state}")


@pytest.mark.parametrize("route", ["/api/masking", "/api/fit"])
def test_analysis_answers_are_cached_under_the_material(server: LiveServer, route: str) -> None:
    body = {"material": Material(ndf_image=encode_png16(ggx(64, 0.3, 0.2))).to_json()}
    with server.new_client() as client:
        first = client.post(route, json=body)
        made = render_pool(server)["completed"]
        again = client.post(route, json=body)
    assert first.status_code == again.status_code == 200, first.text
    assert again.json() == first.json()
    assert render_pool(server)["completed"] == made, "the second identical request ran the job again"


def test_an_abandoned_fit_gives_its_worker_back(server: LiveServer) -> None:
    """A fit nobody waits for stops between solver steps instead of running to its end; its worker lives on."""
    before = settle(server, lambda w: w["busy"] == 0 and w["ready"] >= 1)
    workers = server.render_worker_pids()
    body = json.dumps({"material": Material(ndf_image=encode_png16(ggx(512, 0.4, 0.1))).to_json()}).encode()
    parts = urlsplit(server.url)
    sock = socket.create_connection((parts.hostname, parts.port))
    sock.sendall(
        f"POST /api/fit HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        f"Content-Length: {len(body)}\r\n\r\n".encode()
        + body
    )
    settle(server, lambda w: w["busy"] == 1)
    sock.close()
    after = settle(server, lambda w: w["stopped"] > before["stopped"] and w["busy"] == 0 and w["ready"] >= 1)
    assert after["completed"] - before["completed"] == after["stopped"] - before["stopped"] == 1
    assert after["restarts"] == before["restarts"] and server.render_worker_pids() == workers
