"""Caching and security headers over HTTP: ETags and 304s, static revalidation, frame/opener/resource
policies, a hostile Host header, the public base URL, and /docs from local assets."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import httpx
from live_server import LiveServer, start_server

from .conftest import material_json

CONDITIONAL = 20


def stored(server: LiveServer, name: str) -> str:
    answer = server.client.post("/api/materials", json=material_json(name=name))
    assert answer.status_code in (200, 201), answer.text
    return answer.json()["id"]


def revalidated(server: LiveServer, path: str) -> tuple[httpx.Response, list[httpx.Response]]:
    """A GET, then CONDITIONAL conditional GETs naming its ETag."""
    first = server.client.get(path)
    assert first.status_code == 200, (path, first.text)
    tag = first.headers["etag"]
    return first, [server.client.get(path, headers={"if-none-match": tag}) for _ in range(CONDITIONAL)]


def test_content_addressed_answers_have_strong_etags_and_304(server: LiveServer) -> None:
    material_id = stored(server, "etag")
    mesh = server.client.post("/api/meshes", files={"file": ("t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")})
    paths = [
        f"/api/materials/{material_id}",
        f"/api/materials/{material_id}/ndf.png",
        f"/api/materials/{material_id}/thumbnail.png?size=48",
        f"/api/meshes/{mesh.json()['id']}",
        "/api/builtin-meshes/sphere?subdivisions=2",
    ]
    not_modified = total = 0
    for path in paths:
        first, again = revalidated(server, path)
        assert re.fullmatch(r'"[0-9a-f]{32}"', first.headers["etag"]), first.headers["etag"]  # strong
        immutable = "builtin" not in path
        assert ("immutable" in first.headers["cache-control"]) == immutable, (path, first.headers["cache-control"])
        for answer in again:
            assert answer.status_code == 304 and answer.content == b"", (path, answer.status_code)
            assert answer.headers["etag"] == first.headers["etag"]
        not_modified += sum(answer.status_code == 304 for answer in again)
        total += len(again)
    print(f"\nconditional GETs: {not_modified}/{total} answered 304")
    assert server.client.get(paths[2], headers={"if-none-match": '"other"'}).status_code == 200


def test_a_304_costs_no_render_and_unknown_ids_stay_404(server: LiveServer) -> None:
    material_id = stored(server, "no render")
    path = f"/api/materials/{material_id}/thumbnail.png?size=50"
    tag = server.client.get(path).headers["etag"]
    completed = server.client.get("/healthz").json()["workers"]["completed"]
    (server.data_dir / "cache").rename(server.data_dir / "cache-moved")  # a 304 must not need the cached bytes
    try:
        assert server.client.get(path, headers={"if-none-match": tag}).status_code == 304
    finally:
        (server.data_dir / "cache-moved").rename(server.data_dir / "cache")
    assert server.client.get("/healthz").json()["workers"]["completed"] == completed
    unknown = path.replace(material_id, "f" * 32)
    assert server.client.get(unknown, headers={"if-none-match": "*"}).status_code == 404


def test_static_files_are_revalidated(server: LiveServer) -> None:
    first = server.client.get("/static/index.html")
    assert first.status_code == 200 and first.headers["cache-control"] == "no-cache" and first.headers["etag"]
    again = server.client.get("/static/index.html", headers={"if-none-match": first.headers["etag"]})
    assert again.status_code == 304


def test_security_headers(server: LiveServer) -> None:
    material_id = stored(server, "headers")
    for path in ("/", f"/m/{material_id}", "/healthz", "/nope"):
        headers = server.client.get(path).headers
        assert headers["x-frame-options"] == "DENY" and "frame-ancestors 'none'" in headers["content-security-policy"]
        assert "camera=()" in headers["permissions-policy"]
        assert headers["cross-origin-opener-policy"] == "same-origin"
        assert headers["cross-origin-resource-policy"] == "same-origin"
    thumbnail = server.client.get(f"/api/materials/{material_id}/thumbnail.png?size=32")
    assert thumbnail.headers["cross-origin-resource-policy"] == "cross-origin"  # previews embed it elsewhere


def test_hostile_host_is_not_reflected(server: LiveServer) -> None:
    material_id = stored(server, "host")
    page = server.client.get(f"/m/{material_id}", headers={"host": "evil.example"})
    assert page.status_code == 200
    assert "evil.example" not in page.text
    assert f'content="{server.url}/m/{material_id}"' in page.text


def test_public_url_names_the_share_links(tmp_path: Path) -> None:
    live = start_server(tmp_path / "data")
    live.stop()
    live.env["NDFSHADE_PUBLIC_URL"] = "https://shade.example.org/"
    live.start()
    try:
        material_id = stored(live, "public")
        page = live.client.get(f"/m/{material_id}", headers={"host": "evil.example"}).text
        assert f'<meta property="og:url" content="https://shade.example.org/m/{material_id}">' in page
        assert f'content="https://shade.example.org/api/materials/{material_id}/thumbnail.png?' in page
        assert "evil.example" not in page
    finally:
        live.stop()


def test_bad_public_url_is_a_one_line_error(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "ndfshade_core.cli", "serve", "--data", str(tmp_path / "d")],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "NDFSHADE_PUBLIC_URL": "javascript:alert(1)"},
    )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "NDFSHADE_PUBLIC_URL" in lines[0]


def test_docs_use_only_local_assets(server: LiveServer) -> None:
    docs = server.client.get("/docs")
    assert docs.status_code == 200
    assert not re.search(r"""(src|href)=["']https?://""", docs.text), docs.text
    assert "http" not in docs.headers["content-security-policy"]
    for asset in re.findall(r"""(?:src|href)=["'](/docs/assets/[^"']+)""", docs.text):
        answer = server.client.get(asset)
        assert answer.status_code == 200 and len(answer.content) > 1000, asset
    assert "/docs/assets/swagger-ui-bundle.js" in docs.text
