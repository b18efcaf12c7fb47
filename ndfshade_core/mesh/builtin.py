"""Builtin scene meshes: `sphere` (icosphere), `torus`, `plane`, `cloth` (draped sheet).

All have exact analytic normals and UVs, so renderer comparisons test shading, not mesh
processing. Parameters are validated where the scene is parsed (`scene.MESH_PARAMETERS`).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .data import MeshData


def sphere(subdivisions: int = 5, radius: float = 1.0) -> MeshData:
    """Unit icosphere; subdivisions 3 → 642 vertices, 6 → 40962. UVs are longitude/latitude."""
    import trimesh

    ico = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    normals = np.asarray(ico.vertices, dtype=np.float64)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    uvs = np.stack(
        [
            0.5 + np.arctan2(normals[:, 0], normals[:, 2]) / (2 * np.pi),
            0.5 + np.arcsin(np.clip(normals[:, 1], -1, 1)) / np.pi,
        ],
        axis=1,
    )
    return MeshData(normals * radius, np.asarray(ico.faces, dtype=np.int64), normals, uvs)


def _grid_faces(rows: int, cols: int) -> np.ndarray:
    """Two counter-clockwise triangles per cell of a rows×cols vertex grid (row-major)."""
    r, c = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    a = (r * cols + c).ravel()
    b, d = a + 1, a + cols
    return np.concatenate([np.stack([a, b, d + 1], 1), np.stack([a, d + 1, d], 1)]).astype(np.int64)


def torus(major_radius: float = 0.8, minor_radius: float = 0.35, segments: int = 128, rings: int = 48) -> MeshData:
    """Torus around the y axis; seam vertices are duplicated so UVs run 0..1."""
    u = np.linspace(0.0, 1.0, segments + 1)
    v = np.linspace(0.0, 1.0, rings + 1)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    phi, theta = 2 * np.pi * uu, 2 * np.pi * vv
    normals = np.stack([np.cos(theta) * np.cos(phi), np.sin(theta), np.cos(theta) * np.sin(phi)], -1)
    centres = np.stack([major_radius * np.cos(phi), np.zeros_like(phi), major_radius * np.sin(phi)], -1)
    vertices = centres + minor_radius * normals
    faces = _grid_faces(segments + 1, rings + 1)  # counter-clockwise seen from outside
    return MeshData(
        vertices.reshape(-1, 3),
        np.ascontiguousarray(faces),
        normals.reshape(-1, 3),
        np.stack([uu, vv], -1).reshape(-1, 2),
    )


def plane(size: float = 2.0, segments: int = 1) -> MeshData:
    """Square in the xy plane facing +z, split into segments×segments cells."""
    n = segments + 1
    s = np.linspace(0.0, 1.0, n)
    vv, uu = np.meshgrid(s, s, indexing="ij")
    vertices = np.stack([(uu - 0.5) * size, (0.5 - vv) * size, np.zeros_like(uu)], -1).reshape(-1, 3)
    normals = np.tile([0.0, 0.0, 1.0], (n * n, 1))
    faces = _grid_faces(n, n)[:, ::-1]
    return MeshData(vertices, np.ascontiguousarray(faces), normals, np.stack([uu, 1.0 - vv], -1).reshape(-1, 2))


def cloth_height(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Height field of the draped sheet and its x/y derivatives (soft folds plus a sag)."""
    a, b = 3.1 * x + 0.7 * np.sin(2.1 * y), 6.3 * y + 1.3 * x
    z = 0.16 * np.sin(a) + 0.05 * np.sin(b) - 0.25 * y * y
    dz_dx = 0.16 * np.cos(a) * 3.1 + 0.05 * np.cos(b) * 1.3
    dz_dy = 0.16 * np.cos(a) * 0.7 * 2.1 * np.cos(2.1 * y) + 0.05 * np.cos(b) * 6.3 - 0.5 * y
    return z, dz_dx, dz_dy


def cloth(resolution: int = 320, size: float = 2.0) -> MeshData:
    """A folded sheet facing +z with UVs; resolution 320 gives 102400 vertices."""
    s = np.linspace(-size / 2, size / 2, resolution)
    yy, xx = np.meshgrid(s[::-1], s, indexing="ij")
    z, dz_dx, dz_dy = cloth_height(xx, yy)
    normals = np.stack([-dz_dx, -dz_dy, np.ones_like(z)], -1)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    vertices = np.stack([xx, yy, z], -1)
    uvs = np.stack([(xx / size) + 0.5, (yy / size) + 0.5], -1)
    faces = _grid_faces(resolution, resolution)[:, ::-1]
    return MeshData(vertices.reshape(-1, 3), np.ascontiguousarray(faces), normals.reshape(-1, 3), uvs.reshape(-1, 2))


BUILDERS: dict[str, Callable[..., MeshData]] = {"sphere": sphere, "torus": torus, "plane": plane, "cloth": cloth}
