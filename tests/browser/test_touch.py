"""The editor on desktop, tablet and phone through real Chromium: every visible control is a target
of at least 24 × 24 CSS px (WCAG 2.2 target size) and 44 × 44 where the pointer is coarse, the layout
still fits, no two labels of the view or the paint disk overlap (also beside the big disk), and a
two-finger pinch on the lit view (CDP touch events) moves the camera by the fingers' distance ratio,
at most PINCH_MAX_FACTOR (static/js/ui/orbit.js) per gesture and never past the near limit.

One page per viewport, shared by the tests of this file (an editor open costs seconds of CPU)."""

from __future__ import annotations

import pytest

from .pages import open_editor

pytestmark = pytest.mark.browser

# name: (context options, whether Chromium reports a coarse pointer there)
VIEWPORTS = {
    "desktop": ({"viewport": {"width": 1440, "height": 900}}, False),
    "tablet": ({"viewport": {"width": 1024, "height": 768}, "has_touch": True, "is_mobile": True}, True),
    "phone": ({"viewport": {"width": 390, "height": 844}, "has_touch": True, "is_mobile": True}, True),
}
PINCH_MAX_FACTOR = 4  # orbit.js's PINCH_MAX_FACTOR

# Every visible control's target box (a checkbox's or radio's label takes its taps too, so the
# label is its target; the box itself must still be 24 px), and whatever is smaller than `min_px`.
UNDERSIZED = """(minPx) => {
  const controls = "button, select, input, textarea, a[href], summary, canvas, label.file-button, "
    + "[tabindex]:not([tabindex='-1']), [role=button]";
  const shown = (e) => {
    const r = e.getBoundingClientRect();
    return r.width > 0 && r.height > 0 && getComputedStyle(e).visibility !== "hidden";
  };
  const name = (e) => `${e.tagName.toLowerCase()}${e.id ? "#" + e.id : ""}${e.type ? "[" + e.type + "]" : ""} `
    + `"${(e.textContent || e.title || "").trim().slice(0, 24)}"`;
  const small = [];
  let count = 0;
  for (const e of document.querySelectorAll(controls)) {
    if (!shown(e)) continue;
    count++;
    const own = e.getBoundingClientRect();
    const label = (e.type === "checkbox" || e.type === "radio") && e.closest("label");
    const target = label ? label.getBoundingClientRect() : own;
    const w = Math.max(own.width, target.width), h = Math.max(own.height, target.height);
    if (w < minPx - 0.01 || h < minPx - 0.01 || own.width < 23.99 || own.height < 23.99)
      small.push(`${name(e)} ${own.width.toFixed(1)}×${own.height.toFixed(1)} `
        + `(target ${w.toFixed(1)}×${h.toFixed(1)})`);
  }
  return { count, small };
}"""

# Boxes of the labels and tools over the lit view that are shown, by id.
VIEW_LABELS = """() => ["frame-time", "reset-view", "busy", "view-tools", "final-render-tools", "drop-hint", "error"]
  .map((id) => document.getElementById(id))
  .filter((e) => e.getBoundingClientRect().width > 0 && getComputedStyle(e).visibility !== "hidden")
  .map((e) => {
    const r = e.getBoundingClientRect();
    return { text: e.id, left: r.left, top: r.top, right: r.right, bottom: r.bottom };
  })"""


def overlapping(boxes: list[dict]) -> list[tuple[str, str]]:
    """Pairs of boxes that overlap (sharing an edge is not overlapping)."""
    return [
        (a["text"], b["text"])
        for i, a in enumerate(boxes)
        for b in boxes[i + 1 :]
        if a["left"] < b["right"] and b["left"] < a["right"] and a["top"] < b["bottom"] and b["top"] < a["bottom"]
    ]


@pytest.fixture(scope="module", params=list(VIEWPORTS))
def device(request, browser, server_url):
    """(name, editor, coarse) for one viewport: the editor on a new draft with its three default lights."""
    options, coarse = VIEWPORTS[request.param]
    context = browser.new_context(**options)
    opened = open_editor(browser, server_url, context=context, canvas=(192, 192))
    yield request.param, opened, coarse
    context.close()


def undersized(editor, min_px: int) -> dict:
    return editor.call(UNDERSIZED, min_px)


def test_every_control_is_at_least_24_px_and_44_on_a_coarse_pointer(device):
    name, editor, coarse = device
    page = editor.page
    assert page.evaluate("() => matchMedia('(pointer: coarse)').matches") == coarse, "the context's pointer"
    min_px = 44 if coarse else 24
    more = page.locator("#more-toggle")
    if more.is_visible():  # a phone: what the bar folds behind ⋯ is measured too
        more.click()
    found = undersized(editor, min_px)
    page.click("#help")
    dialog = undersized(editor, min_px)
    page.keyboard.press("Escape")
    if more.is_visible() and more.get_attribute("aria-expanded") == "true":
        more.click()
    small = found["small"] + dialog["small"]
    print(f"\n[{name}] {found['count']} controls, {dialog['count']} in the help: {len(small)} under {min_px} px")
    assert small == [], small

    # the layout still fits: no sideways scroll, and the lit view stays large
    layout = page.evaluate("""() => {
        const view = document.getElementById('view').getBoundingClientRect();
        const header = document.querySelector('header.bar').getBoundingClientRect().height;
        return { view: [view.width, view.height, view.bottom], header,
                 scrollWidth: document.documentElement.scrollWidth, innerWidth, innerHeight };
    }""")
    print(f"[{name}] lit view {layout['view'][0]:.0f}×{layout['view'][1]:.0f}, header {layout['header']:.0f} CSS px")
    assert layout["scrollWidth"] <= layout["innerWidth"]
    width, height, bottom = layout["view"]
    if name == "phone":
        assert width >= 0.9 * layout["innerWidth"] and height >= 0.9 * width and bottom <= layout["innerHeight"]
    else:
        assert width >= 0.5 * layout["innerWidth"] and height >= 0.8 * layout["innerHeight"]
    assert editor.errors == []


def test_no_two_labels_overlap_on_the_view_or_the_disk_even_beside_the_big_disk(device):
    name, editor, _ = device
    page = editor.page
    for mode in ("panel", "enlarged"):
        if mode == "enlarged":
            page.click("#disk-enlarge")
            editor.idle()
        view = editor.call(VIEW_LABELS)
        disk = editor.call("() => window.ndfshade.diskLabels()")
        size = page.evaluate("() => document.getElementById('ndf-canvas').clientWidth")
        print(f"[{name}, {mode}] view: {[b['text'] for b in view]}; disk {size} px: {[b['text'][:10] for b in disk]}")
        assert {"frame-time", "reset-view", "view-tools", "final-render-tools"} <= {b["text"] for b in view}
        assert overlapping(view) == [], f"{name}, {mode}: labels over the view overlap"
        texts = {b["text"] for b in disk}
        assert {"L1", "L2", "along the tangent →", "↑ across"} <= texts, texts
        assert any(text.startswith("L3: behind the mesh") for text in texts), "the rim light's line"
        assert overlapping(disk) == [], f"{name}, {mode}: the disk's labels overlap"
        assert all(b["left"] >= 0 and b["top"] >= 0 and b["right"] <= size and b["bottom"] <= size for b in disk)
    page.click("#disk-enlarge")  # back, for the other tests on this page
    editor.idle()


def touch(cdp, kind: str, points) -> None:
    cdp.send(
        "Input.dispatchTouchEvent",
        {"type": kind, "touchPoints": [{"x": x, "y": y, "id": i} for i, (x, y) in enumerate(points)]},
    )


def pinch(editor, cdp, start_px: float, end_px: float, steps: int = 8) -> float:
    """Two fingers on the lit view's centre, side by side, from `start_px` to `end_px` apart;
    returns the camera distance after, over the distance before."""
    editor.page.evaluate("() => window.scrollTo(0, 0)")
    box = editor.page.locator("#view").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    before = editor.state()["view"]["distance"]
    touch(cdp, "touchStart", [(cx - start_px / 2, cy), (cx + start_px / 2, cy)])
    for k in range(1, steps + 1):
        half = (start_px + (end_px - start_px) * k / steps) / 2
        touch(cdp, "touchMove", [(cx - half, cy), (cx + half, cy)])
    touch(cdp, "touchEnd", [])
    editor.idle()
    return editor.state()["view"]["distance"] / before


@pytest.mark.parametrize("device", [name for name, (_, coarse) in VIEWPORTS.items() if coarse], indirect=True)
def test_a_pinch_moves_the_camera_by_the_fingers_distance_ratio_within_its_clamp(device):
    name, editor, coarse = device  # pinching needs a touch screen: the touch viewports only
    cdp = editor.context.new_cdp_session(editor.page)
    radius = 1.0  # the builtin sphere's bounding radius
    editor.set_state({"view": {"distance": 12 * radius, "yaw": 0, "pitch": 0}})
    ratios = {}
    ratios["40 → 160"] = pinch(editor, cdp, 40, 160)
    ratios["160 → 40"] = pinch(editor, cdp, 160, 40)
    ratios["60 → 90"] = pinch(editor, cdp, 60, 90)
    editor.set_state({"view": {"distance": 12 * radius}})
    ratios["20 → 200"] = pinch(editor, cdp, 20, 200)
    print(f"[{name}] camera distance ratio per pinch: { ({k: round(v, 4) for k, v in ratios.items()}) }")
    assert ratios["40 → 160"] == pytest.approx(1 / 4, rel=0.02), "fingers 4× apart: the camera 4× closer"
    assert ratios["160 → 40"] == pytest.approx(4, rel=0.02)
    assert ratios["60 → 90"] == pytest.approx(60 / 90, rel=0.02)
    assert ratios["20 → 200"] == pytest.approx(1 / PINCH_MAX_FACTOR, rel=0.02), "one gesture moves at most 4×"
    # near the mesh the near limit (1.05 r) still holds
    editor.set_state({"view": {"distance": 2 * radius}})
    pinch(editor, cdp, 40, 160)
    assert editor.state()["view"]["distance"] == pytest.approx(1.05 * radius, rel=1e-6)
    assert editor.errors == []
