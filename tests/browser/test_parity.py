"""Browser vs server: the same scene, material and tier rendered by WebGL2 in Chromium and by
the server (POST /api/render: its GL tiers and the float64 reference) agree to ≥ 40 dB PSNR on
display values."""

from __future__ import annotations

import json
import struct

import httpx
import numpy as np
import pytest

from conftest import display
from ndfshade_core.metrics import psnr

pytestmark = pytest.mark.browser
WIDTH, HEIGHT = 96, 80
PARITY_DB = 40.0


def server_render(url: str, scene: dict, material: dict, tier: str, render: dict) -> np.ndarray:
    body = {"scene": scene, "material": material, "tier": tier,
            "clamp_s": render["clampS"], "vertex_ndf_coords": render["vertexNdfCoords"] and tier == "vertex"}
    response = httpx.post(url + "api/render", json=body, timeout=120)
    assert response.status_code == 200, response.text
    (length,) = struct.unpack("<I", response.content[:4])
    header = json.loads(response.content[4:4 + length])
    assert header["format"] == "ndfshade.image/1" and header["tier"] == tier
    pixels = np.frombuffer(response.content[4 + length:], dtype="<f4")
    return pixels.reshape(header["height"], header["width"], 4)


def browser_and_server(editor, url: str, tier: str):
    scene = editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [WIDTH, HEIGHT])
    material = editor.call("() => window.ndfshade.materialJson()")
    render = editor.state()["render"]
    return editor.render_float(WIDTH, HEIGHT, tier), server_render(url, scene, material, tier, render), scene


def test_browser_geometry_is_the_servers(editor, server_url):
    """Coverage (which pixels the mesh covers) matches the server's exact float64 ray cast."""
    mine = editor.render_float(WIDTH, HEIGHT, "pixel")
    scene = editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [WIDTH, HEIGHT])
    reference = server_render(server_url, scene, editor.call("() => window.ndfshade.materialJson()"), "reference",
                              editor.state()["render"])
    disagree = (mine[..., 3] > 0.5) != (reference[..., 3] > 0.5)
    assert 0.3 < (mine[..., 3] > 0.5).mean() < 0.9
    assert disagree.sum() <= 0.01 * disagree.size, f"{disagree.sum()} pixels differ in coverage"


@pytest.mark.parametrize("setup", ["anisotropic preset", "isotropic, two lights, vertex NDF coords"])
def test_browser_matches_server_in_every_tier(editor, server_url, setup):
    if setup != "anisotropic preset":
        editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.25, my: 0.25})")
        editor.set_state({"scene": {"lights": [
            {"type": "directional", "vector": [1, 1, 1], "color": [1, 0.9, 0.8], "intensity": 2},
            {"type": "directional", "vector": [-1, 0.2, 0.5], "color": [0.3, 0.5, 1], "intensity": 1.5}]},
            "view": {"yaw": 0.4, "pitch": 0.3}, "render": {"vertexNdfCoords": True}})
        assert editor.state()["variant"]["anisotropic"] is False
    results = {}
    for tier in ("ndf", "vertex", "pixel"):
        mine, theirs, scene = browser_and_server(editor, server_url, tier)
        results[tier] = psnr(display(mine, scene["exposure"]), display(theirs, scene["exposure"]))
    reference = server_render(server_url, scene, editor.call("() => window.ndfshade.materialJson()"), "reference",
                              editor.state()["render"])
    results["pixel vs reference"] = psnr(display(editor.render_float(WIDTH, HEIGHT, "pixel"), scene["exposure"]),
                                         display(reference, scene["exposure"]))
    assert all(db >= PARITY_DB for db in results.values()), results
