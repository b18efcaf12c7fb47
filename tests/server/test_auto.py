"""Against a live server: POST /api/auto (the editor's decision) and `auto` as the thumbnails' default tier."""

from __future__ import annotations

import io
import re

import numpy as np
from live_server import LiveServer
from PIL import Image

from ndfshade_core.material import parse_material
from ndfshade_core.render.auto import choose_tier
from ndfshade_core.render.thumbnails import SAMPLES_CHUNK, TIER_CHUNK
from ndfshade_core.scene import parse_scene

from .conftest import material_json

SCENE = {
    "width": 48,
    "height": 40,
    "mesh": {"builtin": "sphere", "subdivisions": 2},
    "lights": [{"type": "directional", "direction": [1, 1, 1], "intensity": 3.0}],
    "camera": {"eye": [0, 0.5, 4], "target": [0, 0, 0], "up": [0, 1, 0], "yfov_deg": 30},
}


def test_auto_decides_as_the_core_does_and_names_bad_fields(server: LiveServer) -> None:
    material = material_json("ggx", kd=(0.2, 0.1, 0.1))
    answer = server.client.post("/api/auto", json={"scene": SCENE, "material": material, "budget_db": 45})
    assert answer.status_code == 200, answer.text
    decided = answer.json()
    expected = choose_tier(parse_scene(SCENE), parse_material(material), 45.0).to_json()
    assert {k: decided[k] for k in expected} == expected
    assert decided["decide_ms"] > 0
    for body, field in (
        ({"budget_db": -1}, "budget_db"),
        ({"budget_db": "loud"}, "budget_db"),
        ({"clamp_s": "yes"}, "clamp_s"),
        ({"tier": "pixel"}, "tier"),
    ):
        refused = server.client.post("/api/auto", json={"scene": SCENE, "material": material, **body})
        assert refused.status_code == 400 and refused.json()["field"] == field, refused.text
    bad_scene = server.client.post("/api/auto", json={"scene": {**SCENE, "width": -3}, "material": material})
    assert bad_scene.status_code == 400 and bad_scene.json()["field"].startswith("scene."), bad_scene.text
    assert server.client.get("/healthz").status_code == 200


def test_a_repeated_decision_is_served_from_the_cache(server: LiveServer) -> None:
    """Every view of a material asks for the same decision; only the first runs a render job."""
    body = {"scene": SCENE, "material": material_json("ggx", kd=(0.3, 0.1, 0.1)), "budget_db": 42}
    first = server.client.post("/api/auto", json=body)
    assert first.status_code == 200, first.text
    completed = server.client.get("/healthz").json()["workers"]["completed"]
    again = [server.client.post("/api/auto", json=body) for _ in range(3)]
    assert all(answer.content == first.content for answer in again)
    assert server.client.get("/healthz").json()["workers"]["completed"] == completed
    other = server.client.post("/api/auto", json={**body, "budget_db": 43})
    assert other.status_code == 200 and other.json()["budget_db"] == 43
    assert server.client.get("/healthz").json()["workers"]["completed"] == completed + 1


def _tier_text(png: bytes) -> str | None:
    return Image.open(io.BytesIO(png)).text.get(TIER_CHUNK)


def test_thumbnails_default_to_auto_and_name_its_choice(server: LiveServer) -> None:
    material_id = server.client.post("/api/materials", json=material_json("ggx", kd=(0.1, 0.1, 0.2))).json()["id"]
    base = f"/api/materials/{material_id}/thumbnail.png?size=96"
    default = server.client.get(base)
    assert default.status_code == 200, default.text
    text = _tier_text(default.content)
    assert text is not None, "the default thumbnail does not say it was drawn by the auto tier"
    chosen = re.match(r"auto: (ndf|vertex|pixel) \(", text).group(1)
    # One cache entry for the default and tier=auto; another for the tier it resolved to.
    explicit = server.client.get(base + "&tier=auto")
    assert explicit.headers["etag"] == default.headers["etag"] and explicit.content == default.content
    samples = Image.open(io.BytesIO(default.content)).text[SAMPLES_CHUNK]  # "auto: N" or "auto: prefiltered"
    if samples == "auto: prefiltered":  # the split sum met the budget: no N, and no query fixes the method
        assert "prefiltered" in text
        resolved = server.client.get(base + f"&tier={chosen}")
        assert resolved.status_code == 200 and resolved.headers["etag"] != default.headers["etag"]
    else:
        resolved = server.client.get(base + f"&tier={chosen}&env_samples={samples.removeprefix('auto: ')}")
        assert resolved.headers["etag"] != default.headers["etag"] and _tier_text(resolved.content) is None
        np.testing.assert_array_equal(
            np.asarray(Image.open(io.BytesIO(default.content))), np.asarray(Image.open(io.BytesIO(resolved.content)))
        )
    page = server.client.get(f"/m/{material_id}").text
    assert f"/api/materials/{material_id}/thumbnail.png?size=" in page and "&amp;tier=auto" in page
