"""The editor page in real headless Chromium against a real server: it loads cleanly, draws
every tier, its term switches do what the model says, uploads work and fail readably, and it
saves a screenshot (the README's, under `make screenshots`)."""

from __future__ import annotations

import base64
import json

import numpy as np
import pytest

from .pages import CHROMIUM, LAUNCH_FLAGS, checker_png, open_editor
from .screenshots import screenshot_path

pytestmark = pytest.mark.browser
SIZE = 128
TETRAHEDRON = np.array([[0, 0, 1], [0.94, 0, -0.33], [-0.47, 0.82, -0.33], [-0.47, -0.82, -0.33]])
TETRAHEDRON_FACES = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])


def test_page_loads_without_console_errors_and_draws(browser, server_url):
    # the README's screenshot is taken at 1440×900
    editor = open_editor(
        browser, server_url, context=browser.new_context(viewport={"width": 1440, "height": 900}), canvas=None
    )
    try:
        page = editor.page
        assert page.is_hidden("#error")
        state = editor.state()
        assert state["meshVertexCount"] == 40962
        assert state["normalization"]["error"] is None
        shown = page.evaluate("() => window.ndfshade.readCanvas()")
        pixels = np.frombuffer(base64.b64decode(shown["base64"]), np.uint8).reshape(shown["height"], shown["width"], 4)
        assert pixels[..., :3].std() > 5, "the canvas is blank"
        assert "ms" in page.text_content("#frame-time")
        assert "disk integral" in page.text_content("#ndf-readout")
        assert editor.errors == []
        # the README's screenshot: the seed's star material (Fig. 5) under two lights
        editor.call("() => window.ndfshade.loadPreset('star')")
        editor.set_state(
            {
                "params": {
                    "name": "star (seed Fig. 5)",
                    "ks": [0.6, 0.6, 0.6],
                    "kd": [0.05, 0.12, 0.06],
                    "f0": [0.9, 0.9, 0.9],
                },
                "scene": {
                    "lights": [
                        {"type": "directional", "vector": [0.6, 0.8, 1], "color": [1, 0.95, 0.9], "intensity": 2.5},
                        {"type": "directional", "vector": [-1, -0.2, 0.6], "color": [0.4, 0.6, 1], "intensity": 1.2},
                    ]
                },
                "view": {"yaw": 0.3, "pitch": 0.15},
            }
        )
        # the frame time varies run to run (and is software-GL slow here): leave it out so the
        # committed image changes only when the editor does
        page.evaluate(
            "() => { const t = document.getElementById('frame-time'); "
            "t.textContent = t.textContent.replace(/ · [^·]* ms \\([^)]*\\)/, ''); }"
        )
        page.screenshot(path=str(screenshot_path("editor.png")))
        assert editor.errors == []
    finally:
        editor.context.close()


def test_each_tier_renders_and_differs(editor):
    images = {tier: editor.render_float(SIZE, SIZE, tier) for tier in ("ndf", "vertex", "pixel")}
    for tier, image in images.items():
        assert np.isfinite(image).all(), tier
        assert 0.4 < image[..., 3].mean() < 0.9, f"{tier}: sphere coverage"
        assert image[..., :3].max() > 0.05, f"{tier}: nothing lit"
        assert (image[..., :3] >= 0).all(), tier
    assert np.abs(images["ndf"] - images["pixel"]).max() > 0.01
    assert np.abs(images["vertex"] - images["pixel"]).max() > 1e-5
    # the page's own tier selector switches what the canvas shows
    editor.page.check('input[name="tier"][value="vertex"]')
    editor.idle()
    assert editor.state()["render"]["tier"] == "vertex"
    assert "vertex" in editor.page.text_content("#frame-time")


def _specular_only(editor, **params):
    editor.set_state({"params": {"ka": [0, 0, 0], "kd": [0, 0, 0], **params}})
    return editor.render_float(SIZE, SIZE, "pixel")


def test_fresnel_off_gives_a_neutral_highlight(editor):
    editor.set_state(
        {"scene": {"lights": [{"type": "directional", "vector": [1, 1, 1], "color": [1, 1, 1], "intensity": 2}]}}
    )
    editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.3, my: 0.3})")
    tinted = _specular_only(editor, f0=[1.0, 0.4, 0.1], fresnel=True)
    neutral = _specular_only(editor, f0=[1.0, 0.4, 0.1], fresnel=False)
    assert editor.state()["variant"]["fresnel"] is False
    lit = neutral[..., :3].sum(-1) > 1e-3
    assert lit.sum() > 100
    on = tinted[lit][:, :3].sum(0)
    off = neutral[lit][:, :3].sum(0)
    assert on[2] / on[0] < 0.5, f"Fresnel on should tint the highlight: {on}"
    assert np.allclose(off / off.max(), 1.0, atol=1e-4), f"Fresnel off should be neutral: {off}"


@pytest.mark.parametrize(
    "params, dark_light, reason",
    [
        ({"f0": [1, 1, 1], "ks": [1, 1, 1]}, False, "Fresnel off: f0 = 1"),
        ({"kd": [0, 0, 0], "ka": [0.02, 0.02, 0.02]}, False, "diffuse off: kd = 0"),
        ({"ks": [0, 0, 0], "ka": [0.02, 0.02, 0.02]}, False, "specular off: ks = 0"),
        ({"ka": [0, 0, 0]}, True, "light 1 dropped: colour × intensity = 0"),
    ],
)
def test_exact_eliminations_leave_the_image_bit_identical_and_say_why(editor, params, dark_light, reason):
    lights = [
        {"type": "directional", "vector": [1, 1, 1], "color": [1, 1, 1], "intensity": 2},
        {"type": "point", "vector": [-3, 1, 3], "color": [0.5, 0.5, 1], "intensity": 0 if dark_light else 1},
    ]
    if dark_light:  # first, so that keeping the first n lights instead of the lit ones shows
        lights.reverse()
    editor.set_state({"params": params, "scene": {"lights": lights}})
    assert reason in editor.state()["reasons"]
    assert reason in editor.page.text_content("#variant-explain")
    for tier in ("ndf", "vertex", "pixel"):
        eliminated = editor.render_float(SIZE, SIZE, tier)
        full = editor.render_float(SIZE, SIZE, tier, full=True)
        assert full[..., :3].max() > 0.01
        assert np.array_equal(eliminated, full), tier


def test_shadowing_off_brightens_grazing_highlights(editor):
    editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.4, my: 0.4})")

    def gain(direction):
        editor.set_state(
            {"scene": {"lights": [{"type": "directional", "vector": direction, "color": [1, 1, 1], "intensity": 2}]}}
        )
        shadowed = _specular_only(editor, shadowing=True, fresnel=False)
        unshadowed = _specular_only(editor, shadowing=False, fresnel=False)
        assert (unshadowed[..., :3] >= shadowed[..., :3] - 1e-6).all(), "G ≤ 1, so switching it off never darkens"
        return unshadowed[..., :3].sum() / shadowed[..., :3].sum()

    grazing = gain([1, 0, -0.3])  # back light: l·v < 0, highlights at grazing angles
    frontal = gain([0, 0, 1])  # light at the camera: G ≈ 1 almost everywhere
    assert grazing > 1.1, f"shadowing off should brighten grazing highlights clearly, got ×{grazing:.3f}"
    assert frontal < 1.01, f"frontal highlights barely change, got ×{frontal:.3f}"


def test_mesh_upload_through_the_page_and_a_bad_upload_is_readable(editor, tmp_path):
    good = tmp_path / "tetra.obj"
    good.write_text(
        "v 0 0 1\nv 0.94 0 -0.33\nv -0.47 0.82 -0.33\nv -0.47 -0.82 -0.33\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n"
    )
    editor.page.set_input_files("#upload-mesh", str(good))
    editor.page.wait_for_function("() => window.ndfshade.getState().scene.mesh.id !== undefined")
    editor.idle()
    state = editor.state()
    assert state["meshVertexCount"] >= 4
    assert editor.render_float(SIZE, SIZE)[..., 3].mean() > 0.05
    assert editor.page.is_hidden("#error")
    # a diffuse texture on a mesh without UVs is left off, as the server does, and said so
    checker_png(tmp_path / "checker.png")
    editor.page.set_input_files("#diffuse-texture", str(tmp_path / "checker.png"))
    editor.page.wait_for_function(
        "() => document.getElementById('status').textContent.includes('no texture coordinates')"
    )
    editor.idle()
    assert editor.state()["variant"]["diffuseTexture"] is False
    assert editor.page.is_hidden("#error")
    editor.page.click("#clear-texture")

    bad = tmp_path / "broken.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nthis is not a mesh\n")
    editor.page.set_input_files("#upload-mesh", str(bad))
    editor.page.wait_for_selector("#error:not([hidden])")
    message = editor.page.text_content("#error-text")
    assert "broken.ply" in message and len(message) > 30, message
    assert "<" not in message
    # the app still works: the previous mesh stays, other tiers render
    assert editor.state()["scene"]["mesh"]["id"] == state["scene"]["mesh"]["id"]
    editor.page.check('input[name="tier"][value="ndf"]')
    editor.idle()
    assert editor.render_float(SIZE, SIZE)[..., 3].mean() > 0.05


def test_mesh_dropped_on_the_view_is_uploaded(editor):
    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0.2\nf 1 2 3\nf 2 4 3\n"
    editor.call(
        """(text) => {
        const data = new DataTransfer();
        data.items.add(new File([text], "quad.obj", { type: "text/plain" }));
        const zone = document.getElementById("drop-zone");
        zone.dispatchEvent(new DragEvent("dragover", { dataTransfer: data, bubbles: true, cancelable: true }));
        zone.dispatchEvent(new DragEvent("drop", { dataTransfer: data, bubbles: true, cancelable: true }));
    }""",
        obj,
    )
    editor.page.wait_for_function("() => window.ndfshade.getState().scene.mesh.name === 'quad.obj'")
    editor.idle()
    assert editor.state()["meshVertexCount"] == 4
    assert editor.page.is_hidden("#error")


def test_a_gltf_uploads_with_its_bin_from_the_picker(editor, tmp_path):
    """Several files chosen at once go up as one upload: the .gltf finds the .bin beside it."""
    positions, indices = TETRAHEDRON.astype("<f4").tobytes(), TETRAHEDRON_FACES.astype("<u4").tobytes()
    blob = positions + indices
    tree = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5125, "count": 12, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteLength": len(positions)},
            {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)},
        ],
        "buffers": [{"uri": "model.bin", "byteLength": len(blob)}],
    }
    (tmp_path / "model.gltf").write_text(json.dumps(tree))
    (tmp_path / "model.bin").write_bytes(blob)
    editor.page.set_input_files("#upload-mesh", str(tmp_path / "model.gltf"))  # alone: the error says what to do
    editor.page.wait_for_selector("#error:not([hidden])")
    assert "choose or drop it together with the model" in editor.page.text_content("#error-text")
    editor.page.set_input_files("#upload-mesh", [str(tmp_path / "model.bin"), str(tmp_path / "model.gltf")])
    editor.page.wait_for_function("() => window.ndfshade.getState().scene.mesh.name === 'model.gltf'")
    editor.idle()
    assert editor.state()["meshVertexCount"] >= 4
    assert editor.page.is_hidden("#error")
    assert editor.render_float(SIZE, SIZE)[..., 3].mean() > 0.05


def test_orbit_zoom_and_reset_with_the_mouse(editor):
    box = editor.page.locator("#view").bounding_box()
    start = editor.state()["view"]
    editor.page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    editor.page.mouse.down()
    editor.page.mouse.move(box["x"] + box["width"] / 2 + 80, box["y"] + box["height"] / 2 + 30, steps=4)
    editor.page.mouse.up()
    editor.page.mouse.wheel(0, 400)
    editor.idle()
    moved = editor.state()["view"]
    assert moved["yaw"] < start["yaw"] - 0.5 and moved["pitch"] > start["pitch"] + 0.2
    assert moved["distance"] > start["distance"] * 1.2
    editor.page.click("#reset-view")
    editor.idle()
    assert editor.state()["view"] == start


def test_names_are_text_not_html(editor):
    editor.page.fill("#material-name", "<img src=x onerror=alert(1)>")
    editor.idle()
    assert editor.page.locator("img[src=x]").count() == 0
    assert editor.state()["params"]["name"] == "<img src=x onerror=alert(1)>"


def test_server_unreachable_is_said_in_words(editor):
    editor.context.route("**/api/materials", lambda route: route.abort())
    editor.page.click("#share")
    editor.page.wait_for_selector("#error:not([hidden])")
    assert "cannot be reached" in editor.page.text_content("#error-text")
    editor.page.click("#error-close")
    assert editor.page.is_hidden("#error")


def test_missing_webgl2_is_said_in_words(browser, server_url):
    no_gl = browser.browser_type.launch(
        executable_path=CHROMIUM, headless=True, args=[*LAUNCH_FLAGS, "--disable-webgl"]
    )
    try:
        page = no_gl.new_page()
        page.goto(server_url)
        page.wait_for_selector("#error:not([hidden])")
        assert "WebGL2" in page.text_content("#error-text")
    finally:
        no_gl.close()


def test_light_gizmo_aims_the_light_where_it_is_dragged(editor):
    editor.page.locator("#lights canvas").first.scroll_into_view_if_needed()
    gizmo = editor.page.locator("#lights canvas").first.bounding_box()
    centre_x, centre_y = gizmo["x"] + gizmo["width"] / 2, gizmo["y"] + gizmo["height"] / 2
    editor.page.mouse.move(centre_x, centre_y)
    editor.page.mouse.down()
    editor.page.mouse.move(gizmo["x"] + 4, centre_y, steps=3)  # towards the gizmo's left rim
    editor.page.mouse.up()
    editor.idle()
    direction = np.asarray(editor.state()["scene"]["lights"][0]["vector"])
    assert direction[0] < -0.7 and abs(direction[1]) < 0.2, direction  # camera at +z: left is world −x
    assert editor.page.input_value("#light-0-vector").startswith("-")  # the direction field follows the drag
    count = len(editor.state()["scene"]["lights"])
    editor.page.click("#add-light")
    editor.idle()
    assert len(editor.state()["scene"]["lights"]) == count + 1 and editor.state()["variant"]["lights"] == count + 1
