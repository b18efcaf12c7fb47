"""Upload options: read from form strings, part of the content id, applied to the parsed mesh."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.cache import mesh_id
from ndfshade_core.mesh.data import MeshData
from ndfshade_core.mesh.ingest import load_upload
from ndfshade_core.mesh.smooth import smooth_by_angle
from ndfshade_core.mesh.upload import BUNDLE_TYPE, MeshOptions, MeshUpload, from_stored, parse_options

from . import meshbytes as mb


@pytest.mark.parametrize(
    "name, value",
    [
        ("up_axis", "x"),
        ("up_axis", "-z"),
        ("recenter", "yes"),
        ("flip_normals", "1"),
        ("smooth_angle_deg", "181"),
        ("smooth_angle_deg", "-1"),
        ("smooth_angle_deg", "nan"),
        ("smooth_angle_deg", "thirty"),
    ],
)
def test_bad_option_values_name_their_field(name: str, value: str) -> None:
    with pytest.raises(InputError) as caught:
        parse_options({name: value})
    assert caught.value.field == name


def test_options_are_read_from_form_strings() -> None:
    assert parse_options({}) == MeshOptions()
    assert parse_options({"smooth_angle_deg": ""}) == MeshOptions()
    assert parse_options(
        {"up_axis": "Z", "recenter": "true", "smooth_angle_deg": "30", "flip_normals": "false"}
    ) == MeshOptions("z", True, 30.0, False)


def test_options_are_part_of_the_content_id_and_survive_the_store() -> None:
    data = mb.export(mb.sphere(), "ply")
    plain = MeshUpload("ply", data)
    assert plain.content_id() == mesh_id(data, "ply") and plain.stored() == ("ply", data)
    ids = {
        MeshUpload("ply", data, options).content_id()
        for options in (
            MeshOptions(),
            MeshOptions(up_axis="z"),
            MeshOptions(recenter=True),
            MeshOptions(smooth_angle_deg=30.0),
            MeshOptions(smooth_angle_deg=30.5),
            MeshOptions(flip_normals=True),
        )
    }
    assert len(ids) == 6
    bundled = MeshUpload("gltf", b"{}", MeshOptions("z", True, 45.0, True), (("a.bin", b"\1\2"), ("b.png", b"")))
    kind, stored = bundled.stored()
    assert kind == BUNDLE_TYPE and from_stored(kind, stored) == bundled
    assert from_stored(kind, stored).content_id() == bundled.content_id()


def _box() -> bytes:
    return mb.export(trimesh.creation.box(extents=(1.0, 2.0, 4.0)), "ply")


def _load(data: bytes, **options) -> MeshData:
    return load_upload(MeshUpload("ply", data, MeshOptions(**options)))[0]


def test_z_up_files_are_turned_y_up() -> None:
    plain, turned = _load(_box()), _load(_box(), up_axis="z")
    np.testing.assert_allclose(np.ptp(plain.vertices, axis=0), [1, 2, 4])
    np.testing.assert_allclose(np.ptp(turned.vertices, axis=0), [1, 4, 2])  # the tall axis is now y
    np.testing.assert_allclose(turned.vertices, plain.vertices[:, [0, 2, 1]] * [1, 1, -1])
    np.testing.assert_allclose(turned.normals, plain.normals[:, [0, 2, 1]] * [1, 1, -1])


def test_recenter_moves_the_mesh_to_the_unit_sphere() -> None:
    data = mb.export(trimesh.creation.icosphere(2, radius=250.0).apply_translation([1000, -40, 7]), "ply")
    mesh = _load(data, recenter=True)
    centre, radius = mesh.bounding_sphere
    np.testing.assert_allclose(centre, 0, atol=1e-12)
    assert radius == pytest.approx(1.0)


def test_flip_normals_reverses_winding_and_normals() -> None:
    plain, flipped = _load(_box()), _load(_box(), flip_normals=True)
    np.testing.assert_array_equal(flipped.faces, plain.faces[:, ::-1])
    np.testing.assert_allclose(flipped.normals, -plain.normals)
    cross = np.cross(*(flipped.vertices[flipped.faces[:, k]] - flipped.vertices[flipped.faces[:, 0]] for k in (1, 2)))
    outward = (cross * (flipped.vertices[flipped.faces].mean(axis=1))).sum(axis=1)
    assert (outward < 0).all()  # the winding now faces inwards


def test_smoothing_splits_at_sharp_edges_only() -> None:
    assert len(_load(_box()).vertices) == 8  # trimesh's PLY of a box shares corners
    faceted = _load(_box(), smooth_angle_deg=30.0)
    assert len(faceted.vertices) == 24  # each corner split three ways
    assert np.unique(np.round(faceted.normals, 9), axis=0).shape == (6, 3)
    assert len(_load(_box(), smooth_angle_deg=100.0).vertices) == 8
    sphere = _load(mb.export(mb.sphere(3), "ply"), smooth_angle_deg=30.0)
    radial = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1, keepdims=True)
    assert len(sphere.vertices) == 642 and (sphere.normals * radial).sum(axis=1).min() > 0.999


def _reference_groups(vertices: np.ndarray, faces: np.ndarray, angle_deg: float) -> list[tuple[int, frozenset]]:
    """Per point, the groups of its triangles joined through edges that bend less than the angle
    (plain loops: an independent statement of the rule in `smooth`)."""
    unit = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    unit /= np.linalg.norm(unit, axis=1, keepdims=True)
    edges: dict[frozenset, list[int]] = {}
    for f, face in enumerate(faces):
        for k in range(3):
            edges.setdefault(frozenset((face[k], face[(k + 1) % 3])), []).append(f)
    groups = []
    for v in range(len(vertices)):
        around = {f for f, face in enumerate(faces) if v in face}
        while around:
            group, todo = set(), [around.pop()]
            while todo:
                f = todo.pop()
                group.add(f)
                for other in {u for u in faces[f] if u != v}:
                    for g in edges[frozenset((v, other))]:
                        if g in around and unit[f] @ unit[g] > np.cos(np.radians(angle_deg)):
                            around.discard(g)
                            todo.append(g)
            groups.append((v, frozenset(group)))
    return groups


def test_smoothing_matches_the_rule_point_by_point() -> None:
    """A bumpy sphere, where creases start and end inside the surface."""
    ico = trimesh.creation.icosphere(2)
    bumps = 1.0 + 0.25 * np.random.default_rng(7).random(len(ico.vertices))
    vertices, faces = np.asarray(ico.vertices) * bumps[:, None], np.asarray(ico.faces)
    smoothed = smooth_by_angle(MeshData(vertices, faces, np.zeros_like(vertices)), 25.0)
    expected = _reference_groups(vertices, faces, 25.0)
    assert len(vertices) < len(expected) < 3 * len(faces)  # some points split, not all
    assert len(smoothed.vertices) == len(expected)
    cross = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    for v, group in expected:
        normal = cross[list(group)].sum(axis=0)
        corner = faces[next(iter(group))].tolist().index(v)
        np.testing.assert_allclose(
            smoothed.normals[smoothed.faces[next(iter(group)), corner]], normal / np.linalg.norm(normal), atol=1e-12
        )


def test_uv_seams_neither_stop_nor_merge_smoothing() -> None:
    """A UV seam through a sphere: its vertices stay apart (their UVs differ) but share one normal."""
    ico = trimesh.creation.icosphere(2)
    vertices, faces = np.asarray(ico.vertices), np.asarray(ico.faces).copy()
    east = vertices[faces].mean(axis=1)[:, 0] > 0
    seam_vertices = np.unique(faces[east])
    copies = {int(v): len(vertices) + i for i, v in enumerate(seam_vertices)}
    faces[east] = np.vectorize(copies.get)(faces[east])  # the east half uses its own copies
    uvs = np.vstack([np.zeros((len(vertices), 2)), np.ones((len(seam_vertices), 2))])
    mesh = MeshData(np.vstack([vertices, vertices[seam_vertices]]), faces, np.zeros((len(uvs), 3)), uvs)
    smoothed = smooth_by_angle(mesh, 60.0)
    assert len(smoothed.vertices) == len(np.unique(faces))  # every referenced vertex, none split
    radial = smoothed.vertices / np.linalg.norm(smoothed.vertices, axis=1, keepdims=True)
    assert (smoothed.normals * radial).sum(axis=1).min() > 0.999  # no crease along the seam
