"""NDF images from formulas: analytic lobes and the seed's painted materials.

Analytic presets return *physical* p(h) (∫ p (n·h) dω = 1 already, up to sampling), in
the local frame where x = h·t, y = h·b, z = h·n. The seed-material generators return raw
painted-looking bitmaps (normalize them like any painting). All are H×W×3 float64, zero
outside the unit disk.
"""

from __future__ import annotations

import numpy as np

from .projection import disk_mask, pixel_centres


def _grid(size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    x, y = pixel_centres(size, size)
    inside = disk_mask(size, size)
    z = np.sqrt(np.clip(1.0 - x * x - y * y, 0.0, None))
    return x, y, z, inside


def _rgb(values: np.ndarray, inside: np.ndarray, colour: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> np.ndarray:
    values = np.where(inside, values, 0.0)
    return values[:, :, None] * np.asarray(colour, dtype=np.float64)


def beckmann(size: int = 256, mx: float = 0.3, my: float | None = None) -> np.ndarray:
    """Anisotropic Beckmann: exp(−(x²/mx² + y²/my²)/z²) / (π mx my z⁴)."""
    my = mx if my is None else my
    x, y, z, inside = _grid(size)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        z2 = z * z
        p = np.exp(-(x * x / mx**2 + y * y / my**2) / z2) / (np.pi * mx * my * z2 * z2)
    return _rgb(np.nan_to_num(p, nan=0.0, posinf=0.0), inside)


def ggx(size: int = 256, ax: float = 0.3, ay: float | None = None) -> np.ndarray:
    """Anisotropic GGX (Trowbridge–Reitz): 1 / (π ax ay (x²/ax² + y²/ay² + z²)²)."""
    ay = ax if ay is None else ay
    x, y, z, inside = _grid(size)
    p = 1.0 / (np.pi * ax * ay * (x * x / ax**2 + y * y / ay**2 + z * z) ** 2)
    return _rgb(p, inside)


def cosine_power(size: int = 256, exponent: float = 50.0) -> np.ndarray:
    """Normalized Blinn–Phong lobe: (e + 2)/(2π) z^e."""
    _, _, z, inside = _grid(size)
    return _rgb((exponent + 2.0) / (2.0 * np.pi) * z**exponent, inside)


def velvet(size: int = 256) -> np.ndarray:
    """Velvet (seed Fig. 4): dim centre, bright rim of near-horizon microfacets."""
    x, y, z, inside = _grid(size)
    r = np.sqrt(x * x + y * y)
    rim = np.exp(-(((1.0 - r) / 0.12) ** 2))
    return _rgb(0.08 + 0.9 * rim, inside, (1.0, 0.92, 0.95))


def star(size: int = 256, points: int = 6) -> np.ndarray:
    """Star-shaped white highlight inside a broad green halo (seed Fig. 5)."""
    x, y, _, inside = _grid(size)
    r = np.sqrt(x * x + y * y)
    angle = np.arctan2(y, x)
    spike = 0.06 + 0.22 * np.abs(np.cos(points / 2.0 * angle)) ** 8
    core = np.clip(1.0 - r / spike, 0.0, 1.0) ** 0.5
    halo = 0.05 * np.exp(-((r / 0.4) ** 2))
    values = core[:, :, None] * np.array([1.0, 1.0, 1.0]) + halo[:, :, None] * np.array([0.1, 1.0, 0.15])
    return np.where(inside[:, :, None], values, 0.0)


def silk(size: int = 256) -> np.ndarray:
    """Anisotropic silk (seed Fig. 6): a long thin lobe along y with two sheen peaks."""
    x, y, _, inside = _grid(size)
    band = np.exp(-((x / 0.06) ** 2))
    sheen = 0.45 + 0.55 * (np.exp(-(((y - 0.35) / 0.18) ** 2)) + np.exp(-(((y + 0.35) / 0.18) ** 2)))
    return _rgb(band * sheen, inside, (1.0, 0.95, 0.85))


def brushed_metal(size: int = 256, seed: int = 7) -> np.ndarray:
    """Brushed metal: a narrow streak along x with fine deterministic striations."""
    x, y, _, inside = _grid(size)
    rng = np.random.default_rng(seed)
    rows = np.arange(size)
    striation = 1.0 + 0.35 * np.interp(rows, np.linspace(0, size - 1, 48), rng.standard_normal(48))
    streak = np.exp(-((y / 0.035) ** 2) - (x / 0.55) ** 2) * striation[:, None]
    return _rgb(np.clip(streak, 0.0, None), inside, (0.95, 0.97, 1.0))


PRESETS = {
    "beckmann": beckmann,
    "ggx": ggx,
    "cosine_power": cosine_power,
    "velvet": velvet,
    "star": star,
    "silk": silk,
    "brushed_metal": brushed_metal,
}
