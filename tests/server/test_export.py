"""GET /api/materials/{id}/export.glb: the stored material restored from the file, builtin and
uploaded meshes, caching, and bad input answered 4xx naming the field."""

from __future__ import annotations

import pygltflib
import pytest
from live_server import LiveServer, start_server

from ndfshade_core.exchange.glb import read_glb
from ndfshade_core.material import canonical_json

from .conftest import material_json
from .test_meshes import mesh_file, upload

EXPORT = "/api/materials/{}/export.glb"


def stored(server: LiveServer, **fields) -> str:
    answer = server.client.post("/api/materials", json=material_json("ggx", **fields))
    assert answer.status_code in (200, 201), answer.text
    return answer.json()["id"]


def test_export_restores_the_stored_material(server: LiveServer) -> None:
    material_id = stored(server, name="export me")
    answer = server.client.get(EXPORT.format(material_id), params={"mesh": "torus", "segments": "32", "rings": "12"})
    assert answer.status_code == 200, answer.text
    assert answer.headers["content-type"] == "model/gltf-binary"
    assert f'filename="{material_id}.glb"' in answer.headers["content-disposition"]
    restored = read_glb(answer.content)
    assert restored.content_id() == material_id
    assert canonical_json(restored.to_json()) == server.client.get(f"/api/materials/{material_id}").content
    gltf = pygltflib.GLTF2.load_from_bytes(answer.content)
    assert gltf.accessors[gltf.meshes[0].primitives[0].attributes.POSITION].count == 33 * 13
    again = server.client.get(
        EXPORT.format(material_id),
        params={"mesh": "torus", "segments": "32", "rings": "12"},
        headers={"if-none-match": answer.headers["etag"]},
    )
    assert again.status_code == 304


def test_export_on_an_uploaded_mesh(server: LiveServer) -> None:
    mesh_id = upload(server, "m.obj", mesh_file("obj")).json()["id"]
    answer = server.client.get(EXPORT.format(stored(server)), params={"mesh": mesh_id})
    assert answer.status_code == 200, answer.text
    gltf = pygltflib.GLTF2.load_from_bytes(answer.content)
    assert gltf.accessors[gltf.meshes[0].primitives[0].indices].count == 3 * 320  # icosphere(2)


@pytest.mark.parametrize(
    "material, params, status, field",
    [
        ("0" * 32, {}, 404, "id"),
        ("ABC", {}, 400, "material_id"),
        (None, {"mesh": "0" * 32}, 404, "mesh"),
        (None, {"mesh": "teapot"}, 400, "mesh"),
        (None, {"mesh": "../../etc/passwd"}, 400, "mesh"),
        (None, {"mesh": "sphere", "subdivisions": "abc"}, 400, "subdivisions"),
        (None, {"mesh": "sphere", "evil": "1"}, 400, "evil"),
        (None, {"mesh": "1" * 32, "subdivisions": "3"}, 400, "subdivisions"),
    ],
)
def test_bad_export_is_4xx_naming_the_field(server: LiveServer, material, params, status: int, field: str) -> None:
    answer = server.client.get(EXPORT.format(material or stored(server)), params=params)
    assert answer.status_code == status, answer.text
    assert answer.json()["field"] == field
    assert server.client.get("/healthz").status_code == 200


def test_mesh_over_the_triangle_limit_is_refused(tmp_path) -> None:
    server = start_server(tmp_path / "data", triangles="1000", workers="1")
    try:
        material_id = stored(server)
        over = server.client.get(EXPORT.format(material_id), params={"mesh": "sphere", "subdivisions": "3"})
        assert over.status_code == 400, over.text
        assert over.json()["field"] == "mesh" and "1280 triangles" in over.json()["error"]
        assert (
            server.client.get(EXPORT.format(material_id), params={"mesh": "sphere", "subdivisions": "2"}).status_code
            == 200
        )
    finally:
        server.stop()
