"""sRGB transfer functions and the display transform (linear radiance → 8-bit sRGB)."""

from __future__ import annotations

import numpy as np


def srgb_to_linear(encoded: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 decode of values in [0, 1]."""
    c = np.asarray(encoded, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 encode; input is clipped to [0, 1] first (display values)."""
    c = np.clip(np.asarray(linear, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def display_values(linear_rgb: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Display transform shared by every renderer: scale by 2^exposure, clip, sRGB encode."""
    return linear_to_srgb(np.asarray(linear_rgb, dtype=np.float64) * (2.0**exposure))


def to_png8(linear_rgb: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Display values quantized to uint8, rounding to nearest."""
    return np.round(display_values(linear_rgb, exposure) * 255.0).astype(np.uint8)
