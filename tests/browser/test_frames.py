"""Frames never block input (issue 21): no read-back on the frame path, pointer moves between
two frames become one draw while every coalesced point is still painted, a busy indicator on
slow frames and server jobs, and a layout that does not move when status or error text does.

Run at the issue's size (1440×900, the view's canvas sized by the page) where a frame is slow
in software WebGL, so moves really do arrive faster than frames."""

from __future__ import annotations

import asyncio
import base64

import numpy as np
import pytest

from .free_mouse import drag, run_page
from .pages import open_editor

pytestmark = pytest.mark.browser
DESKTOP = {"width": 1440, "height": 900}
# Count every readPixels the page makes (the frame path must make none).
COUNT_READ_PIXELS = """(() => {
    const original = WebGL2RenderingContext.prototype.readPixels;
    window.__readPixels = 0;
    WebGL2RenderingContext.prototype.readPixels = function (...args) {
        window.__readPixels += 1;
        return original.apply(this, args);
    };
})();"""
# A zigzag across the disk: a stroke that lost its in-between points would paint another shape.
ZIGZAG = [(-0.6 + 1.2 * k / 29, 0.15 if k % 2 else -0.15) for k in range(30)]


def frames(editor) -> int:
    return editor.call("() => window.ndfshade.frameCount()")


def read_pixels(editor) -> int:
    return editor.call("() => window.__readPixels")


def test_ordinary_frames_read_nothing_back(browser, server_url, capsys):
    context = browser.new_context(viewport=DESKTOP)
    context.add_init_script(COUNT_READ_PIXELS)
    try:
        editor = open_editor(browser, server_url, context=context)
        box = editor.page.locator("#view").bounding_box()
        cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        disk = [editor.call("([x, y]) => window.ndfshade.ndfToClient(x, y)", [0.1 * k - 0.2, 0.3]) for k in range(5)]
        first_frame, first_read = frames(editor), read_pixels(editor)
        for k in range(4):  # orbit drags, strokes on the disk and exposure edits, each drawn
            editor.page.mouse.move(cx, cy)
            editor.page.mouse.down()
            editor.page.mouse.move(cx + 20, cy + 5 * k, steps=2)
            editor.page.mouse.up()
            editor.idle()
            editor.page.mouse.move(disk[0]["x"], disk[0]["y"] + 10 * k)
            editor.page.mouse.down()
            for point in disk[1:]:
                editor.page.mouse.move(point["x"], point["y"] + 10 * k)
            editor.page.mouse.up()
            editor.idle()
            editor.page.fill("#exposure-value", str(0.5 + 0.25 * k))
            editor.idle()
        drawn, read = frames(editor) - first_frame, read_pixels(editor) - first_read
        with capsys.disabled():
            print(f"\n[frames] {drawn} frames drawn, {read} readPixels calls ({read / max(drawn, 1):.2f} per frame)")
        assert drawn >= 12
        assert read == 0, f"{read} readPixels calls over {drawn} ordinary frames"
        assert "ms" in editor.page.text_content("#frame-time"), "the overlay still reports a frame time"
    finally:
        context.close()


def stroke(editor, points) -> None:
    """Drag the left button through `points` (disk coordinates) on the paint disk, each move drawn before the next."""
    page = editor.page
    clients = [editor.call("([x, y]) => window.ndfshade.ndfToClient(x, y)", list(p)) for p in points]
    page.mouse.move(clients[0]["x"], clients[0]["y"])
    page.mouse.down()
    for client in clients[1:]:
        page.mouse.move(client["x"], client["y"])
        editor.idle()
    page.mouse.up()
    editor.idle()


SET_BRUSH = """() => {
    for (const [id, value] of [["brush-size", 0.04], ["brush-hardness", 0.7], ["brush-opacity", 0.8]]) {
        document.getElementById(id).value = String(value);
    }
}"""
MOUSE_INTERVAL_S = 0.008  # a 125 Hz mouse
SLOW_HAND_INTERVAL_S = 0.06


def latencies(trace) -> list[int]:
    """Frames completed from each stroke point's pointer event until the frame showing its edit completed
    (1: the next)."""
    completions, out = trace["completions"], []
    for move in trace["moves"]:
        shown = next(c["count"] for c in completions if c["ndfVersion"] >= move["version"])
        out += [shown - move["completed"]] * move["points"]
    return out


async def free_strokes(page):
    """On a cleared disk, the zigzag with a 125 Hz mouse, then a slower 21-point stroke: frames, trace, texels."""
    await page.evaluate(SET_BRUSH)
    await page.click("#clear")
    await page.evaluate("() => window.ndfshade.idle()")
    await page.evaluate("() => window.ndfshade.startFrameTrace()")
    client = lambda p: page.evaluate("([x, y]) => window.ndfshade.ndfToClient(x, y)", list(p))  # noqa: E731
    points = [(c["x"], c["y"]) for c in [await client(p) for p in ZIGZAG]]
    before = await page.evaluate("() => window.ndfshade.frameCount()")
    await drag(page, points, MOUSE_INTERVAL_S)
    await page.evaluate("() => window.ndfshade.idle()")
    drawn = await page.evaluate("() => window.ndfshade.frameCount()") - before
    texels = await page.evaluate("() => window.ndfshade.ndfTexels()")
    fast_trace = await page.evaluate("() => window.ndfshade.frameTrace()")
    slow_points = [(c["x"], c["y"]) for c in [await client((-0.5 + k / 20, 0.4)) for k in range(21)]]
    await drag(page, slow_points, SLOW_HAND_INTERVAL_S)
    await page.evaluate("() => window.ndfshade.idle()")
    trace = await page.evaluate("() => window.ndfshade.frameTrace()")
    size = await page.evaluate("() => window.ndfshade.getState().ndf")
    return {
        "drawn": drawn,
        "texels": texels,
        "fast_trace": fast_trace,
        "trace": trace,
        "ndf": size,
        "overlay": await page.text_content("#frame-time"),
    }


def test_a_fast_stroke_is_drawn_in_few_frames_and_paints_every_point(browser, server_url, capsys):
    """A real mouse does not wait for frames: its moves between two frames arrive as one event whose coalesced
    points are all painted, in one draw; each point shows within two completed frames."""
    fast = run_page(server_url, DESKTOP, free_strokes)
    shape = (fast["ndf"]["height"], fast["ndf"]["width"], 3)
    fast_texels = np.frombuffer(base64.b64decode(fast["texels"]), dtype=np.uint16).reshape(shape)

    # the same points, slowly (each move drawn before the next), on a small view in a fixed
    # tier to save time (no auto decision per move): the disk stroke depends on neither
    editor = open_editor(browser, server_url, context=browser.new_context(viewport=DESKTOP), canvas=(64, 64))
    try:
        editor.page.evaluate(SET_BRUSH)
        editor.page.click("#clear")
        editor.set_state({"render": {"tier": "vertex"}})
        before_slow = frames(editor)
        stroke(editor, ZIGZAG)
        slow_drawn = frames(editor) - before_slow
        slow_texels = editor.texels()
    finally:
        editor.context.close()
    moves = len(ZIGZAG) - 1
    events = [m["points"] for m in fast["fast_trace"]["moves"]]
    waits = latencies(fast["trace"])
    with capsys.disabled():
        print(
            f"\n[stroke] {moves} moves at 125 Hz on the page-sized view ({fast['overlay']}): "
            f"{fast['drawn']} frames drawn, "
            f"pointer events with {events} coalesced points; the reference drew {slow_drawn} frames"
        )
        print(f"[stroke] frames until shown, {len(waits)} points: median {float(np.median(waits))}, max {max(waits)}")
    assert fast_texels.max() > 0
    assert np.array_equal(fast_texels, slow_texels), (
        f"{int((fast_texels != slow_texels).any(-1).sum())} texels differ from the slow stroke's: "
        "coalesced points were lost"
    )
    assert slow_drawn >= moves, "the reference stroke drew every move"
    assert fast["drawn"] <= 35 and fast["drawn"] <= moves // 3, f"{fast['drawn']} frames for {moves} moves"
    assert len(waits) >= 20
    assert np.median(waits) <= 2, waits


async def orbit_drags(page):
    """Orbit drags on the page-sized view: the drawing buffer mid-drag, the frames' scales, the final frame; then
    the same with a 2000 ms budget set in the UI, kept over a reload."""
    await page.evaluate("() => window.ndfshade.startFrameTrace()")
    box = await page.locator("#view").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    points = [(cx + 3 * k, cy + k) for k in range(40)]
    mid = {}

    async def look():
        mid["drawn"] = await page.evaluate("() => window.ndfshade.drawnFrame()")
        mid["buffer"] = await page.evaluate(
            "() => [document.getElementById('view').width, document.getElementById('view').height]"
        )
        mid["overlay"] = await page.text_content("#frame-time")

    await drag(page, points, 0.016, before_release=look)
    await page.evaluate("() => window.ndfshade.idle()")
    result = {
        "mid": mid,
        "trace": await page.evaluate("() => window.ndfshade.frameTrace()"),
        "after": await page.evaluate("() => window.ndfshade.drawnFrame()"),
        "buffer": await page.evaluate(
            "() => [document.getElementById('view').width, document.getElementById('view').height]"
        ),
    }
    await page.fill("#frame-budget", "2000")
    await page.press("#frame-budget", "Enter")
    await page.evaluate("() => window.ndfshade.idle()")
    count = len(result["trace"]["completions"])
    await drag(page, [(x, y + 30) for x, y in reversed(points)], 0.016)
    await page.evaluate("() => window.ndfshade.idle()")
    result["generous"] = (await page.evaluate("() => window.ndfshade.frameTrace()"))["completions"][count:]
    await page.evaluate("() => window.ndfshade.saveNow()")
    await page.reload()
    await page.wait_for_function("() => !!window.ndfshade")
    await page.evaluate("() => window.ndfshade.idle()")
    result["reloaded"] = {
        "field": await page.input_value("#frame-budget"),
        "state": (await page.evaluate("() => window.ndfshade.getState()"))["render"].get("frameBudgetMs"),
    }
    return result


def test_a_drag_draws_at_the_scale_that_holds_the_budget_then_at_full_resolution(server_url, capsys):
    result = run_page(server_url, DESKTOP, orbit_drags)
    mid, trace, after = result["mid"], result["trace"]["completions"], result["after"]
    during = [c for c in trace if c["scale"] < 1]
    with capsys.disabled():
        print(
            f"\n[lod] mid-drag buffer {mid['buffer']} of {mid['drawn']['fullWidth']}×{mid['drawn']['fullHeight']} "
            f"({mid['overlay']}); frames (ms, scale): {[(round(c['ms'] or 0), c['scale']) for c in trace]}"
        )
        print(f"[lod] with a 2000 ms budget: {[(round(c['ms'] or 0), c['scale']) for c in result['generous']]}")
    assert mid["drawn"]["scale"] < 1 and mid["buffer"][0] < mid["drawn"]["fullWidth"], (
        "the drag drew at full resolution"
    )
    assert "scale" in mid["overlay"], "the overlay names the scale in use"
    assert during and all(c["width"] < after["fullWidth"] for c in during)
    assert after["scale"] == 1 and result["buffer"] == [after["fullWidth"], after["fullHeight"]], (
        "no full-resolution frame after the drag"
    )
    assert trace[-1]["scale"] == 1
    assert result["generous"] and all(c["scale"] == 1 for c in result["generous"]), (
        "a budget the frames meet keeps full resolution"
    )
    assert result["reloaded"] == {"field": "2000", "state": 2000}, "the budget is kept with the draft"


WATCH_BUSY = """() => {
    const busy = document.getElementById('busy');
    window.__busy = [];
    const note = () => {
        const shown = getComputedStyle(busy).visibility === 'visible';
        const last = window.__busy[window.__busy.length - 1];
        if (!last || last.shown !== shown) window.__busy.push({ shown, text: busy.textContent, t: performance.now() });
    };
    new MutationObserver(note).observe(busy, { attributes: true, childList: true, characterData: true, subtree: true });
    note();
}"""


async def busy_moments(page):
    """The busy indicator's changes over a slow full-resolution frame, then over a mesh request held back 1 s."""
    await page.evaluate(WATCH_BUSY)
    await page.evaluate("() => window.ndfshade.setState({scene: {exposure: 0.5}})")  # not a drag: full resolution
    await page.evaluate("() => window.ndfshade.idle()")
    result = {
        "frame_ms": await page.evaluate("() => window.ndfshade.lastFrameMs()"),
        "frame": await page.evaluate("() => window.__busy"),
    }
    await page.evaluate("() => window.ndfshade.setCanvasSize(64, 64)")
    await page.evaluate("() => window.ndfshade.idle()")
    await page.evaluate(WATCH_BUSY)

    async def late(route):
        await asyncio.sleep(1.0)
        await route.continue_()

    await page.route("**/api/builtin-meshes/torus*", late)
    await page.select_option("#mesh", "torus")
    await page.evaluate("() => window.ndfshade.idle()")
    result["server"] = await page.evaluate("() => window.__busy")
    return result


def test_a_slow_frame_and_a_slow_server_job_show_the_busy_indicator(server_url, capsys):
    """The indicator is shown from the page's own timers while a frame is in flight, so it runs in a browser
    that composites on the GPU (free_mouse.py): there the main thread is free during a frame."""
    result = run_page(server_url, DESKTOP, busy_moments)
    events = result["frame"]
    with capsys.disabled():
        print(f"\n[busy] frame {result['frame_ms']:.0f} ms: {events}\n[busy] delayed mesh: {result['server']}")
    assert result["frame_ms"] > 400, "the frame is not slow enough here to test the indicator"
    assert any(e["shown"] and "draw" in e["text"] for e in events), events
    assert not events[-1]["shown"], "the indicator goes away when the frame is done"
    events = result["server"]
    assert any(e["shown"] and "server" in e["text"] for e in events), events
    assert not events[-1]["shown"]


def view_box(page) -> dict:
    return page.evaluate("""() => {
        const c = document.getElementById('view');
        const r = c.getBoundingClientRect();
        return { x: r.x, y: r.y, width: r.width, height: r.height, pixels: [c.width, c.height] };
    }""")


@pytest.mark.parametrize("viewport", [DESKTOP, {"width": 390, "height": 844}], ids=["desktop", "phone"])
def test_status_and_error_text_never_move_the_view(browser, server_url, viewport):
    editor = open_editor(browser, server_url, context=browser.new_context(viewport=viewport), canvas=None)
    try:
        page = editor.page
        page.evaluate("() => { document.getElementById('status').textContent = ''; }")
        editor.call("() => window.ndfshade.setState({scene: {exposure: 0.1}})")
        editor.idle()
        quiet = view_box(page)
        long = "a status line much longer than the bar has room for, " * 6
        page.evaluate("(t) => { document.getElementById('status').textContent = t; }", long)
        page.click("#clear")
        page.click("#share")  # an empty NDF is not shared: the error says why
        page.wait_for_selector("#error:not([hidden])")
        editor.call("() => window.ndfshade.setState({scene: {exposure: 0.2}})")
        editor.idle()
        assert view_box(page) == quiet, "the view moved or changed size with the status and error text"
        page.click("#error-close")
        editor.idle()
        assert view_box(page) == quiet
    finally:
        editor.context.close()
