"""Bilinear NDF lookup with GL's LINEAR + CLAMP_TO_EDGE semantics, in float64.

Every renderer filters the same way (`gl_resources.upload_texture`, model.glsl) so their images agree: the GL tiers use
the hardware filter on the same texels, the reference tier uses this function.
"""

from __future__ import annotations

import numpy as np

from .projection import texture_coords


def sample_bilinear(image: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Sample an H×W×C image at disk coordinates (x, y); returns (..., C) float64."""
    s, t = texture_coords(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    return sample_texture(image, s, t, repeat=False)


def sample_texture(image: np.ndarray, s: np.ndarray, t: np.ndarray, repeat: bool) -> np.ndarray:
    """GL LINEAR lookup at texture coordinates (s, t), t = 0 at the first uploaded row.

    Wrapping is CLAMP_TO_EDGE, or REPEAT when `repeat` (diffuse textures).
    """
    c0, c1, r0, r1, fx, fy = _corners(image.shape[0], image.shape[1], s, t, repeat)
    fx, fy = fx[..., None], fy[..., None]
    top = image[r0, c0] * (1.0 - fx) + image[r0, c1] * fx
    bottom = image[r1, c0] * (1.0 - fx) + image[r1, c1] * fx
    return top * (1.0 - fy) + bottom * fy


def bilinear_taps(height: int, width: int, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The four texels `sample_bilinear` reads at disk coordinates (x, y) and their weights.

    Returns flat texel indices (row × width + column) and weights, both (..., 4), so that
    sample_bilinear(image, x, y) = Σ weights · image.reshape(-1, C)[indices]: the lookup as a linear
    map of the texels (`infer` solves for them). Clamped taps may repeat an index.
    """
    s, t = texture_coords(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    c0, c1, r0, r1, fx, fy = _corners(height, width, s, t, repeat=False)
    indices = np.stack([r0 * width + c0, r0 * width + c1, r1 * width + c0, r1 * width + c1], axis=-1)
    weights = np.stack([(1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy], axis=-1)
    return indices, weights


def _corners(
    height: int, width: int, s: np.ndarray, t: np.ndarray, repeat: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """GL LINEAR's two columns, two rows and fractions (fx, fy) at texture coordinates (s, t)."""
    # Texel space: texel j covers [j, j+1), its centre is at j + 0.5.
    px = np.asarray(s, dtype=np.float64) * width - 0.5
    py = np.asarray(t, dtype=np.float64) * height - 0.5
    x0 = np.floor(px)
    y0 = np.floor(py)
    fx = px - x0
    fy = py - y0
    x0 = x0.astype(np.int64)
    y0 = y0.astype(np.int64)
    if repeat:
        c0, c1, r0, r1 = x0 % width, (x0 + 1) % width, y0 % height, (y0 + 1) % height
    else:
        c0, c1 = np.clip(x0, 0, width - 1), np.clip(x0 + 1, 0, width - 1)
        r0, r1 = np.clip(y0, 0, height - 1), np.clip(y0 + 1, 0, height - 1)
    return c0, c1, r0, r1, fx, fy
