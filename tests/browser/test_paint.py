"""Painting through real mouse events: a stroke lights the mesh exactly where the stroke's
half vectors say, and undo/redo (keyboard and buttons) restore pixels exactly."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.mesh.frame import axis_tangents, bitangents
from ndfshade_core.render.camera import pixel_rays
from ndfshade_core.scene import Camera
from ndfshade_core.shading import dot, normalize

pytestmark = pytest.mark.browser
WIDTH = HEIGHT = 96
BRUSH_RADIUS = 0.08
STROKE = [(0.30, -0.20), (0.38, -0.20)]


def predicted_h_coords(scene: dict, axis) -> tuple[np.ndarray, np.ndarray]:
    """NDF (x, y) of h at every pixel of the unit sphere (NaN off the sphere), in float64,
    in the frame of the material's tangent axis."""
    cam = scene["camera"]
    camera = Camera(tuple(cam["eye"]), tuple(cam["target"]), tuple(cam["up"]), cam["yfov_deg"])
    rays = pixel_rays(camera, WIDTH, HEIGHT)
    eye = np.asarray(cam["eye"], dtype=np.float64)
    b = dot(rays, np.broadcast_to(eye, rays.shape))
    disc = b * b - (eye @ eye - 1.0)
    hit = disc > 0
    distance = -b - np.sqrt(np.where(hit, disc, 0.0))
    p = eye + distance[..., None] * rays
    n = normalize(p)
    v = normalize(eye - p)
    l = normalize(np.broadcast_to(np.asarray(scene["lights"][0]["direction"], dtype=np.float64), n.shape))
    h = normalize(l + v)
    t = axis_tangents(n, np.asarray(axis, dtype=np.float64))
    x, y = dot(h, t), dot(h, bitangents(n, t))
    return np.where(hit, x, np.nan), np.where(hit, y, np.nan)


def distance_to_stroke(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    (x0, y0), (x1, y1) = STROKE
    dx, dy = x1 - x0, y1 - y0
    s = np.clip(((x - x0) * dx + (y - y0) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
    return np.hypot(x - (x0 + s * dx), y - (y0 + s * dy))


def paint_stroke(editor) -> None:
    """Drag the left button along STROKE on the NDF canvas, as a user would."""
    page = editor.page
    page.evaluate(
        """(r) => {
        for (const [id, value] of [["brush-size", r], ["brush-hardness", 1], ["brush-opacity", 1]]) {
            document.getElementById(id).value = String(value);
        }
    }""",
        BRUSH_RADIUS,
    )
    start = page.evaluate("([x, y]) => window.ndfshade.ndfToClient(x, y)", list(STROKE[0]))
    end = page.evaluate("([x, y]) => window.ndfshade.ndfToClient(x, y)", list(STROKE[1]))
    page.mouse.move(start["x"], start["y"])
    page.mouse.down()
    page.mouse.move(end["x"], end["y"], steps=6)
    page.mouse.up()
    editor.idle()


def test_stroke_lights_the_mesh_where_its_half_vectors_say(editor):
    # one light, so every new highlight is that light's (predicted_h_coords)
    editor.set_state(
        {"scene": {"lights": [{"type": "directional", "vector": [1, 1, 1], "color": [1, 1, 1], "intensity": 2}]}}
    )
    editor.page.click("#clear")
    editor.idle()
    assert editor.state()["normalization"]["error"], "an empty NDF is reported, not divided by"
    before = editor.render_float(WIDTH, HEIGHT, "pixel")
    paint_stroke(editor)
    state = editor.state()
    assert state["normalization"]["error"] is None and state["isotropic"] is False
    after = editor.render_float(WIDTH, HEIGHT, "pixel")
    gained = (after[..., :3] - before[..., :3]).sum(-1)
    x, y = predicted_h_coords(
        editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [WIDTH, HEIGHT]), state["params"]["tangentAxis"]
    )
    distance = distance_to_stroke(x, y)
    inside = distance < BRUSH_RADIUS * 1.15  # brush radius plus bilinear filtering of the texels
    assert inside.sum() > 20, "the stroke's h must be visible on the sphere"
    assert gained[inside].mean() > 0.05
    share_inside = gained[inside & (gained > 0)].sum() / gained[gained > 0].sum()
    assert share_inside > 0.98, f"only {share_inside:.3f} of the new highlight lies where the stroke's h falls"
    peak = np.unravel_index(np.nanargmax(gained), gained.shape)
    assert distance[peak] < BRUSH_RADIUS


def test_undo_and_redo_restore_pixels_exactly(editor):
    editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.3, my: 0.3})")
    editor.idle()
    texels_before = editor.texels()
    before = editor.render_float(WIDTH, HEIGHT, "pixel")
    paint_stroke(editor)
    texels_after = editor.texels()
    after = editor.render_float(WIDTH, HEIGHT, "pixel")
    assert not np.array_equal(texels_after, texels_before)
    assert not np.array_equal(after, before)

    editor.page.locator("#view").focus()
    editor.page.keyboard.press("Control+z")
    editor.idle()
    assert np.array_equal(editor.texels(), texels_before)
    assert np.array_equal(editor.render_float(WIDTH, HEIGHT, "pixel"), before)

    editor.page.keyboard.press("Control+Shift+z")
    editor.idle()
    assert np.array_equal(editor.texels(), texels_after)
    assert np.array_equal(editor.render_float(WIDTH, HEIGHT, "pixel"), after)

    editor.page.click("#undo")
    editor.idle()
    assert np.array_equal(editor.render_float(WIDTH, HEIGHT, "pixel"), before)
    editor.page.click("#redo")
    editor.idle()
    assert np.array_equal(editor.render_float(WIDTH, HEIGHT, "pixel"), after)


def test_mirror_symmetry_and_eraser_through_the_panel(editor):
    editor.page.click("#clear")
    editor.page.select_option("#symmetry", "mirror-x")
    paint_stroke(editor)
    texels = editor.texels().astype(np.int64)
    assert texels.max() == 65535
    np.testing.assert_array_equal(texels, texels[:, ::-1])  # mirror x: left ↔ right
    editor.page.check("#brush-erase")
    paint_stroke(editor)
    assert editor.texels().max() == 0


def test_import_png_through_the_file_picker(editor, tmp_path):
    import png

    rows = np.zeros((32, 32, 3), dtype=np.uint16)
    rows[10:14, 18:22] = [65535, 30000, 1000]
    path = tmp_path / "lobe16.png"
    with open(path, "wb") as handle:
        png.Writer(32, 32, greyscale=False, bitdepth=16).write(handle, rows.reshape(32, -1).tolist())
    editor.page.set_input_files("#import-ndf", str(path))
    editor.page.wait_for_function("() => window.ndfshade.getState().ndf.width === 32")
    editor.idle()
    np.testing.assert_array_equal(editor.texels(), rows)
    state = editor.state()
    assert state["canUndo"] and state["normalization"]["error"] is None
    assert (
        abs(
            state["normalization"]["integral"][0]
            - (16 * (2 / 32) ** 2 * (0.2126 + 0.7152 * 30000 / 65535 + 0.0722 * 1000 / 65535))
        )
        < 1e-9
    )


def test_export_png_downloads_the_exact_texels(editor):
    import io

    import png

    editor.call("() => window.ndfshade.loadPreset('velvet')")
    editor.idle()
    with editor.page.expect_download() as download:
        editor.page.click("#export-ndf")
    data = open(download.value.path(), "rb").read()
    width, height, rows, info = png.Reader(file=io.BytesIO(data)).asDirect()
    assert (info["bitdepth"], info["planes"], info["alpha"]) == (16, 3, False)
    exported = np.vstack([np.asarray(row, dtype=np.uint16) for row in rows]).reshape(height, width, 3)
    np.testing.assert_array_equal(exported, editor.texels())
