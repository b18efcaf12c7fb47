"""The editor's second round, through real keyboard and pointer events: undo takes back one
control at a time, a cleared disk withdraws every analysis, status lines end with their cause,
the keys work (and not while typing), brush settings survive a reload, and a tab's address
follows the draft it shows while links visited and left alone are not kept."""

from __future__ import annotations

import pytest

from .pages import VIEWPORT, open_editor

pytestmark = pytest.mark.browser


def environment(editor) -> dict | None:
    return editor.state()["scene"]["environment"]


def press(editor, key: str) -> None:
    """A key on the page itself (nothing focused), as an artist presses it over the view."""
    editor.call("() => document.activeElement?.blur()")
    editor.page.keyboard.press(key)
    editor.idle()


def test_undo_takes_back_builtin_intensity_and_rotation_in_three_steps(editor):
    # the three controls within one merge window (one task), as a quick artist changes them
    editor.call(
        """() => {
          const setRange = (id, value) => {
            const range = document.getElementById(id);
            range.value = String(value);
            range.dispatchEvent(new Event("input", { bubbles: true }));
          };
          const menu = document.getElementById("environment");
          menu.value = "overcast";
          menu.dispatchEvent(new Event("change", { bubbles: true }));
          setRange("environment-intensity", 0.6);
          setRange("environment-intensity", 0.7);  // the same drag: one step
          setRange("environment-rotation", 90);
        }"""
    )
    editor.idle()
    assert environment(editor)["rotationDeg"] == 90 and environment(editor)["intensity"] == 0.7
    press(editor, "Control+z")
    assert environment(editor)["rotationDeg"] != 90 and environment(editor)["intensity"] == 0.7
    press(editor, "Control+z")
    assert environment(editor)["builtin"] == "overcast" and environment(editor)["intensity"] != 0.7
    press(editor, "Control+z")
    assert environment(editor) is None, "the builtin was undone last, on its own"
    press(editor, "Control+Shift+z")
    assert environment(editor)["builtin"] == "overcast"


def test_a_cleared_disk_withdraws_plots_fit_and_energy_warning(editor):
    page = editor.page
    editor.set_state({"params": {"ks": [1, 1, 1], "kd": [0.2, 0.2, 0.2], "fresnel": False, "shadowing": False}})
    page.select_option("#fit-model", "ggx")
    page.wait_for_function("() => document.getElementById('fit-readout').dataset.state === 'fitted'", timeout=90000)
    warning = page.locator("#albedo-warning")
    warning.wait_for(state="visible", timeout=60000)
    assert "Energy gain" in warning.text_content()
    page.click("#clear")
    editor.idle()
    page.wait_for_function("() => document.getElementById('analysis-panel').dataset.state === 'empty'")
    assert not warning.is_visible()
    assert page.text_content("#fit-readout") == "no fit: the NDF is empty"
    assert "empty NDF" in page.text_content("#analysis-readout")
    assert editor.call("() => window.ndfshade.analysis().lobe") is None
    # painting again brings the analysis back, for the new painting
    editor.call("() => window.ndfshade.loadPreset('ggx', { ax: 0.3, ay: 0.3 })")
    editor.idle()
    page.wait_for_function("() => document.getElementById('analysis-panel').dataset.state === 'painted'", timeout=60000)
    assert page.text_content("#analysis-readout").startswith("painting v")


def test_status_lines_end_with_their_cause_and_name_files(editor):
    page = editor.page
    page.select_option("#environment", "studio")
    editor.idle()
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('environment studio')")
    page.select_option("#environment", "")
    editor.idle()
    assert page.text_content("#status") == "", "the environment's line outlived the environment"
    page.set_input_files(
        "#upload-environment",
        files=[{"name": "truncated.hdr", "mimeType": "image/vnd.radiance", "buffer": b"#?RADIANCE\n"}],
    )
    page.wait_for_selector("#error:not([hidden])")
    assert "truncated.hdr" in page.text_content("#error-text")
    assert "uploading" not in page.text_content("#status"), "the upload's line outlived the upload"


def test_keys_resize_erase_frame_and_help_but_not_while_typing(editor):
    page = editor.page
    size = lambda: float(page.input_value("#brush-size"))  # noqa: E731
    before = size()
    press(editor, "]")
    assert size() > before
    press(editor, "[")
    press(editor, "[")
    assert size() < before
    assert page.input_value("#brush-size-value") == page.input_value("#brush-size"), "the number field follows"
    press(editor, "e")
    assert page.is_checked("#brush-erase")
    press(editor, "e")
    assert not page.is_checked("#brush-erase")
    page.fill("#brush-colour", "#ff0000")
    page.dispatch_event("#brush-colour", "change")
    press(editor, "x")
    assert page.input_value("#brush-colour") == "#ffffff"
    press(editor, "x")
    assert page.input_value("#brush-colour") == "#ff0000"
    framed = editor.state()["view"]
    editor.set_state({"view": {"yaw": framed["yaw"] + 0.7, "distance": framed["distance"] * 2}})
    press(editor, "f")
    assert editor.state()["view"]["yaw"] == pytest.approx(framed["yaw"])
    assert editor.state()["view"]["distance"] == pytest.approx(framed["distance"])
    press(editor, "?")
    assert page.is_visible("#help-dialog") and "frame the whole mesh" in page.text_content("#help-keys")
    press(editor, "Escape")
    # typing in a field: the keys are the field's
    page.click("#material-name")
    page.keyboard.press("End")
    page.keyboard.type("e[x]f")
    assert not page.is_checked("#brush-erase") and not page.is_visible("#help-dialog")
    assert page.input_value("#material-name").endswith("e[x]f")
    # the brush is kept in this browser
    kept = size()
    page.reload()
    page.wait_for_function("() => !!window.ndfshade")
    editor.idle()
    assert size() == kept and page.input_value("#brush-colour") == "#ff0000"


def test_the_address_follows_the_draft_and_untouched_links_are_not_kept(browser, server_url):
    context = browser.new_context(viewport=VIEWPORT)
    try:
        mine = open_editor(browser, server_url, context=context)
        own = mine.state()["draftId"]
        link = mine.call("() => window.ndfshade.share()")
        material = link.split("/m/")[1].split("#")[0]

        tab = open_editor(browser, link, context=context)
        from_link = tab.state()["draftId"]
        assert tab.state()["openedFrom"] == material and f"/m/{material}" in tab.page.url
        tab.page.close()
        again = open_editor(browser, link, context=context)  # the same link, visited again
        assert again.state()["draftId"] == from_link, "a second visit made one more copy"

        # switching to one's own draft: the address and the header follow; a reload stays there
        mine.page.close()  # its draft's Web Lock goes with the page, a moment later
        held = "async (d) => (await navigator.locks.query()).held.some((l) => l.name === `ndfshade.draft:${d}`)"
        for _ in range(300):
            if not again.call(held, own):
                break
            again.page.wait_for_timeout(100)
        again.page.select_option("#drafts", own)
        again.page.wait_for_function("(d) => window.ndfshade.getState().draftId === d", arg=own)
        assert again.page.evaluate("() => location.pathname") == "/"
        assert again.page.is_hidden("#lineage")
        again.page.reload()
        again.page.wait_for_function("() => !!window.ndfshade")
        again.idle()
        assert again.state()["draftId"] == own
        # the link's draft, left as it was, is gone after that reload; an edited one stays
        ids = again.call("() => [...document.querySelectorAll('#drafts option')].map((o) => o.value)")
        assert from_link not in ids and own in ids
    finally:
        context.close()


def test_shift_drag_on_the_view_turns_the_environment_and_a_plain_drag_orbits(editor):
    page = editor.page
    page.select_option("#environment", "studio")
    editor.idle()
    view = editor.state()["view"]
    box = page.locator("#view").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.keyboard.down("Shift")
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 60, y, steps=6)
    page.mouse.up()
    page.keyboard.up("Shift")
    editor.idle()
    assert environment(editor)["rotationDeg"] == 30, "0.5° per pixel sideways"
    assert page.input_value("#environment-rotation") == "30"
    assert editor.state()["view"]["yaw"] == view["yaw"], "Shift + drag orbited the camera"
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 60, y, steps=6)
    page.mouse.up()
    editor.idle()
    assert editor.state()["view"]["yaw"] != view["yaw"] and environment(editor)["rotationDeg"] == 30
    press(editor, "Control+z")
    assert environment(editor)["rotationDeg"] == 0, "the turn is one undo step"


def test_the_rim_light_without_a_disk_marker_is_named_with_the_reason(editor):
    lights = editor.state()["scene"]["lights"]
    assert len(lights) >= 3 and lights[2]["vector"][2] < 0, "the default rig's L3 is a rim light from behind"
    assert editor.call("() => window.ndfshade.lightsWithoutMarker()") == ["L3"]
    editor.set_state({"scene": {"lights": lights[:2]}})
    assert editor.call("() => window.ndfshade.lightsWithoutMarker()") == []
