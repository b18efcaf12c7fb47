"""The scene's perspective camera (`scene.Camera`, docs/formats.md "Formats": Scene) as the renderers use
it: view/projection matrices and pixel rays.

Pixel (row i, column j) is sampled at its centre (j + 0.5, i + 0.5), row 0 at the top,
exactly where GL rasterization samples a single-sample target.
"""

from __future__ import annotations

import math

import numpy as np

from ..scene import Camera


def basis(camera: Camera) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Camera right, up and backward (+z) unit axes in world space."""
    eye, target, up = (np.asarray(a, dtype=np.float64) for a in (camera.eye, camera.target, camera.up))
    backward = eye - target
    backward /= np.linalg.norm(backward)
    right = np.cross(up, backward)
    right /= np.linalg.norm(right)
    return right, np.cross(backward, right), backward


def pose(camera: Camera) -> np.ndarray:
    """4×4 camera-to-world matrix (what pyrender calls the camera pose)."""
    right, true_up, backward = basis(camera)
    matrix = np.eye(4)
    matrix[:3, 0], matrix[:3, 1], matrix[:3, 2] = right, true_up, backward
    matrix[:3, 3] = camera.eye
    return matrix


def view_matrix(camera: Camera) -> np.ndarray:
    """4×4 world-to-camera matrix."""
    return np.linalg.inv(pose(camera))


def projection_matrix(camera: Camera, aspect: float, near: float, far: float) -> np.ndarray:
    """OpenGL perspective projection for width/height `aspect`."""
    f = 1.0 / math.tan(math.radians(camera.yfov_deg) / 2.0)
    return np.array(
        [
            [f / aspect, 0.0, 0.0, 0.0],
            [0.0, f, 0.0, 0.0],
            [0.0, 0.0, (far + near) / (near - far), 2.0 * far * near / (near - far)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )


def clip_planes(camera: Camera, centre: np.ndarray, radius: float) -> tuple[float, float]:
    """Near/far planes that enclose a bounding sphere, for GL depth precision."""
    distance = float(np.linalg.norm(np.asarray(camera.eye) - centre))
    far = distance + radius * 1.01 + 1e-3
    near = max(distance - radius * 1.01, far * 1e-4)
    return near, far


def pixel_rays(camera: Camera, width: int, height: int) -> np.ndarray:
    """H×W×3 unit world-space ray directions through every pixel centre."""
    tan_half = math.tan(math.radians(camera.yfov_deg) / 2.0)
    aspect = width / height
    x = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * tan_half * aspect
    y = (1.0 - 2.0 * (np.arange(height) + 0.5) / height) * tan_half
    right, true_up, backward = basis(camera)
    rays = x[None, :, None] * right + y[:, None, None] * true_up - backward
    return rays / np.linalg.norm(rays, axis=-1, keepdims=True)
