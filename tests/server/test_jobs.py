"""Long jobs (/api/jobs): a path-traced render's progress rises to done, its result comes as .npy, EXR
and PNG and equals the same render made in this process, an identical request is done at once, a
cancel stops the job between chunks (or kills a worker that does not stop) and frees the worker for
the next job, and bad fields get 4xx naming them without losing anything."""

from __future__ import annotations

import base64
import io
import os
import signal
import time
from typing import Iterator

import numpy as np
import pytest
from live_server import LiveServer, start_server
from PIL import Image

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material, parse_material
from ndfshade_core.ndf import presets
from ndfshade_core.pathtrace.render import render_pathtraced
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import parse_scene

from .conftest import material_json

CHUNK_RAYS = 2048  # ~2.6 samples per pixel of a 32² sphere per chunk: many chunks, each a few tens of ms
GRACE_S = 1.0
SCENE = {"mesh": {"builtin": "sphere", "subdivisions": 3}, "lights": [{"type": "directional", "direction": [1, 1, 1]}]}
EXR_MAGIC = b"\x76\x2f\x31\x01"


def job_request(spp: int, size: int = 32, **fields: object) -> dict:
    return {"material": material_json(kd=(0.2, 0.2, 0.2)), "scene": SCENE, "size": size, "spp": spp, **fields}


@pytest.fixture(scope="module")
def live(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    """One render worker, small chunks, a short grace period."""
    server = start_server(
        tmp_path_factory.mktemp("jobs") / "data",
        workers=1,
        jobs_in_flight=1,
        pathtraced_chunk_rays=CHUNK_RAYS,
        cancel_grace_s=GRACE_S,
        pathtraced_size=64,
        pathtraced_spp=4096,
        pathtraced_depth=8,
    )
    yield server
    server.stop()


def follow(live: LiveServer, job_id: str, until: set[str], seconds: float = 120.0) -> tuple[dict, list[dict]]:
    """Poll the job until its state is in `until`: (last status, every status seen)."""
    seen = []
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        status = live.client.get(f"/api/jobs/{job_id}").json()
        seen.append(status)
        if status["state"] in until:
            return status, seen
        time.sleep(0.03)
    raise AssertionError(f"job {job_id} stayed {seen[-1]}")


def restarts(live: LiveServer) -> int:
    return live.client.get("/healthz").json()["workers"]["restarts"]


def running_with_progress(live: LiveServer, job_id: str) -> dict:
    """Wait until the job has reported a chunk of samples."""
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline:
        status = live.client.get(f"/api/jobs/{job_id}").json()
        if status["state"] == "running" and status["progress"] > 0:
            return status
        assert status["state"] in ("queued", "running"), status
        time.sleep(0.03)
    raise AssertionError(f"job {job_id} never reported progress")


def test_progress_rises_to_done_and_the_result_is_the_render(live: LiveServer) -> None:
    started = live.client.post("/api/jobs/pathtraced", json=job_request(spp=40, max_depth=2))
    assert started.status_code == 202, started.text
    job = started.json()
    assert job["state"] in ("queued", "running") and started.headers["location"] == job["status_url"]
    done, seen = follow(live, job["id"], {"done", "failed", "cancelled"})
    assert done["state"] == "done", done
    fractions = [status["progress"] for status in seen if status["state"] == "running"]
    assert len({f for f in fractions if 0 < f < 1}) >= 2 and fractions == sorted(fractions)
    phrases = [status["phrase"] for status in seen if status["state"] == "running" and status["progress"] > 0]
    assert phrases[0].endswith("of 40 samples per pixel")
    assert any(status["eta_s"] is not None and status["eta_s"] > 0 for status in seen)

    raw = live.client.get(done["result"]["npy"])
    image = np.load(io.BytesIO(raw.content))
    assert image.shape == (32, 32, 4) and image.dtype == np.float32
    request = job_request(spp=40)
    expected = render_pathtraced(
        parse_scene({**SCENE, "width": 32, "height": 32}),
        parse_material(request["material"]),
        spp=40,
        max_depth=2,
        chunk_rays=CHUNK_RAYS,
    )
    np.testing.assert_array_equal(image, expected)  # the same seed, spp and chunks: the same image
    png = Image.open(io.BytesIO(live.client.get(done["result"]["png"]).content))
    assert png.size == (32, 32) and np.asarray(png)[16, 16].sum() > 0
    assert live.client.get(done["result"]["exr"]).content[:4] == EXR_MAGIC

    again = live.client.post("/api/jobs/pathtraced", json=job_request(spp=40, max_depth=2))
    assert again.status_code == 200 and again.json()["state"] == "done" and again.json()["id"] == job["id"]


def test_a_cancelled_job_stops_between_chunks_and_frees_its_worker(live: LiveServer) -> None:
    before = restarts(live)
    job = live.client.post("/api/jobs/pathtraced", json=job_request(spp=4096)).json()
    running_with_progress(live, job["id"])
    workers = live.render_worker_pids()
    busy = live.client.post("/api/jobs/pathtraced", json=job_request(spp=8))
    assert busy.status_code == 429 and int(busy.headers["retry-after"]) >= 1  # jobs_in_flight = 1
    solve = live.client.post("/api/jobs/infer", json=infer_request(size=16))
    assert solve.status_code == 202  # the limit is per kind: a solve is not refused behind a render
    cancelled = live.client.delete(f"/api/jobs/{job['id']}").json()
    assert cancelled["state"] == "cancelled" and cancelled["progress"] < 1
    assert live.render_worker_pids() == workers and restarts(live) == before  # it stopped by itself
    following = live.client.post("/api/jobs/pathtraced", json=job_request(spp=8)).json()
    assert follow(live, following["id"], {"done", "failed"}, seconds=30.0)[0]["state"] == "done"
    assert follow(live, solve.json()["id"], {"done", "failed"})[0]["state"] == "done"
    assert live.client.get(f"/api/jobs/{job['id']}/result.png").status_code == 404


def test_a_job_that_does_not_stop_in_its_grace_period_loses_its_worker(live: LiveServer) -> None:
    before = restarts(live)
    job = live.client.post("/api/jobs/pathtraced", json=job_request(spp=4000)).json()
    running_with_progress(live, job["id"])
    workers = live.render_worker_pids()
    for pid in workers:
        os.kill(pid, signal.SIGSTOP)  # a worker that cannot reach its next chunk boundary
    began = time.monotonic()
    cancelled = live.client.delete(f"/api/jobs/{job['id']}").json()
    assert cancelled["state"] == "cancelled" and time.monotonic() - began >= GRACE_S
    deadline = time.monotonic() + 60.0
    while restarts(live) == before and time.monotonic() < deadline:
        time.sleep(0.05)  # counted once the replacement is warm
    assert restarts(live) == before + 1
    assert not set(workers) & set(live.render_worker_pids())
    following = live.client.post("/api/jobs/pathtraced", json=job_request(spp=9)).json()
    assert follow(live, following["id"], {"done", "failed"}, seconds=60.0)[0]["state"] == "done"


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"size": 65}, "size"),
        ({"size": [32, 4]}, "size[1]"),
        ({"spp": 0}, "spp"),
        ({"spp": 5000}, "spp"),
        ({"max_depth": 9}, "max_depth"),
        ({"tone_map": "sepia"}, "tone_map"),
        ({"scene": {**SCENE, "camera": {"yfov_deg": 500}}}, "scene.camera.yfov_deg"),
        (
            {"material": material_json() | {"ndf": {**material_json()["ndf"], "image": "data:image/png;base64,AAAA"}}},
            "material.ndf.image",
        ),
        ({"colour": 1}, "colour"),
    ],
)
def test_bad_fields_get_400_naming_them_and_start_nothing(live: LiveServer, change: dict, field: str) -> None:
    answer = live.client.post("/api/jobs/pathtraced", json=job_request(spp=8) | change)
    assert answer.status_code == 400 and answer.json()["field"] == field, answer.text
    assert live.client.get("/api/jobs/" + "0" * 32).status_code == 404


def test_unknown_and_malformed_ids_are_404(live: LiveServer) -> None:
    assert live.client.get("/api/jobs/" + "a" * 32).status_code == 404
    assert live.client.get("/api/jobs/nope").status_code in (404, 400)
    assert live.client.delete("/api/jobs/" + "a" * 32).status_code == 404
    assert live.client.get("/api/jobs/" + "a" * 32 + "/result.npy").status_code == 404


def infer_request(size: int = 32) -> dict:
    """A POST /api/infer body: a 40² reference render of a GGX sphere, solved for at `size`²."""
    scene = {"mesh": {"builtin": "sphere", "subdivisions": 4}, "width": 40, "height": 40}
    truth = Material(ndf_image=encode_png16(presets.ggx(32, 0.2, 0.4)), kd=(0.1, 0.1, 0.1))
    buffer = io.BytesIO()
    np.save(buffer, render(parse_scene(scene), truth, RenderOptions(tier="reference")))
    image = "data:application/x-npy;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")
    return {"scene": scene, "material": truth.to_json(), "image": image, "size": size}


def test_an_infer_job_answers_what_post_infer_does(live: LiveServer) -> None:
    body = infer_request()
    assert live.client.post("/api/jobs/infer", json=body | {"size": 4}).json()["field"] == "size"
    started = live.client.post("/api/jobs/infer", json=body)
    assert started.status_code == 202, started.text
    done, _ = follow(live, started.json()["id"], {"done", "failed", "cancelled"})
    assert done["state"] == "done" and done["report"]["psnr_db"] > 35, done
    solved = live.client.get(done["result"]["json"]).json()
    assert solved == live.client.post("/api/infer", json=body).json()
    assert live.client.post("/api/jobs/infer", json=body).json()["state"] == "done"
