"""Tangent frames for anisotropic NDFs (docs/formats.md, "Formats": tangent), identical in numpy and GLSL.

From an axis: t = normalize(a − (a·n)n). Where a ∥ n (|a − (a·n)n|² < 1e-6) the axis is
replaced, deterministically, by the world basis vector least aligned with n (first of x, y,
z on ties), so every point gets a frame. From UVs: per-triangle ∂P/∂u, area-weighted onto
vertices, then the same Gram–Schmidt; vertices where that is degenerate (no UVs, zero-area
UV triangles) use the axis rule. The bitangent is always b = n × t (right-handed).
"""

from __future__ import annotations

import numpy as np

from ..shading import dot, normalize

DEGENERATE_SQUARED_LENGTH = 1e-6


def axis_tangents(n: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Unit tangents from a (possibly per-element) axis, with the documented fallback."""
    axis = np.broadcast_to(np.asarray(axis, dtype=np.float64), n.shape)
    projected = axis - dot(axis, n)[..., None] * n
    degenerate = dot(projected, projected) < DEGENERATE_SQUARED_LENGTH * dot(axis, axis)
    if np.any(degenerate):
        nd = n[degenerate]
        basis = np.eye(3)[np.argmin(np.abs(nd), axis=-1)]
        projected = projected.copy()
        projected[degenerate] = basis - dot(basis, nd)[..., None] * nd
    return normalize(projected)


def bitangents(n: np.ndarray, t: np.ndarray) -> np.ndarray:
    """b = n × t for orthonormal n, t."""
    return np.cross(n, t)


def t_or_axis(n: np.ndarray, t: np.ndarray, fallback_axis: np.ndarray) -> np.ndarray:
    """Use `t` (e.g. an interpolated tangent) where it is usable against n, else the axis."""
    projected = t - dot(t, n)[..., None] * n
    usable = dot(projected, projected) >= DEGENERATE_SQUARED_LENGTH * np.maximum(dot(t, t), 1e-300)
    usable &= dot(t, t) > 0
    return np.where(usable[..., None], t, np.broadcast_to(np.asarray(fallback_axis, float), t.shape))


def uv_tangents(
    vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray, uvs: np.ndarray | None, fallback_axis: np.ndarray
) -> np.ndarray:
    """Per-vertex unit tangents along +u from UVs; the axis rule where UVs cannot give one."""
    accumulated = np.zeros_like(normals)
    if uvs is not None:
        p0, p1, p2 = (vertices[faces[:, k]] for k in range(3))
        w0, w1, w2 = (uvs[faces[:, k]] for k in range(3))
        e1, e2 = p1 - p0, p2 - p0
        d1, d2 = w1 - w0, w2 - w0
        det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
        # ∂P/∂u · det; weighting by |det|·(1/det) keeps larger UV triangles heavier.
        tangent = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * np.sign(det)[:, None]
        for k in range(3):
            np.add.at(accumulated, faces[:, k], tangent)
    return axis_tangents(normals, t_or_axis(normals, accumulated, fallback_axis))
