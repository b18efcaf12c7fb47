"""The equirectangular environment mapping (docs/environment.md, "Environment lighting"), +Y up.

    u = 0.5 + atan2(d.x, −d.z) / (2π),   v = acos(d.y) / π

Texel (row i, column j) of an H×W image is the direction at u = (j + 0.5)/W, v = (i + 0.5)/H;
row 0 is +Y (the zenith), u = 0.5 (the image's middle column) is −Z, u = 0.75 is +X.
Inverting: θ = πv, φ = 2π(u − 0.5), d = (sin θ sin φ, cos θ, −sin θ cos φ).

`rotation_deg` = α turns the *environment* about +Y, right-handed (counter-clockwise seen from
above, +Z towards +X): what the image shows at environment-frame direction e is seen in the
world at R(α) e. A lookup therefore takes a world direction into the environment frame,
e = R(−α) d = `rotate_about_y(d, -α)`, and the texel directions of the image, taken into the
world, are `rotate_about_y(texel_directions(H, W), α)`. `static/shaders` follows this module.
"""

from __future__ import annotations

import numpy as np


def direction_to_uv(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) in [0, 1] of directions d (..., 3) (need not be unit length; zero gives u = v = 0.5)."""
    d = np.asarray(d, dtype=np.float64)
    length = np.sqrt(np.einsum("...i,...i->...", d, d))
    y = np.divide(d[..., 1], length, out=np.zeros_like(length), where=length > 0)
    u = 0.5 + np.arctan2(d[..., 0], -d[..., 2]) / (2.0 * np.pi)
    v = np.arccos(np.clip(y, -1.0, 1.0)) / np.pi
    return u, v


def uv_to_direction(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit directions (..., 3) at (u, v): the inverse of `direction_to_uv`."""
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    theta, phi = np.pi * v, 2.0 * np.pi * (u - 0.5)
    sin_theta = np.sin(theta)
    return np.stack([sin_theta * np.sin(phi), np.cos(theta), -sin_theta * np.cos(phi)], axis=-1)


def texel_directions(height: int, width: int) -> np.ndarray:
    """(H, W, 3) float64 unit directions of the texel centres, row 0 nearest +Y."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    return uv_to_direction(u[None, :], v[:, None])


def texel_solid_angles(height: int, width: int) -> np.ndarray:
    """(H, W) exact solid angle of each texel: (2π/W)(cos θ_top − cos θ_bottom); they sum to 4π."""
    edges = np.cos(np.pi * np.arange(height + 1) / height)
    rows = (2.0 * np.pi / width) * (edges[:-1] - edges[1:])
    return np.repeat(rows[:, None], width, axis=1)


def rotate_about_y(d: np.ndarray, degrees: float) -> np.ndarray:
    """d (..., 3) turned by `degrees` about +Y, right-handed: +Z goes towards +X for 90°.

    (x, y, z) → (x cos α + z sin α, y, −x sin α + z cos α). World → environment frame for a
    lookup is `rotate_about_y(d, -rotation_deg)` (module docstring).
    """
    d = np.asarray(d, dtype=np.float64)
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * d[..., 0] + s * d[..., 2], d[..., 1], -s * d[..., 0] + c * d[..., 2]], axis=-1)
