"""Share links: /m/{id} preview tags, escaping, boot data, and the thumbnail they point at."""

from __future__ import annotations

import html
import io
import json
from html.parser import HTMLParser

import numpy as np
from live_server import LiveServer
from PIL import Image

from .conftest import CACHE_BYTES, material_json

HOSTILE_NAME = """<img src=x onerror=alert(1)>"'&</title><script>alert(2)</script>"""


class PageParts(HTMLParser):
    """Meta tags (property/name → content) and the JSON boot block of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.meta: dict[str, str] = {}
        self.scripts: list[tuple[dict, str]] = []
        self._script: dict | None = None

    def handle_starttag(self, tag: str, attrs: list) -> None:
        attributes = dict(attrs)
        if tag == "meta" and "content" in attributes:
            self.meta[attributes.get("property") or attributes.get("name")] = attributes["content"]
        if tag == "script":
            self._script = attributes
            self.scripts.append((attributes, ""))

    def handle_data(self, data: str) -> None:
        if self._script is not None:
            attributes, text = self.scripts[-1]
            self.scripts[-1] = (attributes, text + data)

    def handle_endtag(self, tag: str) -> None:
        if tag == "script":
            self._script = None


def share(server: LiveServer, **fields: object) -> tuple[str, PageParts, str]:
    material_id = server.client.post("/api/materials", json=material_json("silk", **fields)).json()["id"]
    answer = server.client.get(f"/m/{material_id}")
    assert answer.status_code == 200 and answer.headers["content-type"].startswith("text/html")
    parts = PageParts()
    parts.feed(answer.text)
    return material_id, parts, answer.text


def decode_png(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def test_share_page_has_open_graph_tags(server: LiveServer) -> None:
    material_id, parts, _ = share(server, name="silk scarf")
    assert parts.meta["og:title"] == "silk scarf"
    assert parts.meta["og:url"] == f"{server.url}/m/{material_id}"
    assert parts.meta["og:description"]
    assert parts.meta["twitter:card"] == "summary_large_image"
    assert parts.meta["og:image"].startswith(f"{server.url}/api/materials/{material_id}/thumbnail.png?")


def test_og_image_answers_a_non_blank_png_of_its_size(server: LiveServer) -> None:
    _, parts, _ = share(server, name="preview")
    probe = server.client.head(parts.meta["og:image"])
    assert probe.status_code == 200 and probe.headers["content-type"] == "image/png" and probe.content == b""
    answer = server.client.get(parts.meta["og:image"])
    assert answer.status_code == 200 and answer.headers["content-type"] == "image/png"
    assert answer.headers["content-length"] == probe.headers["content-length"]
    pixels = decode_png(answer.content)
    size = int(parts.meta["og:image:width"])
    assert pixels.shape == (size, size, 3)
    assert pixels.max() > 32 and pixels.std() > 4  # a lit object, not an empty frame


def test_user_text_is_escaped(server: LiveServer) -> None:
    material_id, parts, text = share(server, name=HOSTILE_NAME)
    assert HOSTILE_NAME not in text and "<img src=x" not in text and "<script>alert" not in text
    assert html.escape(HOSTILE_NAME, quote=True) in text
    assert parts.meta["og:title"] == HOSTILE_NAME  # escaped in the page, intact once parsed
    boot = [text for attributes, text in parts.scripts if attributes.get("type") == "application/json"]
    assert [json.loads(block)["material_id"] for block in boot] == [material_id]
    inline_code = [t for a, t in parts.scripts if a.get("type") != "application/json" and t.strip()]
    assert inline_code == []  # the CSP forbids inline script; the page has none


def test_thumbnail_parameters_are_validated(server: LiveServer) -> None:
    material_id = server.client.post("/api/materials", json=material_json()).json()["id"]
    base = f"/api/materials/{material_id}/thumbnail.png"
    for query, field in (
        ("size=8", "size"),
        ("size=2048", "size"),
        ("size=abc", "size"),
        ("mesh=teapot", "mesh"),
        ("tier=reference", "tier"),
        ("tier=%3Cb%3E", "tier"),
    ):
        answer = server.client.get(f"{base}?{query}")
        assert answer.status_code == 400, query
        assert answer.json()["field"] == field
        assert "<b>" not in answer.text


def test_thumbnails_are_cached_by_their_parameters(server: LiveServer) -> None:
    material_id = server.client.post("/api/materials", json=material_json("star", name="cached")).json()["id"]
    base = f"/api/materials/{material_id}/thumbnail.png"
    first = server.client.get(f"{base}?size=40&mesh=torus&tier=vertex")
    completed = server.client.get("/healthz").json()["workers"]["completed"]
    again = server.client.get(f"{base}?size=40&mesh=torus&tier=vertex")
    assert again.content == first.content
    assert server.client.get("/healthz").json()["workers"]["completed"] == completed  # served from disk
    other = server.client.get(f"{base}?size=40&mesh=plane&tier=vertex")
    assert decode_png(other.content).shape == (40, 40, 3) and other.content != first.content


def test_thumbnails_take_a_tone_map(server: LiveServer) -> None:
    material_id = server.client.post("/api/materials", json=material_json("star", name="toned")).json()["id"]
    base = f"/api/materials/{material_id}/thumbnail.png?size=40"
    neutral = server.client.get(base)
    assert server.client.get(f"{base}&tone_map=neutral").content == neutral.content  # the default
    linear = server.client.get(f"{base}&tone_map=linear")
    assert linear.status_code == 200 and linear.content != neutral.content
    bad = server.client.get(f"{base}&tone_map=filmic")
    assert bad.status_code in (400, 422) and bad.json()["field"] == "tone_map"


def test_thumbnail_cache_stays_within_its_budget(server: LiveServer) -> None:
    material_id = server.client.post("/api/materials", json=material_json("velvet", name="many")).json()["id"]
    sizes = range(300, 313)
    served = 0
    for size in sizes:
        answer = server.client.get(f"/api/materials/{material_id}/thumbnail.png?size={size}&tier=ndf")
        assert answer.status_code == 200 and decode_png(answer.content).shape == (size, size, 3)
        served += len(answer.content)
    assert served > CACHE_BYTES  # so the cache had to evict
    held = sum(path.stat().st_size for path in (server.data_dir / "cache").glob("*/*"))
    assert 0 < held <= CACHE_BYTES
    first = server.client.get(f"/api/materials/{material_id}/thumbnail.png?size={sizes[0]}&tier=ndf")
    assert first.status_code == 200  # evicted or not, it is still served


def test_editor_page_is_served(server: LiveServer) -> None:
    answer = server.client.get("/")
    assert answer.status_code == 200
    parts = PageParts()
    parts.feed(answer.text)
    boot = [t for a, t in parts.scripts if a.get("type") == "application/json"]
    assert [json.loads(b) for b in boot] == [{"material_id": None}]
