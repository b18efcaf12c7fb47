"""Each kind of malformed or hostile mesh file gets its own clear InputError (field "file")."""

from __future__ import annotations

import gzip
import io
import json
import zipfile

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.ingest import MeshLimits, load_mesh_bytes, load_mesh_file

from . import meshbytes as mb

TRI = mb.TRIANGLE


def refused(data: bytes, file_type: str, limits: MeshLimits = MeshLimits()) -> str:
    """The message of the InputError that loading raises (its field must be "file")."""
    with pytest.raises(InputError) as caught:
        load_mesh_bytes(data, file_type, limits)
    assert caught.value.field == "file"
    assert "\n" not in caught.value.message
    return caught.value.message


@pytest.mark.parametrize("kind", mb.FORMATS)
def test_empty_file(kind: str) -> None:
    assert refused(b"", kind) == "the file is empty"


@pytest.mark.parametrize("file_type", ["fbx", "", "exe", "ply2", "3ds"])
def test_unknown_type(file_type: str) -> None:
    assert "unsupported mesh format" in refused(b"v 0 0 0\n", file_type)


def _zip(name: str, data: bytes) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as archive:
        archive.writestr(name, data)
    return out.getvalue()


@pytest.mark.parametrize("declared", ["obj", "zip", "tar.gz"])
def test_zip_archive_refused(declared: str) -> None:
    assert "archives" in refused(_zip("ball.obj", mb.export(mb.sphere(), "obj")), declared)


def test_gzip_compressed_mesh_refused() -> None:
    assert "archives are not accepted (this is gzip data)" in refused(
        gzip.compress(mb.export(mb.sphere(), "ply")), "ply"
    )


def test_truncated_binary_ply() -> None:
    data = mb.ply_binary(TRI, [[0, 1, 2]])
    assert "truncated PLY file" in refused(data[:-5], "ply")


def test_truncated_ascii_ply_declaring_more_faces() -> None:
    message = refused(mb.ply_ascii(TRI, [[0, 1, 2]], declared_faces=2), "ply")
    assert "truncated PLY file: the header declares 3 vertices and 2 faces (at least 17 numbers)" in message


def test_truncated_ascii_ply_cut_mid_face() -> None:
    assert "but only 12 numbers follow" in refused(mb.ply_ascii(TRI, [[0, 1, 2]])[:-3], "ply")


def test_truncated_off() -> None:
    assert "truncated or malformed OFF file" in refused(mb.off(TRI, [[0, 1, 2]], declared_faces=3), "off")


def test_truncated_binary_stl() -> None:
    data = mb.stl_binary([TRI, TRI + 1])
    assert "truncated binary STL file" in refused(data[:-20], "stl")


def test_truncated_glb() -> None:
    tree, blob = mb.gltf_tree(TRI, [[0, 1, 2]], buffer_uri=None)
    assert "truncated GLB file" in refused(mb.glb(tree, blob)[:-8], "glb")


@pytest.mark.parametrize(
    "kind, data, expected",
    [
        ("ply", b"solid x\nendsolid\n", "not a PLY file"),
        ("ply", b"ply\nformat ascii 1.0\nelement vertex 3\n", "no end_header"),
        ("ply", b"ply\nelement vertex 3\nproperty float x\nend_header\n0\n0\n0\n", "no 'format"),
        ("ply", b"ply\nformat ascii 1.0\nelement vertex three\nend_header\n", "not a whole number"),
        (
            "ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty quaternion x\nend_header\n",
            "malformed PLY header",
        ),
        ("off", b"OBJ\n3 1 0\n", "not an OFF file"),
        ("off", b"OFF\n3\n", "no vertex and face counts"),
        ("stl", b"tiny", "shorter than a binary STL header"),
        ("glb", b"glTX" + bytes(30), "not a GLB file"),
        ("gltf", b'{"asset": ', "malformed glTF JSON"),
        ("gltf", b"[1, 2]", "top level must be an object"),
        ("gltf", b"[" * 100000 + b"]" * 100000, "malformed glTF JSON"),
    ],
)
def test_not_the_declared_format(kind: str, data: bytes, expected: str) -> None:
    assert expected in refused(data, kind)


def test_glb_version_1_refused() -> None:
    tree, blob = mb.gltf_tree(TRI, [[0, 1, 2]], buffer_uri=None)
    data = bytearray(mb.glb(tree, blob))
    data[4:8] = (1).to_bytes(4, "little")
    assert "unsupported GLB version 1" in refused(bytes(data), "glb")


def test_glb_buffer_without_binary_chunk() -> None:
    tree, _ = mb.gltf_tree(TRI, [[0, 1, 2]], buffer_uri=None)
    assert "has no uri and is not the GLB binary chunk" in refused(mb.glb(tree, None), "glb")


def test_gltf_that_trimesh_cannot_read() -> None:
    tree = json.loads(mb.gltf(TRI, [[0, 1, 2]]))
    tree["meshes"][0]["primitives"][0]["indices"] = 7  # no such accessor
    assert refused(json.dumps(tree).encode(), "gltf").startswith("could not read the GLTF file")


@pytest.mark.parametrize(
    "kind, make",
    [
        ("obj", lambda v: mb.obj(v, [[1, 2, 3]])),
        ("ply", lambda v: mb.ply_binary(v, [[0, 1, 2]])),
        ("off", lambda v: mb.off(v, [[0, 1, 2]])),
        ("glb", lambda v: mb.glb(*mb.gltf_tree(v, [[0, 1, 2]], buffer_uri=None))),
    ],
)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_vertex(kind: str, make, bad: float) -> None:
    vertices = TRI.copy()
    vertices[1, 2] = bad
    assert refused(make(vertices), kind) == "vertex 1 has a non-finite coordinate (NaN or infinity)"


@pytest.mark.parametrize(
    "kind, make",
    [
        ("obj", lambda v: mb.obj(v, [[1, 2, 3]])),
        ("ply", lambda v: mb.ply_ascii(v, [[0, 1, 2]])),
    ],
)
def test_overflowing_vertex(kind: str, make) -> None:
    vertices = TRI.copy()
    vertices[2, 0] = -3e20
    assert refused(make(vertices), kind) == "vertex 2 has a coordinate of magnitude 3e+20; the limit is 1e+15"


def test_out_of_range_index_obj() -> None:
    assert "out of range" in refused(mb.obj(TRI, [[1, 2, 9]]), "obj")


def test_out_of_range_negative_index_obj() -> None:
    assert "out of range" in refused(mb.obj(TRI, [[1, 2, -9]]), "obj")


VERTICES_OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"


@pytest.mark.parametrize(
    "face",
    [b"f 0 1 2", b"f 1 2 -0", b"f 1 2 00", b"f 1/0 2/1 3/1", b"f 1//0 2//1 3//1", b"f\t1 2 0\r", b"f 1 2 0 # note"],
)
def test_zero_index_obj(face: bytes) -> None:
    message = refused(VERTICES_OBJ + face + b"\n", "obj")
    assert message == "invalid OBJ face index 0 (OBJ indices start at 1)"


@pytest.mark.parametrize("face", [b"f 1 2 3", b"f 1/1 2/1 3/1", b"f -3 -2 -1", b"f 1//1 2//1 3//1"])
def test_obj_faces_without_zero_index_load(face: bytes) -> None:
    """Zeros in vertex lines (and 0-free faces) are not mistaken for a face index 0."""
    assert len(load_mesh_bytes(VERTICES_OBJ + face + b"\n", "obj").faces) == 1


@pytest.mark.parametrize("index", [7, -2])
def test_out_of_range_index_ply(index: int) -> None:
    message = refused(mb.ply_binary(TRI, [[0, 1, index]]), "ply")
    assert message == f"face 0 refers to vertex {index}, out of range for a mesh of 3 vertices"


def test_out_of_range_index_off() -> None:
    assert "range" in refused(mb.off(TRI, [[0, 1, 5]]), "off")


def test_out_of_range_index_gltf() -> None:
    assert "out of range for a mesh of 3 vertices" in refused(mb.gltf(TRI, [[0, 1, 3]]), "gltf")


NO_FACES = {
    "obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\n",
    "ply": b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    b"end_header\n0 0 0\n1 0 0\n0 1 0\n",
    "off": b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n",
    "stl": b"solid empty\nendsolid empty\n",
}


@pytest.mark.parametrize("kind", sorted(NO_FACES))
def test_no_faces(kind: str) -> None:
    assert "contains no triangles" in refused(NO_FACES[kind], kind)


def test_obj_of_garbage_has_no_faces() -> None:
    assert "contains no triangles" in refused(b"\x00\x01garbage\xff\n" * 10, "obj")


@pytest.mark.parametrize(
    "kind, make",
    [
        ("obj", lambda v, f: mb.obj(v, f + 1)),
        ("ply", lambda v, f: mb.ply_binary(v, f)),
        ("stl", lambda v, f: mb.stl_binary(v[f])),
    ],
)
def test_only_degenerate_faces(kind: str, make) -> None:
    collinear = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [0.1, 0.3, 0.7]])
    faces = np.array([[0, 1, 2], [3, 3, 1], [1, 1, 1]])  # collinear, repeated index, single point
    assert refused(make(collinear, faces), kind) == "all 3 faces are degenerate (zero area)"


def test_degenerate_faces_are_dropped_beside_good_ones() -> None:
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 2, 2.0]])
    mesh = load_mesh_bytes(mb.ply_binary(vertices, [[0, 1, 2], [3, 3, 0]]), "ply")
    assert len(mesh.faces) == 1 and len(mesh.vertices) == 3


def test_non_finite_uv() -> None:
    data = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt nan 0\nvt 0 1\nf 1/1 2/2 3/3\n"
    assert "non-finite texture coordinate" in refused(data, "obj")


def test_load_mesh_file_refuses_directories_and_missing_files(tmp_path) -> None:
    folder = tmp_path / "folder.obj"
    folder.mkdir()
    for path in (folder, tmp_path / "missing.ply"):
        with pytest.raises(InputError) as caught:
            load_mesh_file(path)
        assert caught.value.field == "file"


def test_load_mesh_file_checks_the_size_before_reading(tmp_path) -> None:
    path = tmp_path / "huge.ply"
    with open(path, "wb") as handle:
        handle.truncate(65 * 1024 * 1024)  # sparse: nothing to read, but too large
    with pytest.raises(InputError, match="the limit is 67108864 bytes"):
        load_mesh_file(path)
