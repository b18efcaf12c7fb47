"""NdfMaterial (static/js/three/ndf-material.js) against the editor: the same mesh, camera, lights,
material and tier, in the same Chromium, rendered by three.js through the shared GLSL and by the
editor's own renderer, agree to >= 40 dB (PSNR on display values of linear radiance)."""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np
import pytest

from ndfshade_core.metrics import psnr

from .pages import display

HARNESS = Path(__file__).with_name("three")
WIDTH, HEIGHT = 96, 80
PARITY_DB = 40.0


def serve_harness(route) -> None:
    name = route.request.url.split("/three-harness/", 1)[1].split("?")[0]
    route.fulfill(
        body=(HARNESS / name).read_bytes(), content_type="text/html" if name.endswith(".html") else "text/javascript"
    )


@pytest.fixture
def harness(editor, server_url):
    page = editor.context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.on("console", lambda message: message.type == "error" and errors.append(message.text))
    page.route(server_url + "three-harness/**", serve_harness)
    page.goto(server_url + "three-harness/parity.html")
    page.wait_for_function("() => window.harnessReady === true", timeout=60000)
    yield page, errors
    page.close()


def three_answer(page, scene: dict, material: dict, options: dict) -> dict:
    answer = page.evaluate(
        "([s, m, o, w, h]) => window.threeRender(s, m, o, w, h)", [scene, material, options, WIDTH, HEIGHT]
    )
    answer["pixels"] = np.frombuffer(base64.b64decode(answer["pixels"]), dtype=np.float32).reshape(HEIGHT, WIDTH, 4)
    return answer


def three_render(page, scene: dict, material: dict, options: dict) -> tuple[np.ndarray, dict]:
    answer = three_answer(page, scene, material, options)
    return answer["pixels"], answer["variant"]


SETUPS = [
    "default material and rig",
    "isotropic, point light, clamped S, vertex NDF coords",
    "torus moved by its object transform, UV tangents, no shadowing",
    "masking from the anisotropic NDF, by azimuth, grazing lights",
]


@pytest.mark.parametrize("setup", SETUPS)
def test_three_material_matches_the_editor(editor, harness, setup) -> None:
    page, errors = harness
    if setup == SETUPS[1]:
        editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.25, my: 0.25})")
        editor.set_state(
            {
                "scene": {
                    "lights": [
                        {"type": "point", "vector": [2, 2, 3], "color": [1, 0.9, 0.8], "intensity": 2},
                        {"type": "directional", "vector": [-1, 0.2, 0.5], "color": [0.3, 0.5, 1], "intensity": 1.5},
                    ]
                },
                "view": {"yaw": 0.4, "pitch": 0.3},
                "render": {"vertexNdfCoords": True, "clampS": True},
            }
        )
    if setup == SETUPS[2]:
        editor.page.select_option("#mesh", "torus")
        editor.page.select_option("#tangent-source", "uv")
        editor.set_state({"params": {"shadowing": False}, "view": {"pitch": 0.6}})
    if setup == SETUPS[3]:
        editor.set_state(
            {
                "scene": {
                    "lights": [
                        {"type": "directional", "vector": [1, 0.15, 0.2], "color": [1, 1, 1], "intensity": 3},
                        {"type": "directional", "vector": [-0.4, 0.6, 1], "color": [1, 1, 1], "intensity": 1},
                    ]
                }
            }
        )
        editor.page.select_option("#masking", "ndf")
        editor.page.wait_for_function("() => window.ndfshade.masking().ready === true", timeout=60000)
        assert editor.call("() => window.ndfshade.maskingTableShape()") == [91, 36]
    material = editor.call("() => window.ndfshade.materialJson()")
    render = editor.state()["render"]
    scene = editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [WIDTH, HEIGHT])
    results = {}
    for tier in ("ndf", "vertex", "pixel"):
        mine = editor.render_float(WIDTH, HEIGHT, tier)
        options = {
            "tier": tier,
            "clampS": render["clampS"],
            "vertexNdfCoords": render["vertexNdfCoords"],
            "moved": setup == SETUPS[2],
        }
        theirs, variant = three_render(page, scene, material, options)
        editor_variant = editor.call("(t) => window.ndfshade.getState().variant", tier)
        assert errors == [], "\n".join(errors)
        assert (theirs[..., 3] > 0.5).mean() > 0.2, "three.js drew nothing"
        results[tier] = psnr(display(theirs, scene["exposure"]), display(mine, scene["exposure"]))
        if tier == render["tier"]:
            assert variant == editor_variant, (variant, editor_variant)
        if setup == SETUPS[3] and tier != "ndf":
            assert variant["maskingByAzimuth"] is True, variant
    print(f"\nthree.js NdfMaterial vs editor, {setup}: " + ", ".join(f"{t} {db:.1f} dB" for t, db in results.items()))
    assert errors == []
    assert all(db >= PARITY_DB for db in results.values()), results


def test_a_loaded_material_switches_to_ndf_masking_only_with_its_table(editor, harness) -> None:
    """Setting `shadowing = "ndf"` on a V-groove material throws (it has no G1 table to draw);
    `useNdfMasking()` fetches the table and then draws what the editor draws with "ndf"."""
    page, errors = harness
    editor.set_state(
        {"scene": {"lights": [{"type": "directional", "vector": [1, 0.15, 0.2], "color": [1, 1, 1], "intensity": 3}]}}
    )
    editor.page.select_option("#masking", "ndf")
    editor.page.wait_for_function("() => window.ndfshade.masking().ready === true", timeout=60000)
    material = editor.call("() => window.ndfshade.materialJson()")
    scene = editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [WIDTH, HEIGHT])
    mine = editor.render_float(WIDTH, HEIGHT, "pixel")
    answer = three_answer(page, scene, {**material, "shadowing": True}, {"tier": "pixel", "switchToNdfMasking": True})
    assert errors == [], "\n".join(errors)
    assert answer["refused"] and "useNdfMasking" in answer["refused"], answer["refused"]
    assert answer["variant"]["ndfMasking"] is True and answer["variant"]["maskingByAzimuth"] is True, answer["variant"]
    switched = psnr(display(answer["pixels"], scene["exposure"]), display(mine, scene["exposure"]))
    vgroove = psnr(
        display(three_render(page, scene, {**material, "shadowing": True}, {"tier": "pixel"})[0], scene["exposure"]),
        display(mine, scene["exposure"]),
    )
    print(f"\nthree.js switched to NDF masking vs editor: {switched:.1f} dB (left on the V-groove: {vgroove:.1f} dB)")
    assert switched >= PARITY_DB and switched > vgroove + 5.0, (switched, vgroove)
