"""Byte and triangle limits, checked before parsing where a header states the count.

"Before parsing" is shown by files whose header claims far more triangles than their tiny
body holds: a parser would fail on the body (or allocate for the claim); the refusal
names the claimed count and the limit instead.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.ingest import MeshLimits, load_mesh_bytes

from . import meshbytes as mb

SMALL = MeshLimits(max_triangles=100)
CLAIM = 10_000_000


def refused(data: bytes, kind: str, limits: MeshLimits) -> str:
    with pytest.raises(InputError) as caught:
        load_mesh_bytes(data, kind, limits)
    assert caught.value.field == "file"
    return caught.value.message


def test_defaults() -> None:
    limits = MeshLimits()
    assert limits.max_bytes == 64 * 1024 * 1024 and limits.max_triangles == 2_000_000
    assert limits.max_parts == 2000
    with pytest.raises(dataclasses.FrozenInstanceError):
        limits.max_bytes = 1  # type: ignore[misc]


@pytest.mark.parametrize("kind", mb.FORMATS)
def test_over_the_byte_limit(kind: str) -> None:
    data = mb.export(mb.sphere(), kind)
    limits = MeshLimits(max_bytes=len(data) - 1)
    assert refused(data, kind, limits) == f"the file is {len(data)} bytes; the limit is {len(data) - 1} bytes"
    assert len(load_mesh_bytes(data, kind, MeshLimits(max_bytes=len(data))).faces) == 320


def _glb_claiming(indices: int) -> bytes:
    tree, blob = mb.gltf_tree(mb.TRIANGLE, [[0, 1, 2]], buffer_uri=None, declared_indices=indices)
    return mb.glb(tree, blob)


HEADER_CLAIMS = {
    "ply-binary": ("ply", lambda: mb.ply_binary(mb.TRIANGLE, [[0, 1, 2]], declared_faces=CLAIM)),
    "ply-ascii": ("ply", lambda: mb.ply_ascii(mb.TRIANGLE, [[0, 1, 2]], declared_faces=CLAIM)),
    "stl-binary": ("stl", lambda: mb.stl_binary([mb.TRIANGLE], declared=CLAIM)),
    "off": ("off", lambda: mb.off(mb.TRIANGLE, [[0, 1, 2]], declared_faces=CLAIM)),
    "glb": ("glb", lambda: _glb_claiming(3 * CLAIM)),
    "gltf-instanced": ("gltf", lambda: mb.gltf(mb.TRIANGLE, [[0, 1, 2]], nodes=[{"mesh": 0}] * 101)),
}


@pytest.mark.parametrize("sample", sorted(HEADER_CLAIMS))
def test_triangle_claim_refused_before_parsing(sample: str) -> None:
    kind, make = HEADER_CLAIMS[sample]
    data = make()
    assert len(data) < 4000
    expected = 101 if sample == "gltf-instanced" else CLAIM
    assert refused(data, kind, SMALL) == f"the file declares {expected} triangles; the limit is 100"


def test_claims_within_the_limit_but_beyond_the_body_are_truncation() -> None:
    """The same tiny bodies under the default limit: the header check calls them truncated."""
    for kind, data in [
        ("ply", mb.ply_binary(mb.TRIANGLE, [[0, 1, 2]], declared_faces=1_000_000)),
        ("stl", mb.stl_binary([mb.TRIANGLE], declared=1_000_000)),
        ("off", mb.off(mb.TRIANGLE, [[0, 1, 2]], declared_faces=1_000_000)),
    ]:
        assert refused(data, kind, MeshLimits()).startswith("truncated")


def test_ply_vertex_claim_beyond_the_body_is_truncation() -> None:
    data = mb.ply_binary(mb.TRIANGLE, [[0, 1, 2]]).replace(b"element vertex 3", b"element vertex 99999999")
    assert "truncated PLY file: the header declares 99999999 vertices" in refused(data, "ply", MeshLimits())


def test_obj_face_lines_counted_before_parsing() -> None:
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    data = mb.obj(vertices, [[1, 2, 3]] * 101)
    assert refused(data, "obj", SMALL) == "the file declares 101 triangles; the limit is 100"


def test_ascii_stl_facets_counted_before_parsing() -> None:
    facet = b"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
    data = b"solid s\n" + facet * 101 + b"endsolid s\n"
    assert refused(data, "stl", SMALL) == "the file declares 101 triangles; the limit is 100"


def _ring(count: int) -> np.ndarray:
    angles = np.linspace(0, 2 * np.pi, count, endpoint=False)
    return np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=1)


def test_obj_polygons_counted_as_triangles_before_parsing() -> None:
    """Two 60-gons are 2 × 58 triangles; the OBJ check counts the index words of each `f` line."""
    data = mb.obj(_ring(60), [list(range(1, 61))] * 2)
    assert refused(data, "obj", SMALL) == "the file declares 116 triangles; the limit is 100"
    assert len(load_mesh_bytes(data, "obj", MeshLimits(max_triangles=116)).faces) == 116


def test_ascii_ply_polygons_counted_from_the_words() -> None:
    """Each index beyond a face's third is one more word and one more triangle: 2 × 60-gons = 116."""
    polygon = "60 " + " ".join(map(str, range(60)))
    data = (
        mb.ply_header("ascii", 60, 2)
        + ("\n".join(" ".join(map(str, v)) for v in _ring(60)) + "\n" + f"{polygon}\n{polygon}\n").encode()
    )
    assert refused(data, "ply", SMALL) == "the file declares 116 triangles; the limit is 100"
    assert len(load_mesh_bytes(data, "ply", MeshLimits(max_triangles=116)).faces) == 116


def test_polygons_checked_after_parsing() -> None:
    """An OFF header counts polygons, not triangles: the triangulated total is checked after the parse."""
    polygon = "60 " + " ".join(map(str, range(60)))
    data = (
        "OFF\n60 2 0\n" + "\n".join(" ".join(map(str, v)) for v in _ring(60)) + "\n" + f"{polygon}\n{polygon}\n"
    ).encode()
    assert refused(data, "off", SMALL) == "the mesh has 116 triangles; the limit is 100"
    assert len(load_mesh_bytes(data, "off", MeshLimits(max_triangles=116)).faces) == 116


def test_exactly_at_the_triangle_limit_loads() -> None:
    mesh = mb.sphere(1)  # 80 triangles
    for kind in ("ply", "stl", "glb"):
        assert len(load_mesh_bytes(mb.export(mesh, kind), kind, MeshLimits(max_triangles=80)).faces) == 80
        assert "limit is 79" in refused(mb.export(mesh, kind), kind, MeshLimits(max_triangles=79))


def test_binary_stl_with_a_wrong_count_is_malformed() -> None:
    data = mb.stl_binary([mb.TRIANGLE, mb.TRIANGLE + 1]) + b"\0" * 10
    assert "malformed binary STL: 2 triangles need 184 bytes, the file has 194" in refused(data, "stl", MeshLimits())


@pytest.mark.parametrize(
    "line, ending", [(b"f 1 2 3 4", b"\n"), (b"f\t1/1/1  2/2/2\t3/3/3 4/4/4 ", b"\r\n"), (b"f 1 2 3 4", b"")]
)
def test_obj_quads_counted_with_any_spacing(line: bytes, ending: bytes) -> None:
    square = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
    data = square + (line + b"\n") * 50 + line + ending  # 51 quads = 102 triangles
    assert refused(data, "obj", SMALL) == "the file declares 102 triangles; the limit is 100"
    assert len(load_mesh_bytes(data, "obj", MeshLimits(max_triangles=102)).faces) == 102


def test_binary_ply_polygons_counted_from_the_body_size() -> None:
    """Each index beyond a face's third is 4 more bytes and one more triangle: 2 × 60-gons = 116."""
    ring = _ring(60).astype("<f4").tobytes()
    polygon = bytes([60]) + np.arange(60, dtype="<i4").tobytes()
    data = mb.ply_header("binary_little_endian", 60, 2) + ring + polygon * 2
    assert refused(data, "ply", SMALL) == "the file declares 116 triangles; the limit is 100"
    assert len(load_mesh_bytes(data, "ply", MeshLimits(max_triangles=116)).faces) == 116


FEW_PARTS = MeshLimits(max_parts=10)


def test_gltf_scene_nodes_counted_before_parsing() -> None:
    nodes = [{"mesh": 0}] + [{"name": f"empty {i}"} for i in range(10)]
    assert (
        refused(mb.gltf(mb.TRIANGLE, [[0, 1, 2]], nodes=nodes), "gltf", FEW_PARTS)
        == "the file has 11 scene nodes; the limit is 10"
    )


def test_gltf_primitive_instances_counted_before_parsing() -> None:
    tree = json.loads(mb.gltf(mb.TRIANGLE, [[0, 1, 2]], nodes=[{"mesh": 0}] * 4))
    tree["meshes"][0]["primitives"] *= 3
    data = json.dumps(tree).encode()
    assert refused(data, "gltf", FEW_PARTS) == "the file has 12 mesh primitive instances; the limit is 10"
    assert len(load_mesh_bytes(data, "gltf", MeshLimits(max_parts=12)).faces) == 12


def _obj_with_materials(count: int) -> bytes:
    lines = []
    for i in range(count):
        lines += [
            f"usemtl m{i}",
            f"v {i} 0 0",
            f"v {i + 1} 0 0",
            f"v {i} 1 0",
            f"f {3 * i + 1} {3 * i + 2} {3 * i + 3}",
        ]
    return ("\n".join(lines) + "\n").encode()


def test_obj_material_switches_counted_before_parsing() -> None:
    """Each usemtl starts a part (trimesh's cost grows with their square)."""
    assert (
        refused(_obj_with_materials(11), "obj", FEW_PARTS)
        == "the file has 11 material switches (usemtl); the limit is 10"
    )
    assert len(load_mesh_bytes(_obj_with_materials(10), "obj", FEW_PARTS).faces) == 10
