"""The orthographic projection of the hemisphere of h onto the NDF image (seed Fig. 1).

x = h·t, y = h·b in [-1, 1]; row 0 is the top (y = +1), column 0 the left (x = -1);
pixel (i, j) of a W×H image has centre x = (2j+1)/W - 1, y = 1 - (2i+1)/H.
"""

from __future__ import annotations

import functools

import numpy as np


def pixel_centres(height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of every pixel centre as two H×W float64 arrays."""
    x = (2.0 * np.arange(width) + 1.0) / width - 1.0
    y = 1.0 - (2.0 * np.arange(height) + 1.0) / height
    return np.broadcast_to(x[None, :], (height, width)), np.broadcast_to(y[:, None], (height, width))


@functools.lru_cache(maxsize=16)
def _disk_mask(height: int, width: int) -> np.ndarray:
    x, y = pixel_centres(height, width)
    mask = x * x + y * y <= 1.0
    mask.flags.writeable = False
    return mask


def disk_mask(height: int, width: int) -> np.ndarray:
    """True where a pixel centre lies in the closed unit disk; other texels mean nothing.

    The array is cached per size and read-only.
    """
    return _disk_mask(height, width)


@functools.lru_cache(maxsize=16)
def disk_row_spans(height: int, width: int) -> tuple[tuple[int, int], ...]:
    """Per row, the half-open column range [start, stop) inside the disk (the disk is convex)."""
    mask = _disk_mask(height, width)
    spans = []
    for row in mask:
        inside = np.flatnonzero(row)
        spans.append((int(inside[0]), int(inside[-1]) + 1) if inside.size else (0, 0))
    return tuple(spans)


def half_vector_from_xy(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Local half vector (x, y, sqrt(1-x²-y²)) for points in the disk (z clamped at 0)."""
    z = np.sqrt(np.clip(1.0 - x * x - y * y, 0.0, None))
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def texture_coords(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """GL texture coordinates (s, t) of (x, y) for an image uploaded row 0 first.

    s = (x+1)/2 runs along columns; the first uploaded row sits at t = 0, and row 0 is
    y = +1, so t = (1-y)/2.
    """
    return (x + 1.0) * 0.5, (1.0 - y) * 0.5
