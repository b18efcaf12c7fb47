"""Tangent frames: axis projection, the deterministic fallback, UV tangents."""

import numpy as np

from ndfshade_core.mesh.builtin import plane, sphere
from ndfshade_core.mesh.frame import axis_tangents, bitangents, uv_tangents


def test_axis_tangents_are_orthonormal_and_follow_the_axis():
    mesh = sphere(3)
    t = axis_tangents(mesh.normals, np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", t, mesh.normals), 0.0, atol=1e-12)
    equator = np.abs(mesh.normals[:, 1]) < 0.1
    assert np.all(t[equator, 1] > 0.99)
    b = bitangents(mesh.normals, t)
    np.testing.assert_allclose(np.einsum("ij,ij->i", np.cross(t, b), mesh.normals), 1.0, rtol=1e-12)


def test_axis_parallel_to_normal_falls_back_deterministically():
    n = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
    t = axis_tangents(n, np.array([0.0, 1.0, 0.0]))
    # first two: the basis vector least aligned with n is x
    np.testing.assert_allclose(t[:2], [[1, 0, 0], [1, 0, 0]])
    np.testing.assert_allclose(t[2], [0, 1, 0])
    np.testing.assert_array_equal(axis_tangents(n, np.array([0.0, 1.0, 0.0])), t)


def test_uv_tangents_follow_u_and_fall_back_without_uvs():
    mesh = plane(segments=3)
    t = uv_tangents(mesh.vertices, mesh.faces, mesh.normals, mesh.uvs, np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(t, np.tile([1.0, 0.0, 0.0], (len(t), 1)), atol=1e-12)
    fallback = uv_tangents(mesh.vertices, mesh.faces, mesh.normals, None, np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(fallback, np.tile([0.0, 1.0, 0.0], (len(t), 1)), atol=1e-12)
    collapsed = np.zeros_like(mesh.uvs)  # zero-area UV triangles
    degenerate = uv_tangents(mesh.vertices, mesh.faces, mesh.normals, collapsed, np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(degenerate, fallback)
