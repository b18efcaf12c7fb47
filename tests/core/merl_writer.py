"""Write analytic isotropic BRDFs in the MERL layout, independently of the reader under test.

The sample angles follow the MERL distribution's own lookup code (BRDFRead.cpp): θh index
i = ⌊√(θh / 90° · 90 · 90)⌋, θd index ⌊θd / 90° · 90⌋, φd index ⌊φd / 180° · 180⌋; so the lower
edges are θh = (i/90)² · 90°, θd = j°, φd = k°. Values are stored divided by the channel scales.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

SCALES = np.array([1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0])


def ggx(cos_h: np.ndarray, alpha: float) -> np.ndarray:
    """Isotropic GGX D, normalized as ∫ D cos θh dω = 1."""
    c2 = cos_h * cos_h
    return alpha**2 / (np.pi * (c2 * (alpha**2 - 1.0) + 1.0) ** 2)


def beckmann(cos_h: np.ndarray, alpha: float) -> np.ndarray:
    """Isotropic Beckmann D, normalized as ∫ D cos θh dω = 1."""
    c2 = cos_h * cos_h
    return np.exp((c2 - 1.0) / (c2 * alpha**2)) / (np.pi * alpha**2 * c2 * c2)


def write_merl(path: Path, distribution: str, alpha: float, kd: tuple, ks: tuple, f0: float) -> None:
    """f = kd/π + ks D G F / (4 cos θl cos θv), G = 1, F Schlick with f0; -1 where the light or view is below."""
    th = (np.arange(90) / 90.0) ** 2 * (np.pi / 2)
    td = np.radians(np.arange(90.0))
    pd = np.radians(np.arange(180.0))
    th, td, pd = np.meshgrid(th, td, pd, indexing="ij")
    # in = R_y(θh) · (sin θd cos φd, sin θd sin φd, cos θd); out = reflect(in, h), h = (sin θh, 0, cos θh)
    dx, dz = np.sin(td) * np.cos(pd), np.cos(td)
    lz = -dx * np.sin(th) + dz * np.cos(th)
    hl = np.cos(td)
    vz = 2 * hl * np.cos(th) - lz
    d = {"ggx": ggx, "beckmann": beckmann}[distribution](np.cos(th), alpha)
    fresnel = f0 + (1 - f0) * (1 - hl) ** 5
    below = (lz <= 0) | (vz <= 0)
    values = []
    for c in range(3):
        f = kd[c] / np.pi + ks[c] * d * fresnel / (4 * np.maximum(lz, 1e-6) * np.maximum(vz, 1e-6))
        values.append(np.where(below, -1.0, f / SCALES[c]))
    with open(path, "wb") as handle:
        handle.write(np.array([90, 90, 180], "<i4").tobytes())
        handle.write(np.array(values, "<f8").tobytes())
