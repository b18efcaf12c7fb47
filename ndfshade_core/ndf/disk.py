"""The NDF's disk (x, y) = (h·t, h·b) as a domain of integration: a midpoint grid aligned with the
texel centres, the half vectors on it where the NDF has mass, and directions in the same local frame
(n = z, t = x, b = y). Shared by the G1 table (`masking`) and the directional albedo (`analysis.albedo`).
"""

from __future__ import annotations

import numpy as np

from .sampling import sample_bilinear


def disk_grid(height: int, width: int, subdivisions: int = 2) -> tuple[np.ndarray, np.ndarray, float]:
    """Midpoints (x, y) inside the unit disk of a grid aligned with the texel centres, and dx dy.

    `subdivisions` must be even so that texel centres fall on cell boundaries (the bilinear
    interpolant is then bilinear inside every cell, where the midpoint rule is exact).
    """
    if subdivisions < 2 or subdivisions % 2:
        raise ValueError("subdivisions must be even and at least 2")
    xs = -1.0 + (np.arange(width * subdivisions) + 0.5) * 2.0 / (width * subdivisions)
    ys = 1.0 - (np.arange(height * subdivisions) + 0.5) * 2.0 / (height * subdivisions)
    x, y = np.meshgrid(xs, ys)
    inside = x * x + y * y < 1.0
    return x[inside], y[inside], 4.0 / (width * height * subdivisions**2)


def half_vectors(ndf: np.ndarray, subdivisions: int = 2) -> tuple[np.ndarray, np.ndarray, float]:
    """The `disk_grid` points where the NDF has mass, as unit half vectors h (N, 3) in the local
    frame (n = z), with the sampled p(h) (N, 3) and dx dy."""
    x, y, cell = disk_grid(ndf.shape[0], ndf.shape[1], subdivisions)
    p = sample_bilinear(ndf, x, y)
    keep = np.any(p > 0, axis=-1)
    x, y, p = x[keep], y[keep], p[keep]
    h = np.stack([x, y, np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0))], axis=-1)
    return h, p, cell


def view_direction(theta_deg: float, phi_deg: float = 0.0) -> np.ndarray:
    """Unit v at polar angle θ from n = z and azimuth φ from t = x."""
    theta, phi = np.radians(theta_deg), np.radians(phi_deg)
    return np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
