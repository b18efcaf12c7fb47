"""The editor's `"shadowing": "ndf"`: the NDF's own masking drawn by WebGL2 as the server draws
it, written into the material JSON, and an A/B view that shows the other masking in the view only."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.metrics import psnr

from .pages import display
from .test_analysis_panel import settled
from .test_parity import server_render

pytestmark = pytest.mark.browser
WIDTH, HEIGHT = 96, 80
AGREEMENT_DB = (
    55.0  # where both cover a pixel: measured 67.7 dB with the default (anisotropic) lobe's table by azimuth;
)
# a wrong table (√G1) gave 39.8, the table by θ only 41.7
GRAZING = [
    {"type": "directional", "vector": [1, 0.15, 0.2], "color": [1, 1, 1], "intensity": 3},
    {"type": "directional", "vector": [-0.4, 0.6, 1], "color": [1, 1, 1], "intensity": 1},
]


def covered_psnr(a: np.ndarray, b: np.ndarray, exposure: float) -> float:
    """PSNR of display values where both images cover the pixel (the silhouette's rasterization differs)."""
    both = (a[..., 3] > 0) & (b[..., 3] > 0)
    return psnr(display(a[both], exposure), display(b[both], exposure))


def masking(editor) -> dict:
    return editor.call("() => window.ndfshade.masking()")


def test_ndf_masking_matches_the_server_and_the_ab_view_shows_the_v_groove(editor, server_url):
    editor.set_state({"scene": {"lights": GRAZING}, "render": {"tier": "pixel"}})
    vgroove = editor.render_float(WIDTH, HEIGHT)
    settled(editor)
    lobe_vgroove = editor.call("() => window.ndfshade.analysis().lobe.incidence")
    editor.page.select_option("#masking", "ndf")
    editor.idle()
    settled(editor)
    lobe_ndf = editor.call("() => window.ndfshade.analysis().lobe.incidence")
    assert np.abs(np.array(lobe_ndf) - np.array(lobe_vgroove)).max() > 1e-3, "the lobe plots must follow the masking"
    state = editor.state()
    assert state["params"]["shadowing"] == "ndf" and masking(editor) == {
        "shown": "ndf",
        "ready": True,
        "flipped": False,
        "error": None,
    }
    assert state["variant"]["ndfMasking"] is True
    # the default GGX lobe is anisotropic: its G1 table is by azimuth, drawn from the R32F texture
    assert state["variant"]["maskingByAzimuth"] is True
    assert editor.call("() => window.ndfshade.maskingTableShape()") == [91, 36]
    material = editor.call("() => window.ndfshade.materialJson()")
    assert material["shadowing"] == "ndf"
    scene = editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [WIDTH, HEIGHT])
    mine = editor.render_float(WIDTH, HEIGHT)
    results = {}
    for tier in ("pixel", "reference"):
        theirs = server_render(server_url, scene, material, tier, state["render"])
        results[tier] = covered_psnr(mine, theirs, scene["exposure"])
    results["vs V-groove"] = covered_psnr(mine, vgroove, scene["exposure"])
    print(f"\nbrowser with shadowing ndf against the server: {results}")
    assert results["pixel"] >= AGREEMENT_DB and results["reference"] >= AGREEMENT_DB, results
    assert results["vs V-groove"] < min(results["pixel"], results["reference"]) - 10, results
    # A/B: the view shows the V-groove, the material keeps "ndf"
    editor.page.click("#masking-ab")
    editor.idle()
    assert masking(editor)["shown"] == "vgroove" and editor.state()["variant"]["ndfMasking"] is False
    assert editor.state()["params"]["shadowing"] == "ndf"
    np.testing.assert_array_equal(editor.render_float(WIDTH, HEIGHT), vgroove)
    assert "A/B: showing V-groove" in editor.page.text_content("#masking-shown")
    editor.page.click("#masking-ab")
    editor.idle()
    np.testing.assert_array_equal(editor.render_float(WIDTH, HEIGHT), mine)
    # shadowing off and on again keeps the chosen masking
    editor.page.uncheck("#shadowing")
    assert editor.state()["params"]["shadowing"] is False
    editor.page.check("#shadowing")
    assert editor.state()["params"]["shadowing"] == "ndf"
    assert not editor.errors
