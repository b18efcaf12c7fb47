"""Browser vs server: the same scene, material and tier rendered by WebGL2 in Chromium and by
the server (POST /api/render: its GL tiers and the float64 reference) agree to ≥ 40 dB PSNR on
display values."""

from __future__ import annotations

import json
import struct

import httpx
import numpy as np
import pytest

from ndfshade_core.metrics import psnr

from .pages import checker_png, display

pytestmark = pytest.mark.browser
WIDTH, HEIGHT = 96, 80
PARITY_DB = 40.0


def server_render(url: str, scene: dict, material: dict, tier: str, render: dict) -> np.ndarray:
    body = {
        "scene": scene,
        "material": material,
        "tier": tier,
        "clamp_s": render["clampS"],
        "vertex_ndf_coords": render["vertexNdfCoords"] and tier == "vertex",
    }
    response = httpx.post(url + "api/render", json=body, timeout=120)
    assert response.status_code == 200, response.text
    (length,) = struct.unpack("<I", response.content[:4])
    header = json.loads(response.content[4 : 4 + length])
    assert header["format"] == "ndfshade.image/1" and header["tier"] == tier
    pixels = np.frombuffer(response.content[4 + length :], dtype="<f4")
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
    reference = server_render(
        server_url, scene, editor.call("() => window.ndfshade.materialJson()"), "reference", editor.state()["render"]
    )
    disagree = (mine[..., 3] > 0.5) != (reference[..., 3] > 0.5)
    assert 0.3 < (mine[..., 3] > 0.5).mean() < 0.9
    assert disagree.sum() <= 0.01 * disagree.size, f"{disagree.sum()} pixels differ in coverage"


SETUPS = [
    "anisotropic preset",
    "isotropic, two lights, vertex NDF coords, clamped S",
    "torus, diffuse texture, UV tangents",
]


@pytest.mark.parametrize("setup", SETUPS)
def test_browser_matches_server_in_every_tier(editor, server_url, setup, tmp_path):
    if setup == SETUPS[2]:
        texture = tmp_path / "checker.png"
        checker_png(texture)
        editor.page.set_input_files("#diffuse-texture", str(texture))
        editor.page.select_option("#mesh", "torus")
        editor.page.select_option("#tangent-source", "uv")
        editor.set_state({"params": {"kd": [0.6, 0.6, 0.6]}, "view": {"pitch": 0.6}})
        variant = editor.state()["variant"]
        assert variant["diffuseTexture"] and variant["tangentFromUv"], variant
        assert editor.state()["meshVertexCount"] == 129 * 49  # the torus, with uv and tangent buffers
    if setup == SETUPS[1]:
        editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.25, my: 0.25})")
        editor.set_state(
            {
                "scene": {
                    "lights": [
                        {"type": "directional", "vector": [1, 1, 1], "color": [1, 0.9, 0.8], "intensity": 2},
                        {"type": "directional", "vector": [-1, 0.2, 0.5], "color": [0.3, 0.5, 1], "intensity": 1.5},
                    ]
                },
                "view": {"yaw": 0.4, "pitch": 0.3},
                "render": {"tier": "pixel", "vertexNdfCoords": True, "clampS": True},
            }
        )
        assert editor.state()["variant"]["anisotropic"] is False
    results = {}
    for tier in ("ndf", "vertex", "pixel"):
        mine, theirs, scene = browser_and_server(editor, server_url, tier)
        results[tier] = psnr(display(mine, scene["exposure"]), display(theirs, scene["exposure"]))
    reference = server_render(
        server_url, scene, editor.call("() => window.ndfshade.materialJson()"), "reference", editor.state()["render"]
    )
    results["pixel vs reference"] = psnr(
        display(editor.render_float(WIDTH, HEIGHT, "pixel"), scene["exposure"]), display(reference, scene["exposure"])
    )
    assert all(db >= PARITY_DB for db in results.values()), results


def test_trade_panel_measures_every_tier_against_the_reference(editor):
    # one key light: the default rig's rim light lights silhouette pixels at grazing angles,
    # where the 14 pixels whose coverage differs from the ray cast hold 99.9 % of the squared
    # error (38.6 dB with the rig, 45.7 dB without the rim)
    editor.set_state(
        {"scene": {"lights": [{"type": "directional", "vector": [1, 1, 1], "color": [1, 1, 1], "intensity": 2}]}}
    )
    editor.page.click("#measure")
    editor.page.wait_for_selector("#trade-table tbody tr")
    assert editor.page.locator("#trade-table tbody tr").count() == 3
    assert editor.page.is_hidden("#error")
    result = editor.call("() => window.ndfshade.measureTiers()")
    rows = {row["tier"]: row for row in result["rows"]}
    assert set(rows) == {"ndf", "vertex", "pixel"}
    assert all(0 < row["ms"] < 60000 for row in rows.values())
    assert rows["pixel"]["psnr"] >= PARITY_DB
    assert rows["ndf"]["psnr"] < rows["pixel"]["psnr"], "dropping S must cost accuracy"
    assert rows["ndf"]["meanAbs"] > rows["pixel"]["meanAbs"]
    # the server's auto tier for the same view is marked, with its prediction and this measurement
    auto = result["auto"]
    assert auto["tier"] in rows and auto["budget_db"] == 40
    assert rows[auto["tier"]]["psnr"] >= 40, (auto, rows)
    marked = editor.page.locator("#trade-table tbody tr.auto-choice")
    assert marked.count() == 1 and marked.text_content().startswith(f"{auto['tier']} ← auto")
    summary = editor.page.text_content("#auto-explain")
    assert summary.startswith(f"auto (40 dB budget): {auto['tier']} · predicted ") and "measured here" in summary
