"""Mesh uploads in every format, packed buffers, builtin meshes, refusals, renders of uploads."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
import trimesh
import trimesh.exchange.gltf
from live_server import LiveServer

from ndfshade_core.material import parse_material
from ndfshade_core.mesh.ingest import load_mesh_bytes
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import parse_scene

from .conftest import material_json
from .test_render import decode_image

FORMATS = ("obj", "ply", "stl", "off", "glb", "gltf")


def mesh_file(file_type: str, mesh: trimesh.Trimesh | None = None) -> bytes:
    """A small mesh exported by trimesh in `file_type` (glTF with its buffer embedded)."""
    mesh = trimesh.creation.icosphere(subdivisions=2) if mesh is None else mesh
    if file_type == "gltf":
        return trimesh.exchange.gltf.export_gltf(trimesh.Scene(mesh), embed_buffers=True)["model.gltf"]
    data = mesh.export(file_type=file_type)
    return data.encode() if isinstance(data, str) else data


def upload(server: LiveServer, name: str, data: bytes):
    return server.client.post("/api/meshes", files={"file": (name, data, "application/octet-stream")})


def unpack(body: bytes) -> tuple[dict, dict[str, np.ndarray], np.ndarray]:
    """Decode the ndfshade.mesh/1 wire format: header, float32 attributes, uint32 indices."""
    length = int.from_bytes(body[:4], "little")
    header = json.loads(body[4 : 4 + length])
    payload = body[4 + length :]
    count = header["vertex_count"]
    arrays = {
        name: np.frombuffer(payload, "<f4", count * spec["components"], spec["offset"]).reshape(count, -1)
        for name, spec in header["attributes"].items()
    }
    indices = np.frombuffer(payload, "<u4", header["index_count"], header["indices"]["offset"])
    return header, arrays, indices


@pytest.mark.parametrize("file_type", FORMATS)
def test_upload_each_format_and_fetch_its_buffers(server: LiveServer, file_type: str) -> None:
    data = mesh_file(file_type)
    expected = trimesh.load(io.BytesIO(data), file_type=file_type, force="mesh")
    created = upload(server, f"ball.{file_type}", data)
    assert created.status_code in (200, 201), created.text
    body = created.json()
    assert len(body["id"]) == 32 and body["vertex_count"] == len(expected.vertices)
    answer = server.client.get(f"/api/meshes/{body['id']}?attributes=normal")
    assert answer.status_code == 200 and answer.headers["content-type"] == "application/octet-stream"
    header, arrays, indices = unpack(answer.content)
    assert header["format"] == "ndfshade.mesh/1"
    assert header["vertex_count"] == len(expected.vertices)
    assert header["index_count"] == 3 * len(expected.faces)
    assert set(arrays) == {"position", "normal"} and indices.max() < header["vertex_count"]
    np.testing.assert_allclose(np.sort(arrays["position"], axis=0), np.sort(expected.vertices, axis=0), atol=1e-6)


def test_reupload_returns_the_same_id(server: LiveServer) -> None:
    data = mesh_file("ply", trimesh.creation.box())
    first, second = upload(server, "box.ply", data), upload(server, "renamed.PLY", data)
    assert first.json()["id"] == second.json()["id"] and second.status_code == 200


@pytest.mark.parametrize(
    "name, data, status",
    [
        ("ball.xyz", b"solid x", 400),
        ("ball", b"solid x", 400),
        ("ball.zip", b"PK\x03\x04rest", 400),
        ("ball.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 99999999\nend_header\n", 400),
        ("ball.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", 400),  # no faces
        ("ball.stl", b"", 400),
        ("ball.ply", b"x" * (2 * 1024 * 1024 + 1), 413),
    ],
)
def test_bad_uploads_are_refused_with_a_message(server: LiveServer, name: str, data: bytes, status: int) -> None:
    answer = upload(server, name, data)
    assert answer.status_code == status, answer.text
    assert answer.json()["error"] and answer.json()["field"] in ("file", "body")
    assert server.client.get("/healthz").status_code == 200


def test_gltf_with_an_external_buffer_is_refused(server: LiveServer) -> None:
    document = json.loads(mesh_file("gltf"))
    document["buffers"][0]["uri"] = "file:///etc/passwd"
    answer = upload(server, "ball.gltf", json.dumps(document).encode())
    assert answer.status_code == 400 and answer.json()["field"] == "file"
    assert "external" in answer.json()["error"]


def test_attributes_and_ids_are_validated(server: LiveServer) -> None:
    mesh_id = upload(server, "ball.stl", mesh_file("stl")).json()["id"]
    assert server.client.get(f"/api/meshes/{mesh_id}?attributes=colour").json()["field"] == "attributes"
    no_uv = server.client.get(f"/api/meshes/{mesh_id}?attributes=normal,uv")  # STL has no UVs: left out, named
    assert no_uv.status_code == 200 and no_uv.headers["x-absent-attributes"] == "uv"
    assert set(unpack(no_uv.content)[1]) == {"position", "normal"}
    assert "x-absent-attributes" not in server.client.get(f"/api/meshes/{mesh_id}?attributes=normal").headers
    bad_axis = server.client.get(f"/api/meshes/{mesh_id}?attributes=tangent&tangent_axis=0,0,0")
    assert bad_axis.json()["field"] == "tangent_axis"
    assert server.client.get(f"/api/meshes/{'f' * 32}").status_code == 404
    assert server.client.get("/api/meshes/..%2F..%2Fetc").status_code in (400, 404)


def test_builtin_meshes_are_packed_with_their_parameters(server: LiveServer) -> None:
    answer = server.client.get("/api/builtin-meshes/sphere?subdivisions=2&attributes=normal,uv,tangent")
    assert answer.status_code == 200, answer.text
    header, arrays, indices = unpack(answer.content)
    assert header["vertex_count"] == 162 and set(arrays) == {"position", "normal", "uv", "tangent"}
    np.testing.assert_allclose(np.linalg.norm(arrays["position"], axis=1), 1.0, atol=1e-6)
    plane = unpack(server.client.get("/api/builtin-meshes/plane?segments=3").content)[0]
    assert plane["vertex_count"] == 16 and set(plane["attributes"]) == {"position"}
    for query, field in (
        ("/sphere?subdivisions=99", "mesh.subdivisions"),
        ("/sphere?segments=3", "segments"),
        ("/sphere?subdivisions=two", "subdivisions"),
        ("/teapot", "name"),
    ):
        refused = server.client.get(f"/api/builtin-meshes{query}")
        assert refused.status_code == 400 and refused.json()["field"] == field, query


def test_render_of_an_uploaded_mesh_matches_the_core(server: LiveServer) -> None:
    data = mesh_file("glb", trimesh.creation.torus(0.8, 0.3, major_sections=24, minor_sections=12))
    mesh_id = upload(server, "torus.glb", data).json()["id"]
    scene = {"width": 32, "height": 32, "mesh": {"id": mesh_id}}
    material = material_json("ggx")
    answer = server.client.post("/api/render", json={"scene": scene, "material": material, "tier": "reference"})
    assert answer.status_code == 200, answer.text
    _, pixels = decode_image(answer.content)
    expected = render(
        parse_scene(scene), parse_material(material), RenderOptions(tier="reference"), mesh=load_mesh_bytes(data, "glb")
    )
    np.testing.assert_array_equal(pixels, expected)
    gl = server.client.post("/api/render", json={"scene": scene, "material": material, "tier": "pixel"})
    assert gl.status_code == 200 and decode_image(gl.content)[1][..., 3].max() == 1.0
