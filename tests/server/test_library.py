"""The material library and environment previews over a real server: listing, each entry's complete
material, thumbnails and previews as PNGs (cached: ETag, 304), 404/400 naming the field, OpenAPI."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest
from live_server import LiveServer
from PIL import Image

from ndfshade_core.library import ENTRIES, EXAMPLES, LOBES, example_json
from ndfshade_core.material import load_material, parse_material
from ndfshade_core.render.environment_preview import PREVIEW_WIDTH, shrink_equirect

from .test_environments import SKY, exr

EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "examples"


def png(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def test_listing_names_every_entry_of_both_kinds(server: LiveServer) -> None:
    answer = server.client.get("/api/library")
    assert answer.status_code == 200, answer.text
    entries = answer.json()["entries"]
    assert [entry["id"] for entry in entries] == list(ENTRIES)
    assert {entry["kind"] for entry in entries} == {"example", "lobe"}
    examples = {entry["id"] for entry in entries if entry["kind"] == "example"}
    assert examples == {path.parent.name for path in EXAMPLES_DIR.glob("*/material.json")}
    assert all(entry["thumbnail_url"] == f"/api/library/{entry['id']}/thumbnail.png" for entry in entries)


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda example: example.id)
def test_an_example_entry_is_the_seed_example(server: LiveServer, example) -> None:  # noqa: ANN001
    """The served material is examples/<id>/material.json with its NDF and texture (same content id)."""
    answer = server.client.get(f"/api/library/{example.id}")
    assert answer.status_code == 200, answer.text
    served = parse_material(answer.json())
    on_disk = load_material(EXAMPLES_DIR / example.id / "material.json")
    assert served.content_id() == on_disk.content_id()
    assert json.loads((EXAMPLES_DIR / example.id / "material.json").read_text()) == example_json(example)


def test_a_lobe_entry_is_a_complete_material(server: LiveServer) -> None:
    answer = server.client.get("/api/library/polished-gold")
    assert answer.status_code == 200
    material = parse_material(answer.json())
    assert (material.name, material.kd, material.f0, material.fresnel) == (
        "polished gold",
        (0, 0, 0),
        (1.0, 0.71, 0.29),
        True,
    )
    assert {lobe.id for lobe in LOBES} >= {"rough-plastic", "polished-gold", "brushed-aluminium", "satin"}
    again = server.client.get("/api/library/polished-gold", headers={"if-none-match": answer.headers["etag"]})
    assert again.status_code == 304


def test_thumbnail_is_a_cached_png_of_the_entry(server: LiveServer) -> None:
    first = server.client.get("/api/library/rough-plastic/thumbnail.png", params={"size": 48})
    assert first.status_code == 200, first.text
    assert first.headers["content-type"] == "image/png"
    pixels = png(first.content)
    assert pixels.shape == (48, 48, 3)
    centre = pixels[16:32, 16:32].reshape(-1, 3).mean(axis=0)
    assert centre[0] > 1.5 * centre[2]  # the red plastic, not the dark backdrop
    cached = server.client.get("/api/library/rough-plastic/thumbnail.png", params={"size": 48})
    assert cached.content == first.content and cached.headers["etag"] == first.headers["etag"]
    assert (
        server.client.get(
            "/api/library/rough-plastic/thumbnail.png",
            params={"size": 48},
            headers={"if-none-match": first.headers["etag"]},
        ).status_code
        == 304
    )
    gold = server.client.get("/api/library/polished-gold/thumbnail.png", params={"size": 48})
    assert gold.status_code == 200 and gold.content != first.content


@pytest.mark.parametrize("path", ["/api/library/no-such-entry", "/api/library/no-such-entry/thumbnail.png"])
def test_unknown_entry_is_404_naming_the_field(server: LiveServer, path: str) -> None:
    answer = server.client.get(path)
    assert answer.status_code == 404
    assert answer.json() == {"error": "no such library entry", "field": "entry_id"}


def test_malformed_entry_id_and_size_are_400(server: LiveServer) -> None:
    bad_id = server.client.get("/api/library/Not_An_Id")
    assert bad_id.status_code == 400 and bad_id.json()["field"] == "entry_id"
    too_big = server.client.get("/api/library/ggx/thumbnail.png", params={"size": 100000})
    assert too_big.status_code == 400 and too_big.json()["field"] == "size"


def test_builtin_preview_is_the_tone_mapped_panorama(server: LiveServer) -> None:
    answer = server.client.get("/api/builtin-environments/sunset/preview.png")
    assert answer.status_code == 200, answer.text
    pixels = png(answer.content).astype(float)
    assert pixels.shape == (PREVIEW_WIDTH // 2, PREVIEW_WIDTH, 3)
    sky, ground = pixels[: PREVIEW_WIDTH // 8].mean(axis=(0, 1)), pixels[-PREVIEW_WIDTH // 8 :].mean(axis=(0, 1))
    assert sky[2] > sky[0] and sky.sum() > ground.sum()  # a blue zenith over a dark ground
    studio = server.client.get("/api/builtin-environments/studio/preview.png")
    assert studio.status_code == 200 and studio.content != answer.content
    assert (
        server.client.get(
            "/api/builtin-environments/sunset/preview.png", headers={"if-none-match": answer.headers["etag"]}
        ).status_code
        == 304
    )
    assert server.client.get("/api/builtin-environments/nowhere/preview.png").status_code == 400


def test_uploaded_preview_follows_the_upload(server: LiveServer) -> None:
    # dimmer than test_environments' sky (bytes of its own: that test expects its upload to be new), below the
    # tone map's shoulder
    info = server.client.post("/api/environments", files={"file": ("sky.exr", exr(SKY * 0.3))}).json()
    answer = server.client.get(f"/api/environments/{info['id']}/preview.png")
    assert answer.status_code == 200, answer.text
    pixels = png(answer.content)
    assert pixels.shape == SKY.shape  # smaller than the preview: kept at its own size
    # the tone map is monotonic: each row's red follows the sky's (a sine across, peaking a quarter of the way)
    assert np.corrcoef(pixels[8, :, 0].astype(float), SKY[8, :, 0])[0, 1] > 0.98
    missing = server.client.get(f"/api/environments/{'0' * 32}/preview.png")
    assert missing.status_code == 404 and missing.json()["field"] == "id"


def test_shrink_averages_blocks() -> None:
    radiance = np.random.default_rng(3).random((100, 300, 3)).astype(np.float32)
    small = shrink_equirect(radiance, 30)
    assert small.shape == (15, 30, 3)
    assert np.allclose(small[2, 4], radiance[13:20, 40:50].mean(axis=(0, 1)), atol=1e-6)


def test_openapi_lists_the_library_and_previews(server: LiveServer) -> None:
    paths = server.client.get("/openapi.json").json()["paths"]
    for path in (
        "/api/library",
        "/api/library/{entry_id}",
        "/api/library/{entry_id}/thumbnail.png",
        "/api/environments/{environment_id}/preview.png",
        "/api/builtin-environments/{name}/preview.png",
    ):
        assert "get" in paths[path], path
