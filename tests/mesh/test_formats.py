"""Every supported format loads from bytes into MeshData that agrees with trimesh."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
import trimesh

from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.mesh.data import MeshData
from ndfshade_core.mesh.ingest import load_mesh_bytes, load_mesh_file
from ndfshade_core.scene import MeshSpec

from . import meshbytes as mb

SAMPLES = {
    "obj": lambda: mb.export(mb.sphere(), "obj"),
    "ply-binary": lambda: mb.export(mb.sphere(), "ply"),
    "ply-ascii": lambda: mb.export(mb.sphere(), "ply", encoding="ascii"),
    "stl-binary": lambda: mb.export(mb.sphere(), "stl"),
    "stl-ascii": lambda: mb.export(mb.sphere(), "stl_ascii"),
    "off": lambda: mb.export(mb.sphere(), "off"),
    "glb": lambda: mb.export(mb.sphere(), "glb"),
    "gltf": lambda: mb.export(mb.sphere(), "gltf"),
}


def _kind(sample: str) -> str:
    return sample.split("-")[0]


def _check_mesh_data(mesh: MeshData) -> None:
    assert mesh.vertices.dtype == np.float64 and mesh.vertices.shape[1] == 3
    assert mesh.normals.dtype == np.float64 and mesh.normals.shape == mesh.vertices.shape
    assert mesh.faces.dtype == np.int64 and mesh.faces.shape[1] == 3
    assert mesh.faces.min() >= 0 and mesh.faces.max() < len(mesh.vertices)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize("sample", sorted(SAMPLES))
def test_format_loads_like_trimesh(sample: str) -> None:
    data = SAMPLES[sample]()
    if sample == "stl-ascii":
        assert data.startswith(b"solid")
    mesh = load_mesh_bytes(data, _kind(sample))
    reference = trimesh.load(io.BytesIO(data), file_type=_kind(sample), force="mesh")
    _check_mesh_data(mesh)
    assert len(mesh.vertices) == len(reference.vertices)
    assert len(mesh.faces) == len(reference.faces)
    np.testing.assert_allclose(np.sort(mesh.vertices, axis=0), np.sort(reference.vertices, axis=0), atol=1e-6)
    # A unit icosphere: smooth normals point outwards, close to the radial direction.
    assert np.einsum("ij,ij->i", mesh.normals, mesh.vertices).min() > 0.95


def test_stl_corners_merge_into_a_smooth_surface() -> None:
    """Binary STL stores three corners per triangle; shared corners become one vertex."""
    source = mb.sphere()
    mesh = load_mesh_bytes(mb.export(source, "stl"), "stl")
    assert len(mesh.vertices) == len(source.vertices)
    # Smooth, not faceted: every vertex normal is close to radial (a face normal is up to ~10° off).
    assert (
        np.einsum("ij,ij->i", mesh.normals, mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)).min()
        > 0.999
    )


def test_file_normals_are_kept_and_normalized() -> None:
    vertices = mb.TRIANGLE
    normals = np.array([[0, 0, 2.0], [0, 0.6, 0.8], [0.6, 0, 0.8]])  # first not unit length
    lines = [f"v {' '.join(map(str, v))}" for v in vertices] + [f"vn {' '.join(map(str, n))}" for n in normals]
    data = ("\n".join(lines) + "\nf 1//1 2//2 3//3\n").encode()
    mesh = load_mesh_bytes(data, "obj")
    np.testing.assert_allclose(mesh.normals, normals / np.linalg.norm(normals, axis=1, keepdims=True), atol=1e-12)


def test_missing_normals_are_area_weighted() -> None:
    """Two faces at a shared vertex: a big one along +z and a small one along +x."""
    vertices = np.array([[0, 0, 0], [4, 0, 0], [0, 4, 0], [0, 0, -1], [0, 1, 0.0]])
    faces = np.array([[0, 1, 2], [0, 3, 4]])  # areas 8 (+z) and 0.5 (+x)
    mesh = load_mesh_bytes(mb.ply_binary(vertices, faces), "ply")
    expected = np.array([0.5 * 2, 0, 8.0 * 2])  # cross products are twice the areas
    np.testing.assert_allclose(mesh.normals[0], expected / np.linalg.norm(expected), atol=1e-7)


@pytest.mark.parametrize("kind", ["obj", "ply", "glb"])
def test_uvs_are_kept(kind: str) -> None:
    source = mb.sphere(uv=True)
    mesh = load_mesh_bytes(mb.export(source, kind), kind)
    reference = trimesh.load(io.BytesIO(mb.export(source, kind)), file_type=kind, force="mesh", process=False)
    assert mesh.uvs is not None and mesh.uvs.shape == (len(mesh.vertices), 2)
    assert mesh.uvs.dtype == np.float64
    np.testing.assert_allclose(np.sort(mesh.uvs, axis=0), np.sort(reference.visual.uv, axis=0), atol=1e-6)


def test_mesh_without_uvs_has_none() -> None:
    assert load_mesh_bytes(mb.export(mb.sphere(), "off"), "off").uvs is None


def test_scale_is_not_changed() -> None:
    vertices = mb.TRIANGLE * 1000.0 + [5e3, -2e3, 7.0]
    mesh = load_mesh_bytes(mb.ply_binary(vertices, [[0, 1, 2]]), "ply")
    np.testing.assert_allclose(mesh.vertices, vertices, rtol=1e-7)


def test_polygons_are_triangulated() -> None:
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    assert len(load_mesh_bytes(mb.obj(quad, [[1, 2, 3, 4]]), "obj").faces) == 2


def test_gltf_nodes_are_baked_with_their_transforms() -> None:
    nodes = [
        {"mesh": 0, "translation": [5.0, 0.0, 0.0], "scale": [2.0, 2.0, 2.0]},
        {"mesh": 0, "translation": [0.0, -3.0, 0.0]},
    ]
    mesh = load_mesh_bytes(mb.gltf(mb.TRIANGLE, [[0, 1, 2]], nodes=nodes), "gltf")
    assert len(mesh.faces) == 2
    expected = np.concatenate([mb.TRIANGLE * 2 + [5, 0, 0], mb.TRIANGLE + [0, -3, 0]])
    np.testing.assert_allclose(np.sort(mesh.vertices, axis=0), np.sort(expected, axis=0), atol=1e-6)
    np.testing.assert_allclose(mesh.normals, np.tile([0, 0, 1.0], (6, 1)), atol=1e-12)


def test_mirroring_node_keeps_winding_and_normals_consistent() -> None:
    """A mirror (det < 0) flips the winding; faces are reversed so they still face their normals."""
    normals = np.tile([0, 0, 1.0], (3, 1))
    for given in (None, normals):
        data = mb.gltf(mb.TRIANGLE, [[0, 1, 2]], normals=given, nodes=[{"mesh": 0, "scale": [-1.0, 1.0, 1.0]}])
        mesh = load_mesh_bytes(data, "gltf")
        p0, p1, p2 = mesh.vertices[mesh.faces[0]]
        winding = np.cross(p1 - p0, p2 - p0)
        assert winding[2] > 0
        np.testing.assert_allclose(mesh.normals, normals, atol=1e-12)


def test_embedded_gltf_buffer_loads() -> None:
    data = mb.gltf(mb.TRIANGLE, [[0, 1, 2]])
    assert json.loads(data)["buffers"][0]["uri"].startswith("data:")
    mesh = load_mesh_bytes(data, "gltf")
    np.testing.assert_allclose(mesh.vertices, mb.TRIANGLE)


def test_glb_with_binary_chunk_loads() -> None:
    tree, blob = mb.gltf_tree(mb.TRIANGLE, [[0, 1, 2]], buffer_uri=None)
    mesh = load_mesh_bytes(mb.glb(tree, blob), "glb")
    np.testing.assert_allclose(mesh.vertices, mb.TRIANGLE)


def test_file_type_is_case_and_dot_insensitive() -> None:
    data = mb.export(mb.sphere(), "ply")
    assert len(load_mesh_bytes(data, ".PLY").faces) == len(load_mesh_bytes(data, "ply").faces)


def test_load_mesh_file_takes_the_type_from_the_suffix(tmp_path) -> None:
    path = tmp_path / "ball.Off"
    path.write_bytes(mb.export(mb.sphere(), "off"))
    assert len(load_mesh_file(path).faces) == 320


def test_scene_mesh_path_goes_through_ingest(tmp_path) -> None:
    path = tmp_path / "ball.stl"
    path.write_bytes(mb.export(mb.sphere(), "stl"))
    mesh = build_mesh(MeshSpec(builtin=None, parameters=(), path=path))
    assert len(mesh.vertices) == 162


def test_ply_with_an_empty_per_face_list_and_crlf_lines() -> None:
    """Only the vertex index list needs three entries; CRLF header lines are PLY too."""
    header = (
        mb.ply_header("binary_little_endian", 3, 1)
        .replace(b"end_header\n", b"property list uchar int material_ids\nend_header\n")
        .replace(b"\n", b"\r\n")
    )
    body = np.asarray(mb.TRIANGLE, "<f4").tobytes() + bytes([3]) + np.array([0, 1, 2], "<i4").tobytes() + b"\0"
    mesh = load_mesh_bytes(header + body, "ply")
    assert len(mesh.faces) == 1


def test_memoryview_input_is_accepted() -> None:
    assert len(load_mesh_bytes(memoryview(mb.export(mb.sphere(), "ply")), "ply").faces) == 320
