"""Share links and sessions: Share stores the material and gives a /m/{id} link that opens
the same material and view in a fresh browser (same pixels); unsaved work survives a reload."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.metrics import psnr

from .pages import VIEWPORT, display, open_editor

pytestmark = pytest.mark.browser
WIDTH, HEIGHT = 96, 80
NAME = 'silk <b>&</b> "quotes"'


def distinctive_state(editor) -> None:
    editor.call("() => window.ndfshade.loadPreset('silk')")
    editor.page.fill("#material-name", NAME)
    editor.set_state(
        {
            "params": {"ks": [0.8, 0.7, 0.6], "f0": [0.9, 0.6, 0.3], "kd": [0.1, 0.05, 0.02]},
            "scene": {
                "lights": [
                    {"type": "directional", "vector": [0.5, 1, 1], "color": [1, 0.9, 0.8], "intensity": 3},
                    {"type": "directional", "vector": [-1, -0.3, 0.6], "color": [0.2, 0.4, 1], "intensity": 1},
                ],
                "exposure": 0.5,
            },
            "view": {"yaw": 0.6, "pitch": -0.25},
            "render": {"tier": "vertex"},
        }
    )


def test_share_link_opens_the_same_material_and_view(browser, server_url):
    author = open_editor(browser, server_url)
    try:
        distinctive_state(author)
        author.page.click("#share")
        author.page.wait_for_selector("#share-link:not([hidden])")
        link = author.page.get_attribute("#share-link", "href")
        assert "/m/" in link and "#view=" in link
        mine = author.render_float(WIDTH, HEIGHT)
        exposure = author.state()["scene"]["exposure"]
        original = author.state()
    finally:
        author.context.close()

    reader = open_editor(browser, link)
    try:
        state = reader.state()
        assert state["params"] == original["params"]
        assert state["render"]["tier"] == "vertex" and state["scene"]["lights"] == original["scene"]["lights"]
        assert reader.page.input_value("#material-name") == NAME
        assert NAME in reader.page.title()  # the name as text, not HTML
        theirs = reader.render_float(WIDTH, HEIGHT)
        assert psnr(display(theirs, exposure), display(mine, exposure)) >= 50.0
        assert reader.errors == []
        # edits made after opening the link survive reloading the link
        reader.set_state({"params": {"ks": [0.1, 0.2, 0.3]}})
        reader.call("() => window.ndfshade.saveNow()")  # resolves once the draft is stored
        reader.page.reload()
        reader.page.wait_for_function("() => !!window.ndfshade")
        reader.idle()
        assert reader.state()["params"]["ks"] == [0.1, 0.2, 0.3]
    finally:
        reader.context.close()


def test_unsaved_work_survives_a_reload(browser, server_url):
    context = browser.new_context(viewport=VIEWPORT)
    try:
        editor = open_editor(browser, server_url, context=context)
        distinctive_state(editor)
        texels = editor.texels()
        before = editor.render_float(WIDTH, HEIGHT)
        editor.call("() => window.ndfshade.saveNow()")  # resolves once the draft is stored
        editor.page.reload()
        editor.page.wait_for_function("() => !!window.ndfshade")
        editor.page.evaluate("() => window.ndfshade.setCanvasSize(256, 256)")
        editor.idle()
        assert np.array_equal(editor.texels(), texels)
        assert editor.state()["params"]["name"] == NAME
        assert np.array_equal(editor.render_float(WIDTH, HEIGHT), before)
    finally:
        context.close()
