"""The gallery, remix lineage and embeds in Chromium: "more" pages through every material once, a
shared change of an opened material links its parent, and the embed viewer draws the material
inside a cross-origin iframe (which no other page allows)."""

from __future__ import annotations

import io
import json
import threading
from contextlib import contextmanager
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Iterator

import httpx
import numpy as np
import pytest
from PIL import Image

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.ndf.presets import PRESETS

from .pages import VIEWPORT, open_editor
from .screenshots import screenshot_path

pytestmark = pytest.mark.browser
LOOKS = [
    ("beckmann", "satin grey", (0.18, 0.18, 0.2), (0.9, 0.9, 0.9), (0.04, 0.04, 0.04)),
    ("ggx", "brushed silver", (0.08, 0.08, 0.09), (0.35, 0.35, 0.35), (0.95, 0.93, 0.88)),
    ("velvet", "red velvet", (0.35, 0.02, 0.04), (0.9, 0.3, 0.3), (0.04, 0.04, 0.04)),
    ("star", "star glint", (0.02, 0.05, 0.12), (1, 1, 1), (0.6, 0.6, 0.6)),
    ("silk", "gold silk", (0.2, 0.12, 0.02), (0.8, 0.6, 0.3), (0.9, 0.7, 0.3)),
    ("brushed_metal", "brushed copper", (0.05, 0.02, 0.01), (0.6, 0.4, 0.3), (0.95, 0.64, 0.54)),
    ("cosine_power", "blue lacquer", (0.02, 0.06, 0.25), (0.8, 0.8, 0.8), (0.05, 0.05, 0.05)),
    ("ggx", "green anodized", (0.02, 0.12, 0.04), (0.4, 0.7, 0.4), (0.3, 0.8, 0.4)),
    ("velvet", "plum velvet", (0.15, 0.02, 0.2), (0.7, 0.3, 0.9), (0.04, 0.04, 0.04)),
    ("star", "frost", (0.3, 0.35, 0.4), (0.6, 0.8, 1.0), (0.2, 0.2, 0.2)),
    ("silk", "teal silk", (0.02, 0.15, 0.15), (0.3, 0.8, 0.8), (0.5, 0.9, 0.9)),
    ("beckmann", "warm plastic", (0.45, 0.2, 0.05), (0.6, 0.6, 0.6), (0.04, 0.04, 0.04)),
]


def share(
    server_url: str,
    preset: str,
    name: str,
    kd=(0.2, 0.2, 0.2),
    ks=(1, 1, 1),
    f0=(0.04, 0.04, 0.04),
    parent: str | None = None,
) -> str:
    """Store a material over HTTP (as the editor's Share does) and return its id."""
    document = Material(ndf_image=encode_png16(PRESETS[preset](64)), name=name, kd=kd, ks=ks, f0=f0).to_json()
    answer = httpx.post(
        server_url + "api/materials", json=document, params={"parent": parent} if parent else None, timeout=60
    )
    assert answer.status_code == 201, answer.text
    return answer.json()["id"]


def shown_ids(page) -> list[str]:
    return page.eval_on_selector_all("#gallery li", "items => items.map((item) => item.dataset.id)")


def open_gallery(browser, server_url: str, viewport=None):
    context = browser.new_context(viewport=viewport or {"width": 1280, "height": 800})
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(server_url + "gallery")
    page.wait_for_function("() => Number(document.documentElement.dataset.loaded) > 0")
    return context, page, errors


def test_more_pages_through_every_material_once_newest_first(browser, server_url):
    ids = [share(server_url, "beckmann", f"paging {i}", kd=(0.01 * i, 0.1, 0.2)) for i in range(30)]
    context, page, errors = open_gallery(browser, server_url)
    try:
        assert len(shown_ids(page)) == 24  # one page
        clicks = 0
        while page.is_visible("#more"):
            before = len(shown_ids(page))
            page.click("#more")
            page.wait_for_function("(n) => Number(document.documentElement.dataset.loaded) > n", arg=before)
            clicks += 1
        shown = shown_ids(page)
        assert clicks >= 1 and len(shown) == len(set(shown)), "a material was shown twice"
        assert set(ids) <= set(shown), "a material was skipped"
        assert [i for i in shown if i in set(ids)] == ids[::-1], "not newest first"
        assert page.text_content(f'#gallery li[data-id="{ids[-1]}"] .name') == "paging 29"
        assert errors == []
    finally:
        context.close()


def test_a_shared_change_of_an_opened_material_links_its_parent(browser, server_url):
    original = share(server_url, "silk", "original silk", kd=(0.2, 0.1, 0.05))
    editor = open_editor(browser, f"{server_url}m/{original}")
    try:
        assert editor.state()["openedFrom"] == original
        editor.set_state({"params": {"ks": [0.3, 0.6, 0.9]}})
        editor.page.fill("#material-name", "silk, blue sheen")
        editor.page.click("#share")
        editor.page.wait_for_selector("#share-link:not([hidden])")
        link = editor.page.get_attribute("#share-link", "href")
        remix = link.split("/m/")[1].split("#")[0]
        assert remix != original
        assert editor.errors == []
    finally:
        editor.context.close()
    listed = httpx.get(f"{server_url}api/materials/{original}/remixes", timeout=30).json()
    assert listed["count"] == 1 and [m["id"] for m in listed["materials"]] == [remix]

    reader = open_editor(browser, link, canvas=None)
    try:
        parent = reader.page.locator("#lineage-parent")
        assert parent.get_attribute("href") == f"/m/{original}" and parent.text_content() == "original silk"
        assert reader.page.text_content("#lineage-remixes") == "0 remixes"
        reader.page.screenshot(path=str(screenshot_path("remix.png")))
        reader.page.click("#lineage-parent")
        reader.page.wait_for_url(f"**/m/{original}")
        reader.page.wait_for_selector("#lineage:not([hidden])")
        assert reader.page.text_content("#lineage-remixes") == "1 remix"
        assert not reader.page.locator("#lineage-parent").count()  # the original has no parent
    finally:
        reader.context.close()


@contextmanager
def other_site(html: str) -> Iterator[str]:
    """Another origin (a second loopback port) serving one page: a site that embeds ours."""
    body = html.encode()

    class Page(BaseHTTPRequestHandler):
        def do_GET(self) -> None:  # noqa: N802 - the http.server hook's name
            self.send_response(200)
            self.send_header("content-type", "text/html; charset=utf-8")
            self.send_header("content-length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *_: object) -> None:
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), Page)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_port}/"
    finally:
        server.shutdown()
        server.server_close()


def test_a_draft_whose_origin_is_gone_shares_without_a_parent(browser, server_url):
    """A draft opened from a share link this server never stored (an old session, another server's
    link) still shares: the server refuses the parent, the editor shares again without it."""
    stored = share(server_url, "velvet", "origin elsewhere")
    material = httpx.get(f"{server_url}api/materials/{stored}", timeout=30).json()
    material["name"] = "adopted velvet"
    session = {"format": "ndfshade.session/1", "openedFrom": "0" * 32, "material": material}
    context = browser.new_context(viewport=VIEWPORT)
    context.add_init_script(f"localStorage.setItem('ndfshade.session/1', {json.dumps(json.dumps(session))})")
    try:
        editor = open_editor(browser, server_url, context=context)
        assert editor.state()["openedFrom"] == "0" * 32
        editor.page.click("#share")
        editor.page.wait_for_selector("#share-link:not([hidden])")
        shared = editor.page.get_attribute("#share-link", "href").split("/m/")[1].split("#")[0]
        assert "without its origin" in editor.page.text_content("#status")
        assert editor.page.is_hidden("#error")
        assert editor.errors == ["Failed to load resource: the server responded with a status of 404 (Not Found)"]
        listed = httpx.get(f"{server_url}api/materials", params={"limit": 5}, timeout=30).json()["materials"]
        assert next(m for m in listed if m["id"] == shared)["parent"] is None
    finally:
        context.close()


def frame_pixels(locator) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(locator.screenshot())).convert("RGB")).astype(np.float64)


def test_embed_draws_the_material_in_a_cross_origin_iframe(browser, server_url):
    material = share(
        server_url, "ggx", "embedded silver", kd=(0.08, 0.08, 0.09), ks=(0.35, 0.35, 0.35), f0=(0.95, 0.93, 0.88)
    )
    context = browser.new_context(viewport={"width": 900, "height": 560})
    host = (
        f'<!doctype html><title>a blog</title><body style="font:15px sans-serif;margin:24px">'
        f"<h1>Someone else's page</h1><p>An ndfshade embed, from another origin:</p>"
        f'<iframe id="embed" src="{server_url}embed/{material}" width="480" height="360" style="border:0">'
        f'</iframe><iframe id="editor" src="{server_url}m/{material}" width="200" height="120"></iframe>'
    )
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    with other_site(host) as site:
        try:
            page.goto(site)
            embed = next(frame for frame in page.frames if "/embed/" in frame.url)
            embed.wait_for_function("() => document.documentElement.dataset.ready === 'true'", timeout=60000)
            pixels = frame_pixels(page.locator("#embed"))
            backdrop = pixels[4, 4]
            lit = np.abs(pixels - backdrop).sum(axis=2) > 30
            assert lit.mean() > 0.15, f"only {lit.mean():.1%} of the frame differs from the backdrop"
            assert pixels.max() - pixels[lit].min() > 100  # a highlight, not a flat disc
            page.screenshot(path=str(screenshot_path("embed.png")))

            frames = int(embed.evaluate("() => document.documentElement.dataset.frames"))
            box = page.locator("#embed").bounding_box()
            page.mouse.move(box["x"] + 200, box["y"] + 180)
            page.mouse.down()
            page.mouse.move(box["x"] + 300, box["y"] + 150, steps=4)
            page.mouse.up()
            embed.wait_for_function("(n) => Number(document.documentElement.dataset.frames) > n", arg=frames)
            assert np.abs(frame_pixels(page.locator("#embed")) - pixels).mean() > 1.0, "orbit did not move the view"

            editor_frame = next(
                frame for frame in page.frames if "/m/" in frame.url or frame.url.startswith("chrome-error")
            )
            assert editor_frame.evaluate("() => document.getElementById('view') === null")  # framing refused
            assert errors == []
        finally:
            context.close()


def test_gallery_shows_thumbnails_and_names(browser, server_url):
    ids: list[str] = []
    remixed_from = {"frost": 3, "teal silk": 4}  # star glint, gold silk
    for preset, name, kd, ks, f0 in LOOKS:
        parent = ids[remixed_from[name]] if name in remixed_from else None
        ids.append(share(server_url, preset, name, kd=kd, ks=ks, f0=f0, parent=parent))
    context, page, errors = open_gallery(browser, server_url, {"width": 1240, "height": 760})
    try:
        assert shown_ids(page)[:12] == ids[::-1]
        page.wait_for_function(
            "() => [...document.querySelectorAll('#gallery img')].slice(0, 12)"
            ".every((img) => img.complete && img.naturalWidth === 256)",
            timeout=120000,
        )
        assert page.text_content("#gallery li .name") == LOOKS[-1][1]
        teal = page.locator(f'#gallery li[data-id="{ids[10]}"] .meta a')
        assert teal.text_content() == "gold silk" and teal.get_attribute("href") == f"/m/{ids[4]}"
        assert "1 remix" in page.text_content(f'#gallery li[data-id="{ids[4]}"] .meta')
        bottom = page.evaluate(
            "() => Math.max(...[...document.querySelectorAll('#gallery li')].slice(0, 12)"
            ".map((item) => item.getBoundingClientRect().bottom))"
        )
        # other tests' materials may share the rows of the screenshot: it waits for their thumbnails too
        page.wait_for_function(
            "(bottom) => [...document.querySelectorAll('#gallery img')]"
            ".filter((img) => img.getBoundingClientRect().top < bottom)"
            ".every((img) => img.complete && img.naturalWidth === 256)",
            arg=bottom,
            timeout=120000,
        )
        page.screenshot(
            path=str(screenshot_path("gallery.png")), clip={"x": 0, "y": 0, "width": 1240, "height": bottom + 12}
        )
        page.set_viewport_size({"width": 390, "height": 844})  # a phone: two columns, nothing scrolls sideways
        assert page.evaluate("() => document.documentElement.scrollWidth") <= 390
        tops = page.eval_on_selector_all("#gallery li", "items => items.slice(0, 3).map((i) => i.offsetTop)")
        assert tops[0] == tops[1] < tops[2]
        assert errors == []
    finally:
        context.close()
