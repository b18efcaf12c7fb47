"""The editor as an artist uses it, through real pointer events: what is painted on the disk
shows in the same direction on the mesh; invalid fields say why next to the field; drafts
survive share links in other tabs and reloads, with undo of every edit; phone layout and
touch; tooltips and help; downloads; point lights, JPEG textures and upload options."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from .pages import VIEWPORT, open_editor
from .screenshots import screenshot_path

pytestmark = pytest.mark.browser
SIZE = 128


# ---- helpers ---------------------------------------------------------------------------


def set_brush(editor, size=0.06, hardness=1.0, opacity=1.0) -> None:
    """Type the brush settings into the number fields beside the sliders."""
    for field, value in (
        ("brush-size-value", size),
        ("brush-hardness-value", hardness),
        ("brush-opacity-value", opacity),
    ):
        editor.page.fill(f"#{field}", str(value))
        editor.page.press(f"#{field}", "Tab")


def disk_client(editor, x, y):
    """Page coordinates of disk point (x, y), with the disk scrolled into view."""
    editor.page.locator("#ndf-canvas").scroll_into_view_if_needed()
    point = editor.call("([x, y]) => window.ndfshade.ndfToClient(x, y)", [x, y])
    return point["x"], point["y"]


def dab(editor, x, y) -> None:
    page = editor.page
    page.mouse.move(*disk_client(editor, x, y))
    page.mouse.down()
    page.mouse.up()
    editor.idle()


def streak(editor, start, end, steps=12) -> None:
    page = editor.page
    page.mouse.move(*disk_client(editor, *start))
    page.mouse.down()
    page.mouse.move(*disk_client(editor, *end), steps=steps)
    page.mouse.up()
    editor.idle()


def key_light_only(editor) -> None:
    """Keep only the default rig's key light, so each dab makes one highlight to measure."""
    editor.set_state({"scene": {"lights": editor.state()["scene"]["lights"][:1]}})
    editor.idle()


def clear(editor) -> np.ndarray:
    """Clear the disk; the render then holds no specular light (the baseline)."""
    editor.page.click("#clear")
    editor.idle()
    return editor.render_float(SIZE, SIZE, "pixel")


def gain(editor, baseline) -> np.ndarray:
    after = editor.render_float(SIZE, SIZE, "pixel")
    return np.clip((after[..., :3] - baseline[..., :3]).sum(-1), 0.0, None)


def moments(weights: np.ndarray):
    """Centroid (x right, y down, in pixels) and standard deviations of a weight image."""
    ys, xs = np.mgrid[0 : weights.shape[0], 0 : weights.shape[1]]
    total = weights.sum()
    assert total > 0, "no highlight at all"
    cx, cy = (xs * weights).sum() / total, (ys * weights).sum() / total
    sx = np.sqrt((((xs - cx) ** 2) * weights).sum() / total)
    sy = np.sqrt((((ys - cy) ** 2) * weights).sum() / total)
    return cx, cy, sx, sy


# ---- point 1: what you paint is where it shows ------------------------------------------


def test_a_dab_moves_the_highlight_the_way_it_moves_on_the_disk(editor):
    assert editor.state()["params"]["tangentAxis"] == [-1, 0, 0], "new materials take the screen-aligned axis"
    key_light_only(editor)
    set_brush(editor, size=0.06)
    baseline = clear(editor)
    dab(editor, 0.0, 0.0)
    cx0, cy0, _, _ = moments(gain(editor, baseline))
    clear(editor)
    dab(editor, 0.3, 0.0)
    cxr, cyr, _, _ = moments(gain(editor, baseline))
    clear(editor)
    dab(editor, 0.0, 0.3)
    cxu, cyu, _, _ = moments(gain(editor, baseline))
    right, up = (cxr - cx0, cyr - cy0), (cxu - cx0, cyu - cy0)
    print(
        f"\n[orientation] {SIZE}² render: dab right of centre moves the highlight by (dx, dy) = "
        f"({right[0]:+.1f}, {right[1]:+.1f}) px; dab above centre by ({up[0]:+.1f}, {up[1]:+.1f}) px (y down)"
    )
    assert right[0] > 5 and abs(right[1]) < right[0] / 2, right
    assert -up[1] > 5 and abs(up[0]) < -up[1] / 2, up


def test_a_vertical_streak_gives_a_vertical_highlight(editor):
    key_light_only(editor)
    set_brush(editor, size=0.04)
    baseline = clear(editor)
    streak(editor, (0.0, -0.3), (0.0, 0.3))
    _, _, sx, sy = moments(gain(editor, baseline))
    clear(editor)
    streak(editor, (-0.3, 0.0), (0.3, 0.0))
    _, _, hx, hy = moments(gain(editor, baseline))
    print(f"\n[streak] vertical stroke: highlight height/width = {sy / sx:.2f}; horizontal stroke: {hy / hx:.2f}")
    assert sy / sx > 1.5
    assert hx / hy > 1.5


def test_mirror_x_mirrors_left_and_right_on_the_mesh(editor):
    key_light_only(editor)
    set_brush(editor, size=0.06)
    baseline = clear(editor)
    dab(editor, 0.0, 0.0)
    cx0, cy0, _, _ = moments(gain(editor, baseline))
    clear(editor)
    editor.page.select_option("#symmetry", "mirror-x")
    dab(editor, 0.35, 0.0)
    weights = gain(editor, baseline)
    left, right = weights.copy(), weights.copy()
    left[:, int(round(cx0)) :] = 0
    right[:, : int(round(cx0))] = 0
    lx, ly, _, _ = moments(left)
    rx, ry, _, _ = moments(right)
    print(
        f"\n[mirror-x] the two highlights lie at x = {lx:.1f} and {rx:.1f} px (centre dab {cx0:.1f}), "
        f"rows {ly:.1f} and {ry:.1f} (centre dab {cy0:.1f})"
    )
    assert rx - lx > 20
    assert abs(ly - ry) < (rx - lx) / 4 and abs((ly + ry) / 2 - cy0) < 6
    assert 0.3 < left.sum() / weights.sum() < 0.7


# ---- point 7: controls tell the truth -----------------------------------------------------

INVALID_FIELDS = [
    ("#light-0-intensity", "-5", "from 0 to 1000000 (it is -5)"),
    ("#ks-1", "-1", "from 0 to 1000000 (it is -1)"),
    ("#f0-0", "2", "from 0 to 1 (it is 2)"),
    ("#tangent-axis", "0, 0, 0", "must not be 0, 0, 0"),
    ("#light-0-vector", "1, 2", "three numbers"),
    ("#blur-sigma", "50", "from 0.3 to 20 (it is 50)"),
    ("#folds", "2.5", "whole number"),
    ("#preset-a", "0", "from 0.01 to 1 (it is 0)"),
    ("#brush-size-value", "9", "from 0.005 to 0.5 (it is 9)"),
    ("#exposure-value", "99", "from -6 to 6 (it is 99)"),
    ("#upload-smooth", "200", "from 0 to 180 (it is 200)"),
]


def test_each_invalid_field_is_marked_and_explained_beside_it(editor):
    before = editor.state()
    for selector, text, expected in INVALID_FIELDS:
        field = editor.page.locator(selector)
        field.fill(text)
        field.press("Tab")
        assert field.get_attribute("aria-invalid") == "true", selector
        note_id = field.get_attribute("aria-describedby")
        note = editor.page.locator(f"#{note_id}")
        assert note.is_visible(), selector
        assert expected in note.text_content(), (selector, note.text_content())
        box, note_box = field.bounding_box(), note.bounding_box()
        assert abs(note_box["y"] - (box["y"] + box["height"])) < 40, f"{selector}: the message is not next to the field"
    editor.idle()
    after = editor.state()
    assert after["scene"]["lights"] == before["scene"]["lights"], "an invalid light field was applied"
    assert after["params"] == before["params"] and after["scene"]["exposure"] == before["scene"]["exposure"]
    # a valid value clears the mark and is applied
    field = editor.page.locator("#light-0-intensity")
    field.fill("3")
    field.press("Tab")
    assert field.get_attribute("aria-invalid") is None
    assert editor.state()["scene"]["lights"][0]["intensity"] == 3


def test_menus_show_the_state_in_use(editor, tmp_path):
    editor.page.select_option("#ndf-size", "128")
    editor.idle()
    assert editor.state()["ndf"]["width"] == 128
    editor.page.click("#undo")
    editor.idle()
    assert editor.state()["ndf"]["width"] == 256 and editor.page.input_value("#ndf-size") == "256"

    mesh = tmp_path / "tetra.obj"
    mesh.write_text(
        "v 0 0 1\nv 0.94 0 -0.33\nv -0.47 0.82 -0.33\nv -0.47 -0.82 -0.33\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n"
    )
    editor.page.set_input_files("#upload-mesh", str(mesh))
    editor.page.wait_for_function("() => window.ndfshade.getState().scene.mesh.id !== undefined")
    mesh_id = editor.state()["scene"]["mesh"]["id"]
    assert editor.page.input_value("#mesh") == f"id:{mesh_id}"
    editor.page.select_option("#mesh", "torus")
    editor.idle()
    assert editor.state()["scene"]["mesh"]["builtin"] == "torus"
    editor.page.select_option("#mesh", f"id:{mesh_id}")
    editor.idle()
    assert editor.state()["scene"]["mesh"]["id"] == mesh_id and editor.state()["meshVertexCount"] == 4
    editor.page.click("#undo")
    editor.idle()
    assert editor.page.input_value("#mesh") == "torus"


def residue_png(path) -> None:
    """A 64² 16-bit PNG whose texels are all 1/65535: what painting black leaves behind."""
    import png

    rows = np.ones((64, 64 * 3), dtype=np.uint16)
    with open(path, "wb") as handle:
        png.Writer(64, 64, greyscale=False, bitdepth=16).write(handle, rows.tolist())


def test_a_residue_ndf_is_warned_about_and_an_empty_one_is_not_shared(editor, tmp_path):
    residue_png(tmp_path / "residue.png")
    editor.page.set_input_files("#import-ndf", str(tmp_path / "residue.png"))
    editor.page.wait_for_function("() => window.ndfshade.getState().ndf.width === 64")
    editor.idle()
    warning = editor.page.locator("#ndf-warning")
    assert warning.is_visible() and "too faint to see" in warning.text_content()
    editor.page.click("#share")
    editor.page.wait_for_selector("#error:not([hidden])")
    assert "practically empty" in editor.page.text_content("#error-text")
    assert editor.page.is_hidden("#share-link")

    editor.page.click("#error-close")
    editor.page.click("#clear")
    editor.idle()
    editor.page.click("#share")
    editor.page.wait_for_selector("#error:not([hidden])")
    assert "Nothing to share" in editor.page.text_content("#error-text")
    assert editor.page.is_hidden("#share-link")


# ---- point 5: work is never lost ----------------------------------------------------------


def test_a_share_link_in_another_tab_leaves_the_draft_intact(browser, server_url):
    context = browser.new_context(viewport=VIEWPORT)
    try:
        mine = open_editor(browser, server_url, context=context)
        set_brush(mine, size=0.1)
        streak(mine, (-0.2, 0.1), (0.3, 0.2))
        link = mine.call("() => window.ndfshade.share()")
        streak(mine, (0.1, -0.4), (0.2, 0.4))  # unsaved work after sharing
        mine.call("() => window.ndfshade.saveNow()")
        texels, draft = mine.texels(), mine.state()["draftId"]

        other = open_editor(browser, link, context=context)  # a second tab, same browser
        theirs = other.state()
        assert theirs["draftId"] != draft and theirs["openedFrom"] in link
        other.set_state({"params": {"ks": [0.2, 0.3, 0.4]}})
        other.call("() => window.ndfshade.saveNow()")
        assert len(other.page.locator("#drafts option").all()) == 2

        mine.page.bring_to_front()
        assert np.array_equal(mine.texels(), texels) and mine.state()["draftId"] == draft
        mine.page.reload()
        mine.page.wait_for_function("() => !!window.ndfshade")
        mine.idle()
        assert mine.state()["draftId"] == draft
        assert np.array_equal(mine.texels(), texels), "the draft at / was overwritten"
        assert mine.state()["params"]["ks"] != [0.2, 0.3, 0.4]

        # New starts another draft; the menu switches back to the first one intact
        mine.page.click("#new-draft")
        mine.page.wait_for_function("(d) => window.ndfshade.getState().draftId !== d", arg=draft)
        mine.idle()
        assert not np.array_equal(mine.texels(), texels)
        fresh_draft = mine.state()["draftId"]
        mine.page.select_option("#drafts", draft)
        mine.page.wait_for_function("(d) => window.ndfshade.getState().draftId === d", arg=draft)
        mine.idle()
        assert np.array_equal(mine.texels(), texels)
        # a draft open in another tab cannot be taken over from the menu
        mine.page.select_option("#drafts", theirs["draftId"])
        mine.page.wait_for_selector("#error:not([hidden])")
        assert "open in another tab" in mine.page.text_content("#error-text")
        assert mine.state()["draftId"] == draft and np.array_equal(mine.texels(), texels)
        # delete (after a confirmation) removes the draft and continues with another one
        mine.page.once("dialog", lambda dialog: dialog.accept())
        mine.page.click("#delete-draft")
        mine.page.wait_for_function(
            "(d) => window.ndfshade.getState().draftId && window.ndfshade.getState().draftId !== d", arg=draft
        )
        mine.idle()
        assert mine.state()["draftId"] == fresh_draft
        mine.page.wait_for_function(
            "(d) => ![...document.querySelectorAll('#drafts option')].some((o) => o.value === d)", arg=draft
        )
    finally:
        context.close()


def test_a_second_tab_at_the_front_page_never_takes_over_the_first_tabs_draft(browser, server_url):
    context = browser.new_context(viewport=VIEWPORT)
    try:
        first = open_editor(browser, server_url, context=context)
        first.call("() => window.ndfshade.saveNow()")
        first_draft = first.state()["draftId"]
        second = open_editor(browser, server_url, context=context)
        assert second.state()["draftId"] != first_draft
        first.page.close()  # its lock goes with it: a new tab now continues that draft
        third = open_editor(browser, server_url, context=context)
        assert third.state()["draftId"] == first_draft
    finally:
        context.close()


def test_the_old_single_slot_session_becomes_a_draft(browser, server_url):
    source = open_editor(browser, server_url)
    try:
        source.call("() => window.ndfshade.loadPreset('star')")
        source.page.fill("#material-name", "old session")
        source.idle()
        session = source.call("""async () => {
            const s = window.ndfshade.getState();
            return { format: "ndfshade.session/1", openedFrom: null, material: await window.ndfshade.materialJson(),
                     scene: s.scene, view: s.view, render: s.render };
        }""")
        texels = source.texels()
    finally:
        source.context.close()
    context = browser.new_context(viewport=VIEWPORT)
    try:
        context.add_init_script(f"localStorage.setItem('ndfshade.session/1', {json.dumps(json.dumps(session))})")
        editor = open_editor(browser, server_url, context=context)
        assert editor.state()["params"]["name"] == "old session" and editor.state()["draftId"]
        assert np.array_equal(editor.texels(), texels)
        assert editor.call("() => localStorage.getItem('ndfshade.session/1')") is None
    finally:
        context.close()


def test_undo_covers_scene_and_material_edits_and_survives_a_reload(editor):
    start = editor.state()
    texels = editor.texels()
    editor.page.fill("#light-0-intensity", "3.5")
    editor.page.press("#light-0-intensity", "Tab")
    editor.page.fill("#exposure-value", "1.5")
    editor.page.press("#exposure-value", "Tab")
    editor.page.uncheck("#fresnel")
    set_brush(editor, size=0.1)
    streak(editor, (-0.3, 0.3), (0.3, 0.3))
    assert not np.array_equal(editor.texels(), texels)
    editor.call("() => window.ndfshade.saveNow()")
    editor.page.reload()
    editor.page.wait_for_function("() => !!window.ndfshade")
    editor.page.evaluate("() => window.ndfshade.setCanvasSize(256, 256)")
    editor.idle()
    assert editor.state()["canUndo"]
    editor.page.click("#undo")  # the stroke
    editor.idle()
    assert np.array_equal(editor.texels(), texels)
    editor.page.click("#undo")  # fresnel
    editor.idle()
    assert editor.state()["params"]["fresnel"] is True
    editor.page.click("#undo")  # exposure
    editor.idle()
    assert editor.state()["scene"]["exposure"] == start["scene"]["exposure"]
    editor.page.click("#undo")  # light intensity
    editor.idle()
    assert editor.state()["scene"]["lights"] == start["scene"]["lights"]
    assert float(editor.page.input_value("#light-0-intensity")) == start["scene"]["lights"][0]["intensity"]
    editor.page.click("#redo")
    editor.idle()
    assert editor.state()["scene"]["lights"][0]["intensity"] == 3.5


# ---- point 6: phone, tablet, touch --------------------------------------------------------


def layout(page):
    return page.evaluate("""() => {
        const view = document.getElementById('view').getBoundingClientRect();
        const panels = document.querySelector('.panels').getBoundingClientRect();
        const disk = document.getElementById('ndf-canvas').getBoundingClientRect();
        const overflowing = [...document.querySelectorAll('button, select, input, canvas, label')]
            .filter((e) => e.offsetParent && e.getBoundingClientRect().right > innerWidth + 0.5)
            .map((e) => e.id || e.tagName);
        return {view: [view.width, view.height, view.bottom], panelsTop: panels.top, disk: disk.width,
                scrollWidth: document.documentElement.scrollWidth, innerWidth, overflowing};
    }""")


def test_phone_layout_puts_a_full_width_view_above_the_panels(browser, server_url):
    context = browser.new_context(viewport={"width": 390, "height": 844}, has_touch=True, is_mobile=True)
    try:
        phone = open_editor(browser, server_url, context=context, canvas=None)
        info = layout(phone.page)
        print(
            f"\n[phone 390×844] lit view {info['view'][0]:.0f}×{info['view'][1]:.0f} CSS px = "
            f"{info['view'][0] / info['innerWidth']:.0%} of the width; "
            f"scrollWidth {info['scrollWidth']} / innerWidth {info['innerWidth']}"
        )
        assert info["view"][0] >= 0.9 * info["innerWidth"]
        assert info["scrollWidth"] <= info["innerWidth"]
        assert info["panelsTop"] >= info["view"][2] - 1, "the panels go below the view"
        assert info["overflowing"] == []

        # the gallery, downloads and help fold behind ⋯, so the bar leaves the view most of the screen
        def header() -> float:
            return phone.page.evaluate("() => document.querySelector('header.bar').getBoundingClientRect().height")

        folded = header()  # two rows of 44 px touch targets (test_touch.py) and the status line
        assert folded <= 140 and not phone.page.is_visible("#download-png"), folded
        phone.page.click("#more-toggle")
        assert phone.page.is_visible("#download-png") and phone.page.is_visible("#help")
        assert (
            layout(phone.page)["overflowing"] == []
            and phone.page.get_attribute("#more-toggle", "aria-expanded") == "true"
        )
        print(f"[phone 390×844] header {folded:.0f} CSS px, {header():.0f} with ⋯ open")
        phone.page.click("#more-toggle")
        assert not phone.page.is_visible("#download-png")
        assert phone.errors == []
        # the README's phone screenshot (the frame time varies run to run: left out)
        phone.page.evaluate(
            "() => { const t = document.getElementById('frame-time'); "
            "t.textContent = t.textContent.replace(/ · [^·]* ms \\([^)]*\\)/, ''); }"
        )
        phone.page.screenshot(path=str(screenshot_path("editor-phone.png")))
    finally:
        context.close()


def test_tablet_and_desktop_crop_nothing_and_the_disk_is_large(browser, server_url):
    for width, height in ((1024, 768), (1440, 900)):
        context = browser.new_context(viewport={"width": width, "height": height})
        try:
            page = open_editor(browser, server_url, context=context, canvas=None)
            info = layout(page.page)
            assert info["scrollWidth"] <= info["innerWidth"] and info["overflowing"] == []
            w, h = (round(v / 4) for v in info["view"][:2])
            coverage = page.render_float(w, h)[..., 3]
            assert coverage.sum() > 0.2 * w * h
            edges = np.concatenate([coverage[0], coverage[-1], coverage[:, 0], coverage[:, -1]])
            assert edges.max() == 0, f"{width}×{height}: the mesh touches the view's edge (cropped)"
            print(
                f"\n[{width}×{height}] lit view {info['view'][0]:.0f}×{info['view'][1]:.0f}, "
                f"paint disk {info['disk']:.0f} CSS px"
            )
            if width == 1440:
                assert info["disk"] >= 360
                page.page.click("#disk-enlarge")
                big = page.page.locator("#ndf-canvas").bounding_box()["width"]
                print(f"[{width}×{height}] enlarged disk {big:.0f} CSS px")
                assert big >= 1.4 * info["disk"]
                page.idle()
                narrow = layout(page.page)["view"]
                w, h = (round(v / 4) for v in narrow[:2])
                coverage = page.render_float(w, h)[..., 3]
                edges = np.concatenate([coverage[0], coverage[-1], coverage[:, 0], coverage[:, -1]])
                assert coverage.sum() > 0.1 * w * h and edges.max() == 0, "beside the big disk the mesh is cropped"
        finally:
            context.close()


def touch(cdp, kind, points):
    cdp.send(
        "Input.dispatchTouchEvent",
        {"type": kind, "touchPoints": [{"x": x, "y": y, "id": i} for i, (x, y) in enumerate(points)]},
    )


def test_touch_paints_orbits_and_pinches(browser, server_url):
    context = browser.new_context(viewport={"width": 390, "height": 844}, has_touch=True, is_mobile=True)
    try:
        phone = open_editor(browser, server_url, context=context)
        phone.page.click("#clear")
        phone.idle()
        phone.page.locator("#ndf-canvas").scroll_into_view_if_needed()
        cdp = context.new_cdp_session(phone.page)
        start, end = disk_client(phone, -0.2, 0.1), disk_client(phone, 0.3, 0.1)
        touch(cdp, "touchStart", [start])
        for k in range(1, 7):
            touch(cdp, "touchMove", [(start[0] + (end[0] - start[0]) * k / 6, start[1])])
        touch(cdp, "touchEnd", [])
        phone.idle()
        assert phone.texels().max() > 0, "a touch stroke painted nothing"
        assert phone.state()["canUndo"]

        # two fingers on the disk zoom it; the first finger's touch is taken back, not painted
        painted = phone.texels()
        mid = disk_client(phone, -0.5, -0.5)
        touch(cdp, "touchStart", [mid])
        touch(cdp, "touchStart", [mid, (mid[0] + 30, mid[1])])
        for k in range(1, 6):
            touch(cdp, "touchMove", [(mid[0] - 8 * k, mid[1]), (mid[0] + 30 + 8 * k, mid[1])])
        touch(cdp, "touchEnd", [])
        phone.idle()
        assert np.array_equal(phone.texels(), painted), "a pinch left paint behind"
        assert float(phone.page.text_content("#disk-zoom").rstrip("×")) > 1.5
        phone.page.click("#disk-fit")

        phone.page.evaluate("() => window.scrollTo(0, 0)")
        box = phone.page.locator("#view").bounding_box()
        cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        view = phone.state()["view"]
        touch(cdp, "touchStart", [(cx, cy)])
        for k in range(1, 6):
            touch(cdp, "touchMove", [(cx + 12 * k, cy)])
        touch(cdp, "touchEnd", [])
        orbited = phone.state()["view"]
        assert orbited["yaw"] < view["yaw"] - 0.3, "a one-finger drag orbits"
        touch(cdp, "touchStart", [(cx - 20, cy), (cx + 20, cy)])
        for k in range(1, 6):
            touch(cdp, "touchMove", [(cx - 20 - 10 * k, cy), (cx + 20 + 10 * k, cy)])
        touch(cdp, "touchEnd", [])
        pinched = phone.state()["view"]
        assert pinched["distance"] < orbited["distance"] * 0.6, "spreading two fingers zooms in"
        assert abs(pinched["yaw"] - orbited["yaw"]) < 1e-9
    finally:
        context.close()


# ---- point 8: help ------------------------------------------------------------------------


def test_every_control_has_a_tooltip_and_the_help_explains_the_disk(editor):
    editor.page.click("#add-point-light")
    editor.idle()
    missing = editor.call("""() => [...document.querySelectorAll('button, select, input, canvas, textarea')]
        .filter((e) => !e.closest('dialog'))
        .filter((e) => {
            const text = e.title || e.closest('label')?.title || e.closest('fieldset')?.title || '';
            return text.trim().split(/\\s+/).length < 3;
        }).map((e) => e.id || e.outerHTML.slice(0, 80))""")
    count = editor.call("() => document.querySelectorAll('button, select, input, canvas, textarea').length")
    print(f"\n[tooltips] {count} controls, {len(missing)} without a tooltip of at least three words")
    assert missing == []
    editor.page.click("#help")
    dialog = editor.page.locator("#help-dialog")
    assert dialog.is_visible()
    text = dialog.text_content()
    for topic in ("The disk", "dab right of the centre", "Tiers", "Clamp S", "Normalization", "per channel"):
        assert topic in text, topic
    editor.page.click("#help-dialog button")
    assert not dialog.is_visible()


# ---- point 10: downloads ------------------------------------------------------------------


def test_material_json_and_view_png_download(editor, server_url):
    import httpx
    import png

    with editor.page.expect_download() as download:
        editor.page.click("#download-json")
    material = json.loads(open(download.value.path()).read())
    assert material["format"] == "ndfshade.material/1" and material["tangent"] == {"source": "axis", "axis": [-1, 0, 0]}
    assert material["ndf"]["image"].startswith("data:image/png;base64,")
    fits = {fit["model"]: fit for fit in material["derived"]["fit"]}
    assert set(fits) == {"ggx", "beckmann"} and all(fit["relative_l2"] >= 0 for fit in fits.values())
    shared = httpx.post(server_url + "api/materials", json=material, timeout=30)
    without = httpx.post(
        server_url + "api/materials", json={k: v for k, v in material.items() if k != "derived"}, timeout=30
    )
    assert shared.status_code in (200, 201) and shared.json()["id"] == without.json()["id"]

    editor.page.select_option("#png-size", "512")
    with editor.page.expect_download() as download:
        editor.page.click("#download-png")
    width, height, rows, _ = png.Reader(file=io.BytesIO(open(download.value.path(), "rb").read())).asRGBA8()
    pixels = np.vstack([np.asarray(row, dtype=np.uint8) for row in rows]).reshape(height, width, 4)
    assert (width, height) == (512, 512)  # the test canvas is square
    assert pixels[..., :3].max() > 100, "the downloaded view is not blank"
    assert download.value.suggested_filename.endswith("-512x512.png")


# ---- point 9, editor side: point lights, JPEG textures, upload options -------------------------


def test_point_lights_jpeg_textures_and_upload_options(editor, tmp_path):
    from PIL import Image

    key_light_only(editor)
    editor.page.click("#add-point-light")
    editor.idle()
    lights = editor.state()["scene"]["lights"]
    assert [light["type"] for light in lights] == ["directional", "point"]
    assert editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [8, 8])["lights"][1]["type"] == "point"
    editor.page.locator("#light-1-vector").fill("0, 0, 3")
    editor.page.locator("#light-1-vector").press("Tab")
    assert editor.state()["scene"]["lights"][1]["vector"] == [0, 0, 3]

    editor.set_state({"scene": {"mesh": {"builtin": "plane"}}})
    Image.new("RGB", (16, 16), (200, 60, 30)).save(tmp_path / "wood.jpg", quality=95)
    editor.page.set_input_files("#diffuse-texture", str(tmp_path / "wood.jpg"))
    editor.page.wait_for_function("() => window.ndfshade.getState().variant.diffuseTexture === true")
    editor.idle()
    material = editor.call("() => window.ndfshade.materialJson()")
    assert material["diffuse_texture"].startswith("data:image/jpeg;base64,")
    assert editor.page.is_hidden("#error")

    mesh = tmp_path / "tri.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n")
    editor.page.select_option("#upload-up", "z")
    editor.page.uncheck("#upload-recenter")
    editor.page.check("#upload-flip")
    editor.page.fill("#upload-smooth", "40")
    with editor.page.expect_request(lambda r: r.url.endswith("/api/meshes") and r.method == "POST") as request:
        editor.page.set_input_files("#upload-mesh", str(mesh))
    assert request.value.headers["content-type"].startswith("multipart/form-data")
    # which fields the form carries is checked in tests/js/editor-checks.test.mjs (meshUploadForm)
