"""The editor under an environment: picked from the panel, rendered in WebGL2 with the shared GLSL
(≥ 40 dB against the server's GL tier of the same environment, tier and sample count), uploaded,
restored by a share link, and screenshots of every builtin."""

from __future__ import annotations

import io
import re

import numpy as np
import pytest
from PIL import Image

from ndfshade_core.metrics import psnr

from .pages import display, open_editor
from .screenshots import screenshot_path
from .test_parity import server_render

pytestmark = pytest.mark.browser
WIDTH, HEIGHT = 96, 80


def pick(editor, builtin: str, background: str = "environment", method: str = "sampled") -> None:
    """Choose the environment, its background and method in the panel (a background already shown
    is left); `sampled`, which these tests compare with the server's, unless `method` says otherwise."""
    editor.page.select_option("#environment", builtin)
    editor.page.select_option("#env-method", method)
    if editor.page.input_value("#environment-background") != background:
        editor.page.select_option("#environment-background", background)
    editor.idle()


@pytest.mark.parametrize("tier, samples", [("pixel", 64), ("vertex", 16), ("ndf", 64)])
def test_browser_matches_server_under_an_environment(editor, server_url, tier, samples):
    pick(editor, "sunset")
    editor.page.fill("#environment-rotation", "70")
    editor.page.dispatch_event("#environment-rotation", "input")
    editor.set_state({"render": {"envSamples": samples}, "view": {"yaw": 0.5, "pitch": 0.2}})
    state = editor.state()
    assert state["variant"]["environment"] and state["variant"]["envSamples"] == samples
    assert state["scene"]["environment"]["rotationDeg"] == 70
    scene = editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [WIDTH, HEIGHT])
    assert scene["environment"] == {
        "builtin": "sunset",
        "image": None,
        "intensity": 1,
        "rotation_deg": 70,
        "background": "environment",
    }
    material = editor.call("() => window.ndfshade.materialJson()")
    mine = editor.render_float(WIDTH, HEIGHT, tier)
    theirs = server_render(server_url, {**scene}, material, tier, {**state["render"], "vertexNdfCoords": False})
    assert 0.2 < (mine[..., 3] > 0).mean() < 0.9
    assert psnr(display(mine, scene["exposure"]), display(theirs, scene["exposure"])) >= 40.0
    without = server_render(
        server_url,
        {k: v for k, v in scene.items() if k != "environment"},
        material,
        tier,
        {**state["render"], "vertexNdfCoords": False},
    )
    assert psnr(display(without, scene["exposure"]), display(theirs, scene["exposure"])) < 30.0


def test_an_uploaded_environment_lights_the_view_and_a_share_link_restores_it(browser, server_url, tmp_path):
    sky = np.zeros((32, 64, 3), dtype=np.float32)
    sky[:16] = (0.1, 0.3, 1.0)
    sky[5, 40] = (400.0, 300.0, 200.0)
    path = tmp_path / "sky.npy"
    np.save(path, sky)
    author = open_editor(browser, server_url, canvas=(64, 64))
    try:
        author.set_state({"render": {"tier": "pixel"}})  # a fixed tier: no auto decisions under the new sky
        before = author.render_float(WIDTH, HEIGHT)
        author.page.set_input_files("#upload-environment", str(path))
        author.page.wait_for_function(
            "() => window.ndfshade.getState().scene.environment?.image?.startsWith('env:')", timeout=90_000
        )  # the first upload starts the server's ingest worker
        author.wait_prefiltered()  # the default method: its build, not the N = 16 drawn until it lands
        environment = author.state()["scene"]["environment"]
        lit = author.render_float(WIDTH, HEIGHT)
        assert not np.array_equal(before, lit)
        author.page.click("#share")
        author.page.wait_for_selector("#share-link:not([hidden])")
        link = author.page.get_attribute("#share-link", "href")
        assert author.errors == []
    finally:
        author.context.close()
    reader = open_editor(browser, link, canvas=(64, 64))
    try:
        reader.wait_prefiltered()
        assert reader.state()["scene"]["environment"] == environment and reader.state()["render"]["tier"] == "pixel"
        assert psnr(display(reader.render_float(WIDTH, HEIGHT)), display(lit)) >= 60.0
    finally:
        reader.context.close()


def test_an_environment_that_is_not_2_to_1_loads_with_its_warning_shown(editor, tmp_path):
    path = tmp_path / "photo.npy"
    np.save(path, np.full((24, 32, 3), 0.5, np.float32))
    editor.page.set_input_files("#upload-environment", str(path))
    editor.page.wait_for_selector("#error:not([hidden])", timeout=90_000)  # the ingest worker may be cold
    message = editor.page.text_content("#error-text")
    assert "photo.npy loaded, but the image is 32×24, not 2:1" in message, message
    assert editor.state()["scene"]["environment"]["image"].startswith("env:")


def test_screenshots_of_each_builtin(editor):
    # vertex, what auto picks for this scene in the studio ("The auto tier"), without a decision per
    # environment, and the editor's own method, prefiltered: what a user sees on opening it
    editor.set_state(
        {"render": {"tier": "vertex", "progressive": False}}
    )  # the look of each builtin, not its refinement
    editor.page.evaluate("() => window.ndfshade.setCanvasSize(null)")
    for name in ("studio", "overcast", "sunset"):
        pick(editor, name, method="prefiltered")
        editor.wait_prefiltered()
        shot = editor.page.screenshot(path=str(screenshot_path(f"environment-{name}.png")))
        # the view in the screenshot itself (reading the canvas back would draw a frame more)
        box = editor.page.locator("#view").bounding_box()
        view = np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"))[
            int(box["y"]) : int(box["y"] + box["height"]), int(box["x"]) : int(box["x"] + box["width"])
        ]
        assert view.max() > 150 and view.std() > 10, name  # lit and not flat
    editor.page.locator("#environment-panel").screenshot(path=str(screenshot_path("environment-panel.png")))
    assert editor.errors == []


def test_trade_panel_charts_the_sample_count_only_under_an_environment(editor):
    editor.call("() => window.ndfshade.setCanvasSize(64, 64)")
    editor.page.click("#measure")
    editor.page.wait_for_selector("#trade-table tbody tr.auto-choice")
    assert editor.page.locator("#env-trade").is_hidden()
    assert editor.page.locator("#env-trade svg").count() == 0
    pick(editor, "overcast", "blurred")
    editor.page.wait_for_function("() => window.ndfshade.getState().variant.envSamples > 0")
    editor.page.click("#measure")
    editor.page.wait_for_selector("#measure:disabled")
    editor.page.wait_for_selector("#measure:enabled", timeout=180_000)  # done, or failed (then errors say why)
    assert editor.page.locator("#error").is_hidden(), editor.page.text_content("#error-text")
    assert editor.page.locator("#env-trade svg").count() == 1
    points = editor.page.locator("#env-trade .point")
    assert [int(points.nth(k).get_attribute("data-n")) for k in range(points.count())] == [1, 4, 16, 64, 256]
    current = editor.page.get_attribute("#env-trade .point.current", "data-n")
    assert int(current) == editor.state()["variant"]["envSamples"]
    labels = editor.page.text_content("#env-trade svg")
    assert all(f"N={n}" in labels for n in (1, 4, 16, 64, 256)) and "(now)" in labels
    titles = [points.nth(k).locator("title").text_content() for k in range(points.count())]
    db = [float(re.search(r"ms, ([\d.]+) dB", t).group(1)) for t in titles]
    assert db[-1] > db[0] + 5 and all(b > a - 1 for a, b in zip(db, db[1:])), titles  # more samples, less error
    editor.page.locator("#trade-panel").scroll_into_view_if_needed()
    editor.page.locator("#trade-panel").screenshot(path=str(screenshot_path("environment-trade-chart.png")))
    assert editor.errors == []
