"""The BRDF analysis panel: lobe and albedo plots appear, follow paint strokes, the incoming
direction and the specular convention, and warn about energy gain; measured update delay."""

from __future__ import annotations

import pytest

from .pages import open_editor
from .test_paint import paint_stroke

pytestmark = pytest.mark.browser

LISTEN = """() => {
    window.analysisResults = [];
    if (!window.analysisListening) {
        window.analysisListening = true;
        window.addEventListener('ndfshade-analysis', (e) => window.analysisResults.push(e.detail));
    }
}"""


def plots(editor) -> dict:
    return editor.call("""() => Object.fromEntries(
        ['lobe-plot', 'albedo-plot', 'halfdiff-plot', 'lobe3d-plot'].map((id) => {
        const c = document.getElementById(id);
        const pixels = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let inked = 0;
        for (let k = 3; k < pixels.length; k += 4) inked += pixels[k] > 0;
        return [id, {url: c.toDataURL(), inked}];
    }))""")


def settled(editor) -> dict:
    """Wait until both plots show the current state (the readout names both delays)."""
    editor.page.wait_for_function(
        """() => { const d = document.getElementById('analysis-panel').dataset;
        return d.requested && d.lobe === d.requested && d.halfdiff === d.requested
            && d.albedo === d.albedoRequested; }""",
        timeout=20000,
    )
    editor.idle()
    return plots(editor)


@pytest.fixture
def panel_editor(browser, server_url):
    opened = open_editor(browser, server_url)
    yield opened
    opened.context.close()


def expect_change(editor, kind: str, action) -> dict:
    """Run `action` and wait for the worker's next `kind` result to be drawn."""
    editor.call(LISTEN)
    action()
    found = editor.page.wait_for_function(
        "(kind) => window.analysisResults.find((d) => d.kind === kind)", arg=kind, timeout=20000
    )
    return found.json_value()


def test_plots_appear_and_change_with_each_stroke(panel_editor):
    editor = panel_editor
    before = settled(editor)
    assert before["lobe-plot"]["inked"] > 200 and before["albedo-plot"]["inked"] > 200
    assert editor.state()["ndf"]["width"] == 256
    lobe = expect_change(editor, "lobe", lambda: paint_stroke(editor))
    albedo = editor.page.wait_for_function(
        "() => window.analysisResults.filter((d) => d.kind === 'albedo').at(-1)", timeout=20000
    ).json_value()
    after = settled(editor)
    assert after["lobe-plot"]["url"] != before["lobe-plot"]["url"]
    assert after["albedo-plot"]["url"] != before["albedo-plot"]["url"]
    assert (
        before["halfdiff-plot"]["inked"] >= 128 * 128
        and after["halfdiff-plot"]["url"] != before["halfdiff-plot"]["url"]
    )
    assert before["lobe3d-plot"]["inked"] > 500 and after["lobe3d-plot"]["url"] != before["lobe3d-plot"]["url"]
    half_diff = editor.page.wait_for_function(
        "() => window.analysisResults.find((d) => d.kind === 'halfdiff')", timeout=20000
    ).json_value()
    print(
        f"\nanalysis update after a stroke at 256²: lobe (slices + 3D) {lobe['latencyMs']:.1f} ms"
        + f", θh/θd image {half_diff['latencyMs']:.1f} ms, albedo {albedo['latencyMs']:.1f} ms"
    )
    assert not editor.errors


def test_dragging_on_the_lobe_plot_moves_the_incoming_direction(panel_editor):
    editor = panel_editor
    before = settled(editor)
    editor.page.locator("#lobe-plot").scroll_into_view_if_needed()
    box = editor.page.locator("#lobe-plot").bounding_box()

    def drag():
        editor.page.mouse.move(box["x"] + box["width"] * 0.15, box["y"] + box["height"] * 0.5)
        editor.page.mouse.down()
        editor.page.mouse.move(box["x"] + box["width"] * 0.1, box["y"] + box["height"] * 0.6, steps=3)
        editor.page.mouse.up()

    expect_change(editor, "lobe", drag)
    assert int(editor.page.locator("#analysis-theta").input_value()) < -30
    moved = plots(editor)
    assert moved["lobe-plot"]["url"] != before["lobe-plot"]["url"]
    assert moved["lobe3d-plot"]["url"] != before["lobe3d-plot"]["url"]
    # dragging sideways on the 3D view turns it (no new analysis needed)
    box3d = editor.page.locator("#lobe3d-plot").bounding_box()
    editor.page.mouse.move(box3d["x"] + 100, box3d["y"] + 80)
    editor.page.mouse.down()
    editor.page.mouse.move(box3d["x"] + 160, box3d["y"] + 80, steps=3)
    editor.page.mouse.up()
    assert plots(editor)["lobe3d-plot"]["url"] != moved["lobe3d-plot"]["url"]


def test_energy_gain_warning_follows_the_specular_convention(panel_editor):
    editor = panel_editor
    settled(editor)
    expect_change(
        editor,
        "albedo",
        lambda: editor.set_state(
            {"params": {"ks": [1, 1, 1], "kd": [0.2, 0.2, 0.2], "fresnel": False, "shadowing": False}}
        ),
    )
    warning = editor.page.locator("#albedo-warning")
    assert warning.is_visible() and "θv" in warning.text_content()
    expect_change(editor, "albedo", lambda: editor.page.select_option("#specular-convention", "microfacet"))
    assert editor.state()["params"]["specularConvention"] == "microfacet"
    assert editor.state()["variant"]["specularMicrofacet"] is True
    expect_change(
        editor, "albedo", lambda: editor.set_state({"params": {"kd": [0, 0, 0], "fresnel": True, "shadowing": True}})
    )
    assert not warning.is_visible()


def test_the_half_difference_image_turns_with_phi_h_only_for_an_anisotropic_ndf(panel_editor):
    import numpy as np

    editor = panel_editor
    change, shown_urls = {}, {}
    for preset, params in (("ggx", {"ax": 0.1, "ay": 0.5}), ("beckmann", {"mx": 0.3, "my": 0.3})):
        expect_change(
            editor, "lobe", lambda: editor.call("([n, p]) => window.ndfshade.loadPreset(n, p)", [preset, params])
        )
        settled(editor)
        images = []
        for phi_h in ("90", "0"):
            expect_change(editor, "halfdiff", lambda: editor.page.fill("#analysis-phih", phi_h))
            shown = settled(editor)["halfdiff-plot"]
            half_diff = editor.call("() => window.ndfshade.analysis().halfDiff")
            assert half_diff["phiH"] == int(phi_h) and half_diff["phiD"] == 90
            images.append((shown["url"], np.array(half_diff["values"], dtype=float)))
        shown_urls[preset] = (images[0][0], images[1][0])
        change[preset] = np.abs(images[0][1] - images[1][1]).max() / images[1][1].max()
    assert change["ggx"] > 0.3 and change["beckmann"] < 0.02, change
    assert shown_urls["ggx"][0] != shown_urls["ggx"][1]
