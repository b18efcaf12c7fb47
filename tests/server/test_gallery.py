"""The gallery and remix API over HTTP: keyset pages newest first that stay exact under concurrent
writes (on each store backend), the cursor and limit refused naming the field, lineage beside content ids (first parent
kept), oEmbed for share links, and framing allowed on /embed/* only."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from urllib.parse import quote

import pytest
from live_server import LiveServer, start_server

from ndfshade_server.pages.gallery import encode_cursor

from .conftest import material_json


@pytest.fixture(scope="module")
def fresh(store_env, tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    """A server of its own on each store backend, so the gallery holds exactly what these tests stored."""
    data_dir = tmp_path_factory.mktemp("gallery")
    live = start_server(data_dir, store_env(data_dir))
    yield live
    live.stop()


def store(server: LiveServer, name: str, parent: str | None = None, preset: str = "beckmann") -> str:
    answer = server.client.post(
        "/api/materials", json=material_json(preset, name=name), params={"parent": parent} if parent else None
    )
    assert answer.status_code in (200, 201), answer.text
    return answer.json()["id"]


def every_page(server: LiveServer, limit: int, between=lambda: None, path: str = "/api/materials") -> list[dict]:
    """All materials, page by page (`between()` runs before each next page)."""
    seen, cursor = [], None
    while True:
        answer = server.client.get(path, params={"limit": limit, **({"cursor": cursor} if cursor else {})})
        assert answer.status_code == 200, answer.text
        page = answer.json()
        assert len(page["materials"]) <= limit
        seen += page["materials"]
        cursor = page["next_cursor"]
        if cursor is None:
            return seen
        between()


def test_pages_list_every_material_once_newest_first(fresh: LiveServer) -> None:
    ids = [store(fresh, f"m{i}", preset="ggx") for i in range(9)]
    seen = every_page(fresh, 4)
    assert [m["id"] for m in seen][:9] == ids[::-1]
    created = [m["created"] for m in seen]
    assert created == sorted(created, reverse=True) and len(set(created)) == len(created)
    first = seen[0]
    assert first["name"] == "m8" and first["url"] == f"/m/{ids[-1]}"
    thumbnail = fresh.client.get(first["thumbnail_url"])
    assert thumbnail.status_code == 200 and thumbnail.headers["content-type"] == "image/png"
    last = fresh.client.get("/api/materials", params={"limit": 100}).json()
    assert last["next_cursor"] is None and len(last["materials"]) == len(seen)


def test_paging_is_stable_under_concurrent_writes(fresh: LiveServer) -> None:
    before = [m["id"] for m in every_page(fresh, 100)]
    before += [store(fresh, f"existing {i}") for i in range(25)]
    written: list[str] = []
    wrote = threading.Condition()
    stop = threading.Event()

    def write_forever() -> None:
        index = 0
        while not stop.is_set():
            material_id = store(fresh, f"concurrent {index}", preset="velvet")
            index += 1
            with wrote:
                written.append(material_id)
                wrote.notify_all()

    def wait_for_a_write() -> None:  # so every page is fetched after at least one more write
        with wrote:
            count = len(written)
            assert wrote.wait_for(lambda: len(written) > count, timeout=60)

    thread = threading.Thread(target=write_forever, daemon=True)
    thread.start()
    try:
        seen = [m["id"] for m in every_page(fresh, 3, wait_for_a_write)]
    finally:
        stop.set()
        thread.join(timeout=60)
    assert len(written) >= len(before) // 3
    assert len(seen) == len(set(seen)), "a material was listed twice"
    assert sorted(seen) == sorted(before), "a material was skipped, or a newer one slipped behind the cursor"
    newest = fresh.client.get("/api/materials", params={"limit": len(written)}).json()["materials"]
    assert [m["id"] for m in newest] == written[::-1]  # the concurrent writes sort first, in commit order


@pytest.mark.parametrize(
    "params, field",
    [
        ({"limit": "0"}, "limit"),
        ({"limit": "101"}, "limit"),
        ({"limit": "ten"}, "limit"),
        ({"limit": "-1"}, "limit"),
        ({"cursor": "x"}, "cursor"),
        ({"cursor": "!" * 32}, "cursor"),
        ({"cursor": "A" * 31}, "cursor"),
        ({"cursor": "_" * 32}, "cursor"),
        ({"cursor": "f" * 32}, "cursor"),
    ],
)
def test_bad_paging_is_400_naming_the_field(fresh: LiveServer, params: dict, field: str) -> None:
    answer = fresh.client.get("/api/materials", params=params)
    assert answer.status_code == 400 and answer.json()["field"] == field, answer.text


def test_a_cursor_from_the_future_is_refused(fresh: LiveServer) -> None:
    store(fresh, "now")
    newest = fresh.client.get("/api/materials", params={"limit": 1}).json()["materials"][0]
    issued = encode_cursor((newest["created"], newest["id"]))
    assert fresh.client.get("/api/materials", params={"cursor": issued}).status_code == 200
    for key in ((newest["created"] + 3600, "0" * 32), (newest["created"], "f" * 32)):
        answer = fresh.client.get("/api/materials", params={"cursor": encode_cursor(key)})
        assert answer.status_code == 400 and answer.json()["field"] == "cursor" and "future" in answer.json()["error"]


def test_remixes_record_their_parent_beside_the_content_id(fresh: LiveServer) -> None:
    original = store(fresh, "original")
    other = store(fresh, "other", preset="star")
    remix = store(fresh, "remix", parent=original, preset="silk")
    assert remix == store(fresh, "remix", preset="silk")  # the parent is not part of the content id
    assert store(fresh, "remix", parent=other, preset="silk") == remix  # shared again from elsewhere
    remixes = fresh.client.get(f"/api/materials/{original}/remixes").json()
    assert remixes["count"] == 1 and [m["id"] for m in remixes["materials"]] == [remix]
    assert remixes["materials"][0]["parent"] == {"id": original, "name": "original"}  # the first parent is kept
    assert fresh.client.get(f"/api/materials/{other}/remixes").json()["count"] == 0
    listed = {m["id"]: m for m in fresh.client.get("/api/materials", params={"limit": 100}).json()["materials"]}
    assert listed[original]["remixes"] == 1 and listed[remix]["parent"]["id"] == original
    assert listed[original]["parent"] is None
    page = fresh.client.get(f"/m/{remix}").text
    assert f'"parent": {{"id": "{original}", "name": "original"}}' in page


def test_a_bad_parent_is_refused_and_nothing_is_stored(fresh: LiveServer) -> None:
    total = len(every_page(fresh, 100))
    for parent, status in (("0" * 32, 404), ("zz", 400), ("A" * 32, 400)):
        answer = fresh.client.post(
            "/api/materials", json=material_json("velvet", name="orphan"), params={"parent": parent}
        )
        assert answer.status_code == status and answer.json()["field"] == "parent", answer.text
    assert len(every_page(fresh, 100)) == total
    assert fresh.client.get("/api/materials/" + "0" * 32 + "/remixes").status_code == 404


def test_oembed_answers_share_links_with_the_embed_iframe(fresh: LiveServer) -> None:
    material_id = store(fresh, 'name "quoted" <b>')
    share = f"{fresh.url}/m/{material_id}"
    answer = fresh.client.get("/oembed", params={"url": share, "format": "json"})
    assert answer.status_code == 200 and answer.headers["access-control-allow-origin"] == "*"
    body = answer.json()
    assert body["version"] == "1.0" and body["type"] == "rich" and body["title"] == 'name "quoted" <b>'
    assert (body["width"], body["height"]) == (480, 360)
    assert f'<iframe src="{fresh.url}/embed/{material_id}" width="480" height="360"' in body["html"]
    assert "&quot;quoted&quot; &lt;b&gt;" in body["html"]
    assert fresh.client.get(body["thumbnail_url"]).status_code == 200
    small = fresh.client.get("/oembed", params={"url": share, "maxwidth": 240, "maxheight": 400}).json()
    assert (small["width"], small["height"]) == (240, 180) and 'width="240" height="180"' in small["html"]
    tall = fresh.client.get("/oembed", params={"url": share, "maxheight": 90}).json()
    assert (tall["width"], tall["height"]) == (120, 90) and tall["thumbnail_width"] == 90
    view = fresh.client.get("/oembed", params={"url": share + "#view=%7B%22a%22%3A1%7D"}).json()
    assert f'src="{fresh.url}/embed/{material_id}#view=%7B%22a%22%3A1%7D"' in view["html"]
    page = fresh.client.get(f"/m/{material_id}").text
    discovery = f'href="{fresh.url}/oembed?url={quote(share, safe="")}&amp;format=json"'
    assert 'type="application/json+oembed"' in page and discovery in page


@pytest.mark.parametrize(
    "url, field, status",
    [
        ("https://evil.example/m/{id}", "url", 400),
        ("{base}/m/{id}?x=1", "url", 400),
        ("{base}/embed/{id}", "url", 400),
        ("{base}/m/{id}#<script>", "url", 400),
        ("{base}/m/" + "0" * 32, "url", 404),
        ("not a url", "url", 400),
        ("{scheme}://user@{netloc}/m/{id}", "url", 400),
        ("{base}:99999/m/{id}", "url", 400),
        ("javascript:alert(1)", "url", 400),
    ],
)
def test_oembed_refuses_urls_that_are_not_our_share_links(fresh: LiveServer, url: str, field: str, status: int) -> None:
    material_id = store(fresh, "target")
    scheme, netloc = fresh.url.split("://")
    answer = fresh.client.get(
        "/oembed", params={"url": url.format(base=fresh.url, id=material_id, scheme=scheme, netloc=netloc)}
    )
    assert answer.status_code == status and answer.json()["field"] == field, answer.text


@pytest.mark.parametrize(
    "params, field",
    [({"format": "xml"}, "format"), ({"maxwidth": "0"}, "maxwidth"), ({"maxheight": "wide"}, "maxheight"), ({}, "url")],
)
def test_oembed_bad_parameters_name_the_field(fresh: LiveServer, params: dict, field: str) -> None:
    if field != "url":
        params = {"url": f"{fresh.url}/m/{store(fresh, 'p')}", **params}
    answer = fresh.client.get("/oembed", params=params)
    assert answer.status_code == 400 and answer.json()["field"] == field, answer.text


def test_only_the_embed_viewer_may_be_framed(fresh: LiveServer) -> None:
    material_id = store(fresh, "framed")
    embed = fresh.client.get(f"/embed/{material_id}")
    assert embed.status_code == 200 and 'id="ndfshade-boot"' in embed.text
    assert "frame-ancestors *" in embed.headers["content-security-policy"]
    assert "x-frame-options" not in embed.headers
    assert "script-src 'self'" in embed.headers["content-security-policy"]
    for path in (
        f"/m/{material_id}",
        "/gallery",
        "/",
        "/oembed",
        f"/api/materials/{material_id}",
        "/static/embed.html",
    ):
        headers = fresh.client.get(path).headers
        assert headers["x-frame-options"] == "DENY", path
        assert "frame-ancestors 'none'" in headers["content-security-policy"], path
    missing = fresh.client.get("/embed/" + "0" * 32)
    assert missing.status_code == 404 and "doesn't exist" in missing.text
    assert fresh.client.get("/embed/nothex").status_code == 400


def test_oembed_names_the_public_url_and_accepts_only_its_links(tmp_path) -> None:
    public = "https://shade.example.org"
    live = start_server(tmp_path / "data", public_url=public)
    try:
        material_id = store(live, "public")
        body = live.client.get("/oembed", params={"url": f"{public}/m/{material_id}"}).json()
        assert body["html"].startswith(f'<iframe src="{public}/embed/{material_id}"')
        assert body["provider_url"] == f"{public}/" and body["thumbnail_url"].startswith(f"{public}/api/")
        reached = live.client.get("/oembed", params={"url": f"{live.url}/m/{material_id}"})
        assert reached.status_code == 400 and reached.json()["field"] == "url"
        assert f'href="{public}/oembed?url=' in live.client.get(f"/m/{material_id}").text
    finally:
        live.stop()
