"""The material library and the environment strip in real Chromium against a real server: a click on a
library tile starts a new draft holding exactly the entry's material (content ids compared), redraws the
view, and undo takes it back; a click on an environment preview lights the scene with it, the highlight
following the state (after undo too), uploads of this browser included. One editor page for the file."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from ndfshade_core.material import parse_material

from .pages import open_editor
from .screenshots import screenshot_path

TIMEOUT_MS = 120_000
pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def page_editor(browser, server_url):
    """One editor (lights only at first, a small canvas) for every test of this file."""
    opened = open_editor(browser, server_url, canvas=(128, 128))
    # the sampled environment at N = 1: the strip's clicks cost one software frame each, not a prefiltered build
    opened.set_state({"render": {"envMethod": "sampled", "envSamples": 1, "tier": "pixel"}})
    yield opened
    opened.context.close()


def content_id(editor) -> str:
    """The content id of the editor's material JSON, as the server's parser computes it."""
    return parse_material(editor.call("() => window.ndfshade.materialJson()")).content_id()


def view_pixels(editor) -> np.ndarray:
    """The view's displayed pixels as the page shows them (a screenshot of the canvas)."""
    return np.asarray(Image.open(io.BytesIO(editor.page.locator("#view").screenshot())).convert("RGB"), dtype=float)


def open_entry(editor, entry_id: str, name: str) -> None:
    editor.page.click(f'.library-entry[data-id="{entry_id}"]')
    editor.page.wait_for_function("(n) => window.ndfshade.getState().params.name === n", arg=name, timeout=TIMEOUT_MS)
    editor.idle()


def test_library_entry_starts_a_draft_of_the_whole_material(page_editor, server_url) -> None:
    editor, page = page_editor, page_editor.page
    fetched = (
        "() => performance.getEntriesByType('resource').map((e) => e.name).filter((n) => n.includes('/api/library'))"
    )
    # the list comes with the boot, so its tiles are in place before anyone works below them
    page.wait_for_function("() => document.querySelectorAll('.library-entry').length === 14", timeout=TIMEOUT_MS)
    listed = page.evaluate(fetched)
    assert [name.split("/api/")[1] for name in listed] == ["library"], listed  # no thumbnail: below the fold
    page.locator("#library-panel").scroll_into_view_if_needed()
    page.wait_for_selector('.library-entry[data-id="polished-gold"].loaded', timeout=TIMEOUT_MS)
    tiles = page.locator(".library-entry")
    assert tiles.count() == 14 and page.locator('.library-entry[data-kind="lobe"]').count() == 7
    before_id, before_state, before_pixels = content_id(editor), editor.state(), view_pixels(editor)
    gold = parse_material(page.request.get(server_url + "api/library/polished-gold").json())

    open_entry(editor, "polished-gold", "polished gold")
    after = editor.state()
    assert content_id(editor) == gold.content_id()  # NDF, kd, ks, f0, switches, tangents: all the entry's
    assert (after["params"]["kd"], after["params"]["f0"]) == ([0, 0, 0], [1, 0.71, 0.29])
    assert after["draftId"] != before_state["draftId"] and after["canUndo"]
    assert after["scene"] == before_state["scene"]  # the library replaces the material, not the scene
    assert after["frameCount"] > before_state["frameCount"]
    assert np.abs(view_pixels(editor) - before_pixels).mean() > 2  # the view shows the gold
    selected_draft = "() => [...document.querySelectorAll('#drafts option')].find((o) => o.selected)?.text ?? ''"
    page.wait_for_function(f"() => ({selected_draft})().startsWith('polished gold')", timeout=TIMEOUT_MS)
    page.set_viewport_size({"width": 1440, "height": 900})
    page.locator("#library-panel").scroll_into_view_if_needed()
    page.screenshot(path=str(screenshot_path("library-desktop.png")))
    page.set_viewport_size({"width": 390, "height": 844})
    page.locator("#library-panel").scroll_into_view_if_needed()
    page.screenshot(path=str(screenshot_path("library-phone.png")))
    page.set_viewport_size({"width": 1280, "height": 800})

    # an example with a diffuse texture: the whole seed example, texture included
    star = parse_material(page.request.get(server_url + "api/library/star").json())
    open_entry(editor, "star", "star")
    assert content_id(editor) == star.content_id()

    page.click("#undo")
    editor.idle()
    assert content_id(editor) == gold.content_id()
    page.click("#undo")
    editor.idle()
    assert content_id(editor) == before_id
    assert editor.state()["params"]["name"] == before_state["params"]["name"]


def tile(page, value: str):
    return page.locator(f'.environment-choice[data-value="{value}"]')


def pressed(page) -> list[str]:
    """The values of the highlighted environment tiles."""
    return page.eval_on_selector_all(
        ".environment-choice[aria-pressed=true]", "(tiles) => tiles.map((t) => t.dataset.value)"
    )


def test_environment_strip_selects_and_highlights(page_editor, tmp_path) -> None:
    editor, page = page_editor, page_editor.page
    page.locator("#environment-panel").scroll_into_view_if_needed()
    page.wait_for_selector('.environment-choice[data-value="sunset"].loaded', timeout=TIMEOUT_MS)
    assert [page.eval_on_selector_all(".environment-choice", "(ts) => ts.map((t) => t.dataset.value)")][0][:4] == [
        "",
        "studio",
        "overcast",
        "sunset",
    ]
    assert pressed(page) == [""]  # lights only: "none" is the current one

    tile(page, "sunset").click()
    editor.idle()
    assert editor.state()["scene"]["environment"]["builtin"] == "sunset"
    assert pressed(page) == ["sunset"] and page.input_value("#environment") == "sunset"
    tile(page, "overcast").click()
    editor.idle()
    assert editor.state()["scene"]["environment"]["builtin"] == "overcast" and pressed(page) == ["overcast"]
    intensity = page.locator("#environment-intensity")
    assert intensity.is_enabled() and page.locator("#environment-rotation").is_enabled()

    page.click("#undo")  # one step per click, as the menu's
    editor.idle()
    assert editor.state()["scene"]["environment"]["builtin"] == "sunset" and pressed(page) == ["sunset"]
    tile(page, "").click()
    editor.idle()
    assert editor.state()["scene"]["environment"] is None and pressed(page) == [""]

    path = tmp_path / "little-sky.npy"
    sky = np.zeros((32, 64, 3), dtype=np.float32)
    sky[:16] = (0.1, 0.3, 1.0)
    np.save(path, sky)
    page.set_input_files("#upload-environment", str(path))
    page.wait_for_function("() => window.ndfshade.getState().scene.environment?.image", timeout=TIMEOUT_MS)
    editor.idle()
    image = editor.state()["scene"]["environment"]["image"]
    uploaded = tile(page, image)
    page.wait_for_selector(f'.environment-choice[data-value="{image}"].loaded', timeout=TIMEOUT_MS)
    assert uploaded.inner_text().strip() == "little-sky.npy" and pressed(page) == [image]
    tile(page, "studio").click()
    editor.idle()
    assert pressed(page) == ["studio"]
    uploaded.click()
    editor.idle()
    assert editor.state()["scene"]["environment"]["image"] == image and pressed(page) == [image]
    page.locator("#environment-panel").screenshot(path=str(screenshot_path("environment-strip.png")))
    page.set_viewport_size({"width": 390, "height": 844})
    page.locator("#environment-strip").scroll_into_view_if_needed()
    page.screenshot(path=str(screenshot_path("environment-strip-phone.png")))
    assert not editor.errors, editor.errors
