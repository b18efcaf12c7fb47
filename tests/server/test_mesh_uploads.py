"""Against a live server: upload options, a glTF with its .bin, thumbnails on uploaded meshes, dead share links."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
import trimesh
import trimesh.exchange.gltf
from live_server import LiveServer
from PIL import Image

from ndfshade_core.material import parse_material
from ndfshade_core.mesh.ingest import load_upload
from ndfshade_core.mesh.upload import MeshOptions, MeshUpload
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import parse_scene

from .conftest import material_json
from .test_meshes import unpack
from .test_render import decode_image

BOX = trimesh.creation.box(extents=(1.0, 2.0, 4.0)).export(file_type="ply")


def post(server: LiveServer, files: list[tuple[str, bytes]], **fields: str):
    return server.client.post(
        "/api/meshes", files=[("file", (name, data, "application/octet-stream")) for name, data in files], data=fields
    )


def packed(server: LiveServer, mesh_id: str) -> tuple[dict, dict[str, np.ndarray], np.ndarray]:
    answer = server.client.get(f"/api/meshes/{mesh_id}?attributes=normal")
    assert answer.status_code == 200, answer.text
    return unpack(answer.content)


def test_options_change_the_mesh_and_its_id(server: LiveServer) -> None:
    plain = post(server, [("box.ply", BOX)]).json()
    options = {"up_axis": "z", "recenter": "true", "smooth_angle_deg": "30", "flip_normals": "true"}
    adjusted = post(server, [("box.ply", BOX)], **options)
    assert adjusted.status_code == 201, adjusted.text
    assert adjusted.json()["id"] != plain["id"] and adjusted.json()["vertex_count"] == 24
    assert post(server, [("again.ply", BOX)], **options).json()["id"] == adjusted.json()["id"]
    header, arrays, indices = packed(server, adjusted.json()["id"])
    extent = np.ptp(arrays["position"], axis=0)
    np.testing.assert_allclose(extent / extent.max(), [0.25, 1.0, 0.5], atol=1e-6)  # z-up box stood up
    assert header["bounds"]["radius"] == pytest.approx(1.0) and np.allclose(header["bounds"]["centre"], 0)
    centroids = arrays["position"][indices.reshape(-1, 3)].mean(axis=1)
    facing = (arrays["normal"][indices.reshape(-1, 3)[:, 0]] * centroids).sum(axis=1)
    assert (facing < 0).all()  # flipped: normals inwards


@pytest.mark.parametrize(
    "field, value",
    [
        ("up_axis", "x"),
        ("recenter", "maybe"),
        ("smooth_angle_deg", "190"),
        ("smooth_angle_deg", "abc"),
        ("flip_normals", "2"),
    ],
)
def test_bad_option_values_are_refused_naming_the_field(server: LiveServer, field: str, value: str) -> None:
    answer = post(server, [("box.ply", BOX)], **{field: value})
    assert answer.status_code == 400 and answer.json()["field"] == field, answer.text


def _gltf_with_bin(uri: str = "ball.bin") -> tuple[bytes, bytes]:
    """trimesh's glTF export of a sphere with its one buffer as the external file `uri`."""
    files = trimesh.exchange.gltf.export_gltf(trimesh.Scene(trimesh.creation.icosphere(2)), merge_buffers=True)
    tree = json.loads(files.pop("model.gltf"))
    [(name, blob)] = files.items()
    assert tree["buffers"][0]["uri"] == name
    tree["buffers"][0]["uri"] = uri
    return json.dumps(tree).encode(), blob


def test_gltf_with_its_bin_uploads_renders_and_thumbnails(server: LiveServer) -> None:
    model, blob = _gltf_with_bin()
    created = post(server, [("ball.gltf", model), ("ball.bin", blob), ("readme.txt", b"hello")])
    assert created.status_code == 201, created.text
    body = created.json()
    assert body["resources"] == ["ball.bin"] and body["ignored"] == ["readme.txt"] and body["face_count"] == 320
    _, arrays, _ = packed(server, body["id"])
    np.testing.assert_allclose(np.linalg.norm(arrays["position"], axis=1), 1.0, atol=1e-6)
    assert post(server, [("ball.gltf", model), ("ball.bin", blob)]).json()["id"] == body["id"]  # same content
    material = server.client.post("/api/materials", json=material_json("ggx")).json()["id"]
    thumbnail = server.client.get(f"/api/materials/{material}/thumbnail.png?size=64&mesh={body['id']}")
    assert thumbnail.status_code == 200 and thumbnail.headers["content-type"] == "image/png"
    image = np.asarray(Image.open(io.BytesIO(thumbnail.content)).convert("RGB"), float)
    background = image[0, 0]
    covered = np.abs(image - background).sum(axis=2) > 6
    assert 0.2 < covered.mean() < 0.9 and covered[32, 32]  # the ball, framed
    for query, status in ((f"mesh={'0' * 32}", 404), ("mesh=teapot", 400), ("mesh=ABC", 400)):
        refused = server.client.get(f"/api/materials/{material}/thumbnail.png?{query}")
        assert refused.status_code == status and refused.json()["field"] == "mesh", query


@pytest.mark.parametrize(
    "parts, message",
    [
        ([("ball.gltf", None)], "'ball.bin'"),  # missing part
        ([("ball.gltf", None), ("ball.bin", None), ("ball.bin", None)], "two uploaded files are named 'ball.bin'"),
        ([("ball.gltf", None), ("../ball.bin", None)], "not a plain relative name"),
        ([("ball.gltf", None), ("/tmp/ball.bin", None)], "not a plain relative name"),
        ([("ball.gltf", None), ("ball.bin", None), ("other.gltf", None)], "several mesh files"),
    ],
)
def test_hostile_multi_file_uploads_are_refused(server: LiveServer, parts, message: str) -> None:
    model, blob = _gltf_with_bin()
    files = [(name, model if name.endswith(".gltf") else blob) for name, _ in parts]
    answer = post(server, files)
    assert answer.status_code == 400 and answer.json()["field"] == "file" and message in answer.json()["error"]
    assert server.client.get("/healthz").status_code == 200


@pytest.mark.parametrize("uri", ["../ball.bin", "file:///ball.bin", "http://127.0.0.1:9/ball.bin", "/ball.bin"])
def test_uris_outside_the_upload_stay_refused(server: LiveServer, uri: str) -> None:
    model, blob = _gltf_with_bin(uri)
    answer = post(server, [("ball.gltf", model), ("ball.bin", blob)])
    assert answer.status_code == 400 and "external resource" in answer.json()["error"]


def test_a_dead_share_link_is_an_html_404_page(server: LiveServer) -> None:
    answer = server.client.get(f"/m/{'0' * 32}")
    assert answer.status_code == 404 and answer.headers["content-type"].startswith("text/html")
    assert "doesn't exist" in answer.text and 'href="/"' in answer.text
    assert server.client.get("/m/not-an-id").status_code == 400


def test_render_of_a_mesh_with_options_matches_the_core(server: LiveServer) -> None:
    mesh_id = post(server, [("box.ply", BOX)], up_axis="z", smooth_angle_deg="40").json()["id"]
    scene = {"width": 24, "height": 24, "mesh": {"id": mesh_id}, "camera": {"eye": [3, 4, 9]}}
    material = material_json("ggx")
    answer = server.client.post("/api/render", json={"scene": scene, "material": material, "tier": "reference"})
    assert answer.status_code == 200, answer.text
    expected = render(
        parse_scene(scene),
        parse_material(material),
        RenderOptions(tier="reference"),
        mesh=load_upload(MeshUpload("ply", BOX, MeshOptions(up_axis="z", smooth_angle_deg=40.0)))[0],
    )
    np.testing.assert_array_equal(decode_image(answer.content)[1], expected)
