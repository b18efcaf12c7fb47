"""The scene's perspective camera (README.md, "Formats": Scene): view/projection matrices and pixel rays.

Pixel (row i, column j) is sampled at its centre (j + 0.5, i + 0.5), row 0 at the top,
exactly where GL rasterization samples a single-sample target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Camera:
    """Look-at perspective camera with vertical field of view in degrees."""

    eye: tuple[float, float, float] = (0.0, 0.0, 4.0)
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    yfov_deg: float = 30.0

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Camera right, up and backward (+z) unit axes in world space."""
        eye, target, up = (np.asarray(a, dtype=np.float64) for a in (self.eye, self.target, self.up))
        backward = eye - target
        backward /= np.linalg.norm(backward)
        right = np.cross(up, backward)
        right /= np.linalg.norm(right)
        return right, np.cross(backward, right), backward

    def pose(self) -> np.ndarray:
        """4×4 camera-to-world matrix (what pyrender calls the camera pose)."""
        right, true_up, backward = self.basis()
        pose = np.eye(4)
        pose[:3, 0], pose[:3, 1], pose[:3, 2] = right, true_up, backward
        pose[:3, 3] = self.eye
        return pose

    def view_matrix(self) -> np.ndarray:
        """4×4 world-to-camera matrix."""
        return np.linalg.inv(self.pose())

    def projection_matrix(self, aspect: float, near: float, far: float) -> np.ndarray:
        """OpenGL perspective projection for width/height `aspect`."""
        f = 1.0 / math.tan(math.radians(self.yfov_deg) / 2.0)
        return np.array([
            [f / aspect, 0.0, 0.0, 0.0],
            [0.0, f, 0.0, 0.0],
            [0.0, 0.0, (far + near) / (near - far), 2.0 * far * near / (near - far)],
            [0.0, 0.0, -1.0, 0.0],
        ])

    def clip_planes(self, centre: np.ndarray, radius: float) -> tuple[float, float]:
        """Near/far planes that enclose a bounding sphere, for GL depth precision."""
        distance = float(np.linalg.norm(np.asarray(self.eye) - centre))
        far = distance + radius * 1.01 + 1e-3
        near = max(distance - radius * 1.01, far * 1e-4)
        return near, far

    def pixel_rays(self, width: int, height: int) -> np.ndarray:
        """H×W×3 unit world-space ray directions through every pixel centre."""
        tan_half = math.tan(math.radians(self.yfov_deg) / 2.0)
        aspect = width / height
        x = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * tan_half * aspect
        y = (1.0 - 2.0 * (np.arange(height) + 0.5) / height) * tan_half
        right, true_up, backward = self.basis()
        rays = (x[None, :, None] * right + y[:, None, None] * true_up - backward)
        return rays / np.linalg.norm(rays, axis=-1, keepdims=True)
