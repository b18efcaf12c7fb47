"""The `ndfshade.mesh/1` wire format: exact round trip, only the asked-for attributes, alignment."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.builtin import sphere, torus
from ndfshade_core.mesh.data import MeshData
from ndfshade_core.mesh.frame import uv_tangents
from ndfshade_core.mesh.ingest import load_mesh_bytes, pack_mesh, unpack_mesh

from . import meshbytes as mb


def _raw_header(body: bytes) -> dict:
    (length,) = struct.unpack_from("<I", body)
    return json.loads(body[4 : 4 + length])


@pytest.mark.parametrize(
    "attributes", [(), ("normal",), ("uv",), ("tangent",), ("normal", "uv", "tangent"), ("tangent", "normal")]
)
def test_round_trip_holds_exactly_the_requested_attributes(attributes: tuple[str, ...]) -> None:
    mesh = torus(segments=16, rings=8)
    header, arrays = unpack_mesh(pack_mesh(mesh, attributes))
    assert set(header["attributes"]) == {"position", *attributes}
    assert set(arrays) == {"position", "indices", *attributes}
    assert header["format"] == "ndfshade.mesh/1"
    assert header["vertex_count"] == len(mesh.vertices) and header["index_count"] == mesh.faces.size
    np.testing.assert_array_equal(arrays["position"], mesh.vertices.astype(np.float32))
    np.testing.assert_array_equal(arrays["indices"], mesh.faces.astype(np.uint32))
    if "normal" in attributes:
        np.testing.assert_array_equal(arrays["normal"], mesh.normals.astype(np.float32))
    if "uv" in attributes:
        np.testing.assert_array_equal(arrays["uv"], mesh.uvs.astype(np.float32))
    if "tangent" in attributes:
        expected = uv_tangents(mesh.vertices, mesh.faces, mesh.normals, mesh.uvs, np.array([0.0, 1.0, 0.0]))
        np.testing.assert_array_equal(arrays["tangent"], expected.astype(np.float32))


def test_header_matches_the_wire_format() -> None:
    mesh = sphere(subdivisions=2, radius=2.0)
    body = pack_mesh(mesh, ["normal", "uv", "tangent"])
    header = _raw_header(body)
    payload_start = 4 + struct.unpack_from("<I", body)[0]
    assert payload_start % 4 == 0  # arrays can be viewed in place in the body
    layout = [("position", 3), ("normal", 3), ("uv", 2), ("tangent", 3)]
    offset = 0
    for name, components in layout:
        assert header["attributes"][name] == {"offset": offset, "components": components, "type": "float32"}
        offset += len(mesh.vertices) * components * 4
    assert header["indices"] == {"offset": offset, "type": "uint32"}
    assert len(body) == payload_start + offset + mesh.faces.size * 4
    np.testing.assert_allclose(header["bounds"]["centre"], [0, 0, 0], atol=1e-12)
    assert header["bounds"]["radius"] == pytest.approx(2.0)
    # Little-endian float32 straight from the bytes, independent of unpack_mesh.
    first = struct.unpack_from("<3f", body, payload_start)
    np.testing.assert_array_equal(first, mesh.vertices[0].astype(np.float32))


def test_position_is_implied_and_names_are_trimmed() -> None:
    mesh = sphere(subdivisions=1)
    assert pack_mesh(mesh, ["position", " normal "]) == pack_mesh(mesh, ["normal"])
    assert pack_mesh(mesh, ["normal", "normal"]) == pack_mesh(mesh, ["normal"])


@pytest.mark.parametrize("name", ["colour", "Normal", "texcoord", "<script>"])
def test_unknown_attribute_refused(name: str) -> None:
    with pytest.raises(InputError) as caught:
        pack_mesh(sphere(subdivisions=1), ["normal", name])
    assert caught.value.field == "attributes" and "unknown attribute" in caught.value.message


def test_uv_of_a_mesh_without_uvs_refused() -> None:
    mesh = load_mesh_bytes(mb.export(mb.sphere(1), "off"), "off")
    with pytest.raises(InputError) as caught:
        pack_mesh(mesh, ["uv"])
    assert caught.value.field == "attributes"


@pytest.mark.parametrize("axis", [(0, 0, 0), (1, 2), (np.nan, 0, 1)])
def test_bad_tangent_axis_refused(axis) -> None:
    with pytest.raises(InputError) as caught:
        pack_mesh(sphere(subdivisions=1), ["tangent"], tangent_axis=axis)
    assert caught.value.field == "tangent_axis"


def _tangents(mesh: MeshData, axis=(0, 1, 0)) -> tuple[np.ndarray, np.ndarray]:
    _, arrays = unpack_mesh(pack_mesh(mesh, ["normal", "tangent"], tangent_axis=axis))
    return arrays["tangent"].astype(np.float64), arrays["normal"].astype(np.float64)


@pytest.mark.parametrize("axis", [(0, 1, 0), (1, 0, 0), (0.3, -0.2, 0.9)])
def test_tangents_are_unit_and_perpendicular_to_the_normal(axis) -> None:
    """UV tangents on a sphere, and the axis fallback (also where the axis ∥ n, at the poles)."""
    for mesh in (sphere(subdivisions=3), load_mesh_bytes(mb.export(mb.sphere(3), "ply"), "ply")):
        t, n = _tangents(mesh, axis)
        np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-6)
        assert np.abs(np.einsum("ij,ij->i", t, n)).max() < 1e-6


def test_axis_tangents_follow_the_axis_without_uvs() -> None:
    mesh = load_mesh_bytes(mb.export(mb.sphere(2), "stl"), "stl")
    assert mesh.uvs is None
    t, n = _tangents(mesh, (1, 0, 0))
    projected = np.array([1.0, 0, 0]) - n[:, :1] * n
    usable = np.linalg.norm(projected, axis=1) > 0.1
    expected = projected[usable] / np.linalg.norm(projected[usable], axis=1, keepdims=True)
    np.testing.assert_allclose(t[usable], expected, atol=1e-5)


def test_unpack_refuses_malformed_bodies() -> None:
    body = pack_mesh(sphere(subdivisions=1), ["normal"])
    for bad in (
        b"",
        body[:10],
        struct.pack("<I", 4) + b"nope",
        body[:-4],
        struct.pack("<I", 16) + b'{"format": "x"}' + b" ",
    ):
        with pytest.raises(InputError):
            unpack_mesh(bad)
