"""The editor's default tier is `auto`: the server decides the tier for the scene on screen, the
view draws in it, a scene change is decided again once (after the changes pause, not per frame),
and the trade panel marks the choice with its predicted and measured error."""

from __future__ import annotations

import time

import numpy as np
import pytest

pytestmark = pytest.mark.browser

CHANGE_EVERY_FRAME = """async (n) => {
    const hook = window.ndfshade;
    const before = hook.autoTier().requests;
    // a decision that never comes fails the test after 20 s instead of hanging it (after: 0)
    const decided = new Promise((resolve) => {
        window.addEventListener('ndfshade-auto-decided', resolve, {once: true});
        setTimeout(resolve, 20000);
    });
    const gaps = [];
    let last = performance.now();
    for (let k = 0; k < n; k++) {
        const lights = hook.getState().scene.lights;
        lights[0] = {...lights[0], vector: [1 + 0.05 * k, 1.2, 1.4]};
        hook.setState({scene: {lights}});
        await new Promise((r) => requestAnimationFrame(r));
        const now = performance.now();
        gaps.push(now - last);
        last = now;
    }
    const during = hook.autoTier().requests - before;
    await decided;
    return {during, after: hook.autoTier().requests - before, maxGap: Math.max(...gaps), frames: n,
            light: hook.getState().scene.lights[0].vector};
}"""


def auto_state(editor) -> dict:
    return editor.call("() => window.ndfshade.autoTier()")


def test_auto_is_the_default_tier_and_the_view_draws_its_choice(editor):
    state = editor.state()
    assert state["render"]["tier"] == "auto"
    assert editor.page.is_checked('input[name="tier"][value="auto"]')
    auto = auto_state(editor)
    assert auto["requests"] >= 1 and auto["choice"] is not None and not auto["pending"], auto
    chosen = auto["choice"]["tier"]
    assert auto["tier"] == chosen == state["variant"]["tier"]
    assert editor.page.text_content("#auto-choice").startswith(f"auto → {chosen}: ")
    assert f"auto → {chosen}" in editor.page.text_content("#frame-time")
    # the view's own render is the chosen tier's, and differs from another tier's
    drawn = editor.render_float(64, 64)
    np.testing.assert_array_equal(drawn, editor.render_float(64, 64, chosen))
    other = "ndf" if chosen != "ndf" else "pixel"
    assert np.abs(drawn - editor.render_float(64, 64, other)).max() > 1e-4
    # before any measurement the trade panel already names the choice and the next-better tier
    summary = editor.page.text_content("#auto-explain")
    assert summary.startswith(f"auto (40 dB budget): {chosen} · ") and (
        "next-better" in summary or chosen == "pixel"
    ), summary
    print(
        f"\ndefault editor scene: auto → {chosen}; predicted {auto['choice']['predicted_db']}, "
        f"measured {auto['choice']['measured_db']}, decided in {auto['choice']['decide_ms']} ms; "
        f"{auto['choice']['reason']}"
    )


PAUSE_MS = 3000  # longer than any frame of a loaded machine, so the changes never pause that long


def test_changes_on_every_frame_are_decided_once_after_they_pause(editor):
    editor.call("(ms) => window.ndfshade.setAutoPause(ms)", PAUSE_MS)
    result = editor.call(CHANGE_EVERY_FRAME, 8)
    assert result["maxGap"] < PAUSE_MS, (
        f"frames {result['maxGap']:.0f} ms apart exceed the pause the decision waits for"
    )
    assert result["during"] == 0, result  # not one decision per frame
    assert result["after"] == 1, result  # one, once the light stopped moving
    editor.idle()
    assert not auto_state(editor)["pending"]


def test_each_kind_of_scene_change_is_decided_again(editor):
    def decided_after(action) -> dict:
        before = auto_state(editor)["requests"]
        action()
        editor.idle()
        after = auto_state(editor)
        assert after["requests"] == before + 1 and not after["pending"], after
        return after

    decided_after(
        lambda: editor.set_state(
            {
                "scene": {
                    "lights": [{"type": "directional", "vector": [-1, 0.3, 0.2], "color": [1, 1, 1], "intensity": 3}]
                }
            }
        )
    )
    # the torus arrives late, as over a slow network: it is decided once, for the view it is framed in
    editor.page.route("**/api/builtin-meshes/torus*", lambda route: (time.sleep(0.8), route.continue_()))
    decided_after(lambda: editor.page.select_option("#mesh", "torus"))
    decided_after(lambda: editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.3, my: 0.3})"))
    # no specular term: every tier is the same image, so auto takes the cheapest, and the view follows
    no_specular = decided_after(lambda: editor.set_state({"params": {"ks": [0, 0, 0]}}))
    assert no_specular["choice"]["tier"] == "ndf" and editor.state()["variant"]["tier"] == "ndf", no_specular
    # a frame that changes nothing asks nothing
    before = auto_state(editor)["requests"]
    editor.call("() => window.ndfshade.setCanvasSize(256, 256)")
    editor.idle()
    assert auto_state(editor)["requests"] == before


def test_a_cleared_disk_is_not_sent_for_a_decision(editor):
    """An empty NDF has nothing to decide and the server would refuse it: the editor asks nothing,
    says why, and decides again once there is paint."""
    before = auto_state(editor)["requests"]
    editor.page.click("#clear")
    editor.idle()
    assert auto_state(editor)["requests"] == before
    assert "NDF is empty" in editor.page.text_content("#auto-choice")
    editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.3, my: 0.3})")
    editor.idle()
    assert auto_state(editor)["requests"] == before + 1 and auto_state(editor)["choice"] is not None
    assert editor.errors == []


def test_trade_panel_marks_autos_choice_and_forgets_measurements_of_another_scene(editor):
    editor.page.click("#measure")
    editor.page.wait_for_selector("#trade-table tbody tr.auto-choice")
    chosen = auto_state(editor)["choice"]["tier"]
    marked = editor.page.text_content("#trade-table tbody tr.auto-choice")
    assert marked.startswith(f"{chosen} ← auto")
    summary = editor.page.text_content("#auto-explain")
    assert "measured here" in summary and ("ms (" in summary or chosen == "pixel"), summary
    editor.set_state(
        {"scene": {"lights": [{"type": "directional", "vector": [0.2, 1, 1], "color": [1, 1, 1], "intensity": 2}]}}
    )
    assert editor.page.locator("#trade-table tbody tr").count() == 0
    assert "measured here" not in editor.page.text_content("#auto-explain")
