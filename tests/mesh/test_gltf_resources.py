"""A glTF uploaded with its .bin (and textures): uris resolve only among the uploaded files, by exact name."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.ingest import load_upload
from ndfshade_core.mesh.upload import MeshOptions, from_parts

from . import meshbytes as mb

FACES = [[0, 1, 2]]


def _model(uri: str, images: list[dict] | None = None) -> tuple[bytes, bytes]:
    tree, blob = mb.gltf_tree(mb.TRIANGLE, FACES, buffer_uri=uri)
    if images is not None:
        tree["images"] = images
    return json.dumps(tree).encode(), blob


def _load(parts: list[tuple[str, bytes]]):
    return load_upload(from_parts(parts, MeshOptions()))


@pytest.mark.parametrize(
    "uri, name",
    [("model.bin", "model.bin"), ("my%20mesh.bin", "my mesh.bin"), ("buffers/model.bin", "buffers/model.bin")],
)
def test_buffer_found_by_exact_name(uri: str, name: str) -> None:
    model, blob = _model(uri)
    mesh, used = _load([("model.gltf", model), (name, blob), ("notes.txt", b"unused")])
    np.testing.assert_allclose(mesh.vertices, mb.TRIANGLE)
    assert used == (name,)


def test_names_are_relative_to_the_model_folder() -> None:
    model, blob = _model("model.bin")
    upload = from_parts(
        [("scan/model.gltf", model), ("scan/model.bin", blob), ("other/model.bin", b"x")], MeshOptions()
    )
    mesh, used = load_upload(upload)
    assert used == ("model.bin",) and len(mesh.faces) == 1
    assert upload.keeping(used).ignored(["scan/model.gltf", "scan/model.bin", "other/model.bin"]) == ["other/model.bin"]


def test_glb_buffer_uri_is_resolved_too() -> None:
    tree, blob = mb.gltf_tree(mb.TRIANGLE, FACES, buffer_uri="model.bin")
    mesh, used = _load([("model.glb", mb.glb(tree, None)), ("model.bin", blob)])
    assert used == ("model.bin",) and len(mesh.faces) == 1


def test_a_file_referenced_twice_is_used_once() -> None:
    tree, blob = mb.gltf_tree(mb.TRIANGLE, FACES, buffer_uri="model.bin")
    tree["buffers"].append(dict(tree["buffers"][0]))
    mesh, used = _load([("model.gltf", json.dumps(tree).encode()), ("model.bin", blob)])
    assert used == ("model.bin",) and len(mesh.faces) == 1


def test_textures_need_not_be_uploaded_and_are_never_read() -> None:
    model, blob = _model("model.bin", images=[{"uri": "textures/wood.png"}])
    mesh, used = _load([("model.gltf", model), ("model.bin", blob), ("textures/wood.png", b"not read")])
    assert used == ("model.bin",)
    assert _load([("model.gltf", model), ("model.bin", blob)])[1] == ("model.bin",)


def _refusal(parts: list[tuple[str, bytes]]) -> str:
    with pytest.raises(InputError) as caught:
        _load(parts)
    assert caught.value.field == "file"
    return caught.value.message


def test_a_missing_buffer_is_named() -> None:
    model, _ = _model("model.bin")
    message = _refusal([("model.gltf", model), ("other.bin", b"")])
    assert "buffers[0].uri" in message and "'model.bin'" in message and "not uploaded" in message


@pytest.mark.parametrize(
    "uri",
    [
        "../model.bin",
        "/model.bin",
        "file:///model.bin",
        "http://127.0.0.1:9/model.bin",
        "https://example.invalid/model.bin",
        "./model.bin",
        "sub/../model.bin",
        "model.bin?x=1",
        "model.bin#frag",
        "C:model.bin",
        "..%2Fmodel.bin",
        "%2Fmodel.bin",
        "sub%5Cmodel.bin",
        "model%00.bin",
    ],
)
def test_other_uris_stay_refused_even_when_the_file_is_uploaded(uri: str) -> None:
    model, blob = _model(uri)
    assert "external resource" in _refusal([("model.gltf", model), ("model.bin", blob)])


def test_image_uris_that_leave_the_upload_are_refused() -> None:
    model, blob = _model("model.bin", images=[{"uri": "../textures/wood.png"}])
    assert "images[0].uri" in _refusal([("model.gltf", model), ("model.bin", blob)])


@pytest.mark.parametrize(
    "name",
    [
        "../model.bin",
        "/etc/model.bin",
        "a//model.bin",
        "sub\\model.bin",
        "C:model.bin",
        "./model.bin",
        "model\x00.bin",
        "",
    ],
)
def test_unsafe_part_names_are_refused(name: str) -> None:
    model, blob = _model("model.bin")
    assert "not a plain relative name" in _refusal([("model.gltf", model), (name, blob)])


def test_two_parts_of_one_name_and_two_meshes_are_refused() -> None:
    model, blob = _model("model.bin")
    assert "two uploaded files are named 'model.bin'" in _refusal(
        [("model.gltf", model), ("model.bin", blob), ("model.bin", blob[::-1])]
    )
    assert "several mesh files" in _refusal([("model.gltf", model), ("copy.gltf", model), ("model.bin", blob)])
    assert "none of the uploaded files is a mesh" in _refusal([("model.bin", blob), ("notes.txt", b"x")])
    assert "archives" in _refusal([("model.gltf", model), ("model.zip", b"PK\x03\x04")])


def test_an_archive_posing_as_a_buffer_is_refused() -> None:
    model, _ = _model("model.bin")
    assert "archives" in _refusal([("model.gltf", model), ("model.bin", b"PK\x03\x04" + b"\0" * 64)])


def test_other_formats_use_no_uploaded_file() -> None:
    """An OBJ dropped with its .mtl and texture: the mesh loads, the others are left unread and unused."""
    upload = from_parts(
        [
            ("ball.obj", mb.obj(mb.TRIANGLE, [[1, 2, 3]], head="mtllib ball.mtl")),
            ("ball.mtl", b"newmtl m\nmap_Kd wood.png\n"),
            ("wood.png", b"not read"),
        ],
        MeshOptions(),
    )
    mesh, used = load_upload(upload)
    assert len(mesh.faces) == 1 and used == ()
    assert upload.keeping(used).ignored(["ball.obj", "ball.mtl", "wood.png"]) == ["ball.mtl", "wood.png"]
