"""The triangle mesh every renderer consumes: float64 positions, normals, optional UVs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MeshData:
    """Indexed triangles with per-vertex unit normals (and UVs when the mesh has them)."""

    vertices: np.ndarray  # (V, 3) float64
    faces: np.ndarray  # (F, 3) int64
    normals: np.ndarray  # (V, 3) float64, unit length
    uvs: np.ndarray | None = None  # (V, 2) float64

    @property
    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        """Centre of the axis-aligned box and the radius that encloses every vertex."""
        centre = (self.vertices.min(axis=0) + self.vertices.max(axis=0)) / 2.0
        return centre, float(np.linalg.norm(self.vertices - centre, axis=1).max())
