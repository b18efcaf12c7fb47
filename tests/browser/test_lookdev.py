"""The look-dev view in Chromium: the browser's tone maps are the server's (one GLSL function,
display.glsl), the canvas shows the display pass of the float render over a neutral backdrop,
and the default rig lights the mesh from every side."""

from __future__ import annotations

import base64

import numpy as np
import pytest

from ndfshade_core.render.display import TONE_MAPS
from ndfshade_core.render.gl_display import display_pixels

pytestmark = pytest.mark.browser
RAMP = np.concatenate([np.linspace(0.0, 1.0, 200), np.geomspace(1.0, 1e4, 200)[1:]]).astype(np.float32)


def canvas_pixels(editor) -> np.ndarray:
    shown = editor.page.evaluate("() => window.ndfshade.readCanvas()")
    pixels = np.frombuffer(base64.b64decode(shown["base64"]), dtype=np.uint8)
    return pixels.reshape(shown["height"], shown["width"], 4)[..., :3].astype(int)


def ramp_image() -> np.ndarray:
    """Each channel runs 0 … 1e4 in its own order, so colours of every saturation occur."""
    image = np.ones((3, len(RAMP), 4), dtype=np.float32)
    for row in range(3):
        for channel in range(3):
            image[row, :, channel] = np.roll(RAMP, 131 * ((row + channel) % 3))
    return image


def test_python_and_browser_display_agree_for_every_tone_map(editor, capsys):
    image = ramp_image()
    height, width = image.shape[:2]
    worst = {}
    for tone_map in TONE_MAPS:
        for exposure in (0.0, 1.5):
            text = editor.call(
                "([b, w, h, t, e]) => window.ndfshade.displayImage(b, w, h, t, e)",
                [base64.b64encode(image.tobytes()).decode(), width, height, tone_map, exposure],
            )
            browser = np.frombuffer(base64.b64decode(text), dtype=np.uint8).reshape(height, width, 4)[..., :3]
            server = display_pixels(image, exposure, tone_map)
            difference = np.abs(browser.astype(int) - server.astype(int))
            worst[tone_map] = max(worst.get(tone_map, 0), int(difference.max()))
            assert difference.max() <= 1, f"{tone_map} at exposure {exposure}: {difference.max()} / 255"
    with capsys.disabled():
        print("\nbrowser vs server display pass, max |difference| in 1/255:", worst)


SETTINGS = [("neutral", 0.0), ("linear", 0.0), ("aces", 1.0), ("agx", -0.5)]


def test_the_view_is_the_display_pass_of_the_float_render_over_the_backdrop(editor):
    """Each (tone map, exposure) of SETTINGS in turn on one page: the first fresh, the rest after a change."""
    for tone_map, exposure in SETTINGS:
        editor.page.select_option("#tone-map", tone_map)
        editor.set_state({"scene": {"exposure": exposure}})
        assert editor.state()["render"]["toneMap"] == tone_map
        shown = canvas_pixels(editor)
        floats = editor.render_float(shown.shape[1], shown.shape[0])
        covered = floats[..., 3] > 0
        expected = display_pixels(floats, exposure, tone_map).astype(int)
        difference = np.abs(shown - expected)[covered]
        assert np.percentile(difference, 99.9) <= 1 and difference.max() <= 3, tone_map
        # off the mesh: a neutral grey gradient, lighter at the top, whatever the scene background
        backdrop = shown[~covered]
        assert np.abs(backdrop - backdrop.mean(-1, keepdims=True)).max() <= 3, ("grey", tone_map)
        assert shown[0, 0].mean() > shown[-1, 0].mean() + 20 > 40, tone_map


def test_highlights_roll_off_instead_of_clipping(editor):
    editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.2, my: 0.2})")
    editor.set_state(
        {"scene": {"lights": [{"type": "directional", "vector": [1, 1, 1], "color": [1, 1, 1], "intensity": 8}]}}
    )
    white = {}
    for tone_map in ("linear", "neutral"):
        editor.page.select_option("#tone-map", tone_map)
        editor.idle()
        white[tone_map] = int((canvas_pixels(editor) >= 254).all(-1).sum())
    assert white["linear"] > 200, "the plain transform clips the highlight to a white sticker"
    assert white["neutral"] < white["linear"] / 10, white


def test_the_default_rig_lights_the_mesh_from_every_side(editor):
    state = editor.state()
    assert len(state["scene"]["lights"]) == 3  # key, fill, rim
    for yaw, pitch in [(0, 0), (1.6, 0), (3.14, 0), (4.7, 0.3), (3.14, -0.6), (0.8, 1.2)]:
        editor.set_state({"view": {"yaw": yaw, "pitch": pitch}})
        floats = editor.render_float(96, 96)
        covered = floats[..., 3] > 0
        lit = floats[..., :3].max(-1) > 0.003
        assert (lit & covered).sum() > 0.6 * covered.sum(), f"yaw {yaw}, pitch {pitch}: most of the mesh is dark"
