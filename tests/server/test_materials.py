"""Materials over HTTP: exact round trip, content ids, images, limits and error answers; on each store
backend (a server of this module's own per backend)."""

from __future__ import annotations

import base64
import json
from collections.abc import Iterator

import httpx
import pytest
from live_server import LiveServer, start_server

from ndfshade_core.material import DATA_URI_PREFIX, parse_material

from .conftest import SMALL_LIMITS, material_json


@pytest.fixture(scope="module")
def server(store_env, tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    """The shared server's limits, over the store backend of `store_env`."""
    data_dir = tmp_path_factory.mktemp("materials")
    live = start_server(data_dir, store_env(data_dir), **SMALL_LIMITS)
    yield live
    live.stop()


def post(server: LiveServer, document: dict) -> httpx.Response:
    return server.client.post("/api/materials", json=document)


def test_store_then_fetch_is_exact(server: LiveServer) -> None:
    document = material_json("velvet", name="velvet test", kd=(0.1, 0.2, 0.3), shadowing=False)
    created = post(server, document)
    assert created.status_code in (200, 201), created.text
    body = created.json()
    assert body["url"] == f"/m/{body['id']}"
    fetched = server.client.get(f"/api/materials/{body['id']}")
    assert fetched.status_code == 200
    assert fetched.headers["content-type"] == "application/json"
    assert fetched.json() == document
    assert parse_material(fetched.json()) == parse_material(document)


def test_id_is_the_content_id_and_reposting_returns_it(server: LiveServer) -> None:
    document = material_json("ggx", name="same twice")
    first, second = post(server, document), post(server, document)
    assert first.json()["id"] == second.json()["id"] == parse_material(document).content_id()
    assert second.status_code == 200  # already stored: 200, not a second 201


def test_a_different_ndf_gets_a_different_id(server: LiveServer) -> None:
    one = post(server, material_json("beckmann", name="a")).json()["id"]
    other = post(server, material_json("cosine_power", name="a")).json()["id"]
    assert one != other


def test_ndf_png_is_the_uploaded_bytes(server: LiveServer) -> None:
    document = material_json("star", size=48)
    material_id = post(server, document).json()["id"]
    answer = server.client.get(f"/api/materials/{material_id}/ndf.png")
    assert answer.status_code == 200 and answer.headers["content-type"] == "image/png"
    assert answer.content == base64.b64decode(document["ndf"]["image"][len(DATA_URI_PREFIX) :])


@pytest.mark.parametrize(
    "path", ["/api/materials/{}", "/api/materials/{}/ndf.png", "/api/materials/{}/thumbnail.png", "/m/{}"]
)
def test_ids_are_checked_before_lookup(server: LiveServer, path: str) -> None:
    for bad in ("zz", "../../etc/passwd", "A" * 32, "0" * 31, "%2e%2e%2fstore.sqlite3"):
        answer = server.client.get(path.format(bad))
        assert answer.status_code in (400, 404), (bad, answer.status_code)
        assert "error" in answer.json()
    unknown = server.client.get(path.format("0" * 32))
    if path.startswith("/m/"):  # a share link is opened by people: an HTML page says it is dead
        assert unknown.status_code == 404 and "doesn't exist" in unknown.text
    else:
        assert unknown.status_code == 404 and unknown.json()["error"] == "no such material"


@pytest.mark.parametrize(
    "document, field",
    [
        ({"format": "ndfshade.material/9", "ndf": {"image": "x"}}, "format"),
        ({"format": "ndfshade.material/1"}, "ndf"),
        ({**material_json(), "ks": [1, 2]}, "ks"),
        ({**material_json(), "colour": 1}, "colour"),
        ({**material_json(), "ndf": {"image": "data:image/png;base64,!!!"}}, "ndf.image"),
        ({**material_json(), "ndf": {"image": "file:///etc/passwd"}}, "ndf.image"),
        ({**material_json(), "name": "n" * 201}, "name"),
        ({**material_json(), "specular_convention": "walter"}, "specular_convention"),
    ],
)
def test_bad_material_is_400_naming_the_field(server: LiveServer, document: dict, field: str) -> None:
    before = server.client.get("/healthz").json()
    answer = post(server, document)
    assert answer.status_code == 400, answer.text
    assert answer.json()["field"] == field
    assert server.client.get("/healthz").json()["status"] == before["status"] == "ok"


def post_text(server: LiveServer, content: bytes | str | object) -> httpx.Response:
    """POST a raw JSON body to /api/materials."""
    return server.client.post("/api/materials", content=content, headers={"content-type": "application/json"})


def test_nan_deep_nesting_and_long_arrays_are_refused(server: LiveServer) -> None:
    nan = json.dumps(material_json()).replace('"ka": [0.0', '"ka": [NaN')
    assert post_text(server, nan).json()["error"] == "NaN is not a valid JSON number"
    deep = post_text(server, "[" * 17 + "]" * 17)
    assert deep.status_code == 400 and "deeper than 16" in deep.json()["error"]
    very_deep = post_text(server, "[" * 100000 + "]" * 100000)
    assert very_deep.status_code == 400
    long = server.client.post("/api/materials", json={"format": "ndfshade.material/1", "ka": [0] * 10001})
    assert long.status_code == 400 and long.json()["field"] == "ka"
    assert post_text(server, b"\xff\xfe").status_code == 400


def test_over_limit_bodies_are_413_before_parsing(server: LiveServer) -> None:
    big = b"x" * (1024 * 1024 + 1)
    declared = post_text(server, big)
    assert declared.status_code == 413 and declared.json()["field"] == "body"
    streamed = post_text(server, iter([big[:500000], big[500000:]]))
    assert streamed.status_code == 413
    assert server.client.get("/healthz").status_code == 200


def ingest_jobs_done(server: LiveServer) -> int:
    """Ingest jobs answered so far: by the server's pool (SQLite), or on the database's queue (PostgreSQL)."""
    health = server.client.get("/healthz").json()
    return health["queue"]["jobs"]["ingest"].get("succeeded", 0) if "queue" in health else health["ingest"]["completed"]


def test_json_routes_refuse_other_media_types_with_415(server: LiveServer) -> None:
    """A form or text/plain POST (which any page may send cross-site without a preflight) is refused unread."""
    body = json.dumps(material_json()).encode()
    before = ingest_jobs_done(server)
    for content_type in ("text/plain", "application/x-www-form-urlencoded", "multipart/form-data; boundary=x", None):
        headers = {} if content_type is None else {"content-type": content_type}
        answer = server.client.post("/api/materials", content=body, headers=headers)
        assert answer.status_code == 415 and answer.json()["field"] == "content-type", content_type
    render = server.client.post("/api/render", content=b"{}", headers={"content-type": "text/plain"})
    assert render.status_code == 415
    assert post_text(server, body).status_code in (200, 201)  # the same bytes as JSON are accepted
    assert ingest_jobs_done(server) == before + 1


def test_over_limit_image_is_refused_before_decoding(server: LiveServer) -> None:
    document = material_json()
    document["ndf"]["image"] = DATA_URI_PREFIX + "A" * (400 * 1024)  # ≈ 300 KiB decoded, limit 256 KiB
    answer = post(server, document)
    assert answer.status_code == 400 and answer.json()["field"] == "ndf.image"
    assert "above the limit" in answer.json()["error"]


def test_every_answer_carries_a_csp(server: LiveServer) -> None:
    for path in ("/healthz", "/api/materials/" + "0" * 32, "/nope", "/", "/openapi.json"):
        csp = server.client.get(path).headers["content-security-policy"]
        assert "script-src 'self'" in csp and "'unsafe-inline'" not in csp
    docs = server.client.get("/docs")
    assert docs.status_code == 200 and "'sha256-" in docs.headers["content-security-policy"]


def test_openapi_documents_the_routes(server: LiveServer) -> None:
    schema = server.client.get("/openapi.json").json()
    for path in (
        "/healthz",
        "/api/materials",
        "/api/materials/{material_id}/thumbnail.png",
        "/api/meshes",
        "/api/meshes/{mesh_id}",
        "/api/builtin-meshes/{name}",
        "/api/render",
        "/m/{material_id}",
    ):
        assert path in schema["paths"], path
    assert server.client.get("/api/limits").json()["mesh_bytes"] == 2 * 1024 * 1024
