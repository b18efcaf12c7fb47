"""POST /api/render: the float image wire format, equal to the core renderer's own output."""

from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from live_server import LiveServer

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material, parse_material
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import parse_scene

from .conftest import material_json

SCENE = {
    "width": 40,
    "height": 30,
    "mesh": {"builtin": "sphere", "subdivisions": 3},
    "lights": [{"type": "directional", "direction": [1, 1, 1], "intensity": 3.0}],
    "camera": {"eye": [0, 0.5, 4], "target": [0, 0, 0], "up": [0, 1, 0], "yfov_deg": 30},
}


def decode_image(body: bytes) -> tuple[dict, np.ndarray]:
    """Split the ndfshade.image/1 body into its header and H×W×4 float32 pixels."""
    length = int.from_bytes(body[:4], "little")
    header = json.loads(body[4 : 4 + length])
    pixels = np.frombuffer(body[4 + length :], dtype="<f4")
    return header, pixels.reshape(header["height"], header["width"], header["channels"])


def test_reference_render_matches_the_core_renderer(server: LiveServer) -> None:
    material = material_json("ggx", kd=(0.3, 0.1, 0.1))
    answer = server.client.post("/api/render", json={"scene": SCENE, "material": material, "tier": "reference"})
    assert answer.status_code == 200, answer.text
    assert answer.headers["content-type"] == "application/octet-stream"
    header, pixels = decode_image(answer.content)
    assert {k: header[k] for k in ("format", "width", "height", "channels", "dtype", "tier")} == {
        "format": "ndfshade.image/1",
        "width": 40,
        "height": 30,
        "channels": 4,
        "dtype": "float32",
        "tier": "reference",
    }
    assert header["render_ms"] > 0
    expected = render(parse_scene(SCENE), parse_material(material), RenderOptions(tier="reference"))
    np.testing.assert_array_equal(pixels, expected)
    assert header["variant"] == {"defines": [], "reasons": []}


def test_gl_render_says_which_terms_its_variant_left_out(server: LiveServer) -> None:
    material = material_json("ggx", kd=(0, 0, 0), f0=(1, 1, 1))
    answer = server.client.post("/api/render", json={"scene": SCENE, "material": material, "tier": "vertex"})
    assert answer.status_code == 200, answer.text
    header, pixels = decode_image(answer.content)
    assert header["variant"]["defines"][:2] == ["TIER_VERTEX", "NUM_LIGHTS 1"]
    assert "NO_DIFFUSE" in header["variant"]["defines"] and "FRESNEL" not in header["variant"]["defines"]
    assert {"diffuse off: kd = 0", "Fresnel off: f0 = 1"} <= set(header["variant"]["reasons"])
    assert pixels[..., :3].max() > 0
    assert 0 < pixels[..., 3].mean() < 1  # some sphere, some background


def test_env_samples_set_the_environments_sample_count(server: LiveServer) -> None:
    scene = {**SCENE, "environment": {"builtin": "sunset", "background": "colour"}}
    body = {"scene": scene, "material": material_json("ggx"), "tier": "pixel"}
    headers = []
    for count in (4, 32):
        answer = server.client.post("/api/render", json={**body, "env_samples": count})
        assert answer.status_code == 200, answer.text
        headers.append(decode_image(answer.content)[0])
    assert "ENV_SAMPLES 4" in headers[0]["variant"]["defines"] and "ENV_SAMPLES 32" in headers[1]["variant"]["defines"]


@pytest.mark.parametrize(
    "change, status, field",
    [
        ({"tier": "best"}, 400, "tier"),
        ({"tier": "pixel", "vertex_ndf_coords": True}, 400, "vertex_ndf_coords"),
        ({"clamp_s": "yes"}, 400, "clamp_s"),
        ({"env_samples": 0}, 400, "env_samples"),
        ({"env_samples": 4.5}, 400, "env_samples"),
        ({"extra": 1}, 400, "extra"),
        ({"scene": {**SCENE, "width": 2048, "height": 2048}}, 400, "scene.width"),
        ({"scene": {**SCENE, "mesh": {"path": "/etc/passwd"}}}, 400, "scene.mesh.path"),
        ({"scene": {**SCENE, "mesh": {"id": "0" * 32}}}, 404, "scene.mesh.id"),
        ({"scene": {**SCENE, "mesh": {"id": "../x"}}}, 400, "scene.mesh.id"),
        (
            {"material": {"format": "ndfshade.material/1", "ndf": {"image": "data:image/png;base64,AAAA"}}},
            400,
            "material.ndf.image",
        ),
    ],
)
def test_bad_render_requests_are_refused(server: LiveServer, change: dict, status: int, field: str) -> None:
    body = {"scene": SCENE, "material": material_json(), "tier": "reference", **change}
    answer = server.client.post("/api/render", json=body)
    assert answer.status_code == status, answer.text
    assert answer.json()["field"] == field


def test_tier_auto_renders_in_the_chosen_tier_and_says_why(server: LiveServer) -> None:
    material = material_json("beckmann", kd=(0.1, 0.1, 0.1))
    answer = server.client.post(
        "/api/render", json={"scene": SCENE, "material": material, "tier": "auto", "budget_db": 0}
    )
    assert answer.status_code == 200, answer.text
    header, pixels = decode_image(answer.content)
    assert header["tier"] == "ndf" and header["auto"]["tier"] == "ndf" and header["auto"]["budget_db"] == 0
    assert header["auto"]["reason"].startswith("ndf: predicted")
    expected = render(parse_scene(SCENE), parse_material(material), RenderOptions(tier="ndf"))
    np.testing.assert_array_equal(pixels, expected)
    for body, field in (
        ({"tier": "auto", "budget_db": -1}, "budget_db"),
        ({"tier": "pixel", "budget_db": 40}, "budget_db"),
        ({"tier": "auto", "budget_db": "loud"}, "budget_db"),
    ):
        refused = server.client.post("/api/render", json={"scene": SCENE, "material": material, **body})
        assert refused.status_code == 400 and refused.json()["field"] == field, refused.text


def test_radiance_beyond_float32_is_refused_naming_the_scenes_field(server: LiveServer) -> None:
    # each value within its own range; together (E 1e18 × intensity 1e6 × ks 1e6 × a one-texel NDF's
    # peak 65 536) beyond what float32 shading holds (render/radiance_bound.py)
    ndf = np.zeros((512, 512, 3))
    ndf[255, 256] = 1.0
    material = Material(ndf_image=encode_png16(ndf), ks=(1e6, 1e6, 1e6)).to_json()
    buffer = io.BytesIO()
    np.save(buffer, np.full((4, 8, 3), 1e18, dtype=np.float32))
    uri = "data:application/octet-stream;base64," + base64.b64encode(buffer.getvalue()).decode()
    scene = {**SCENE, "environment": {"image": uri, "intensity": 1e6}}
    answer = server.client.post("/api/render", json={"scene": scene, "material": material, "tier": "pixel"})
    assert answer.status_code == 400, answer.text
    assert answer.json()["field"] == "scene.environment.intensity" and "float32" in answer.json()["error"]
    assert server.client.get("/healthz").status_code == 200
