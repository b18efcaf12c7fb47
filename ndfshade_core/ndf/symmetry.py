"""Is an NDF isotropic? Decided by the largest change the renderers' isotropic shortcut makes.

An isotropic NDF depends only on n·h, so the shaders may skip the tangent frame and look
p up at (r, 0) with r = |n × h| = sqrt(x² + y²). `isotropy_error` is the largest change that
shortcut makes at any texel centre in the disk, relative to the NDF's peak:
max |p(x, y) − p(r, 0)| / max p, with p(r, 0) bilinearly sampled as the renderers do. A
maximum, not an average, so no painted feature (a glint, a scratch) taller than
ISOTROPY_TOLERANCE of the peak can be erased by the shortcut, however little mass it holds.
"""

from __future__ import annotations

import numpy as np

from .projection import disk_mask, pixel_centres
from .sampling import sample_bilinear

ISOTROPY_TOLERANCE = 0.01
ISOTROPY_MODES = ("auto", "anisotropic")


ROWS_PER_BLOCK = 256
"""Rows compared at a time: a 4096² NDF is checked in 16 blocks instead of one 16M-texel copy."""


def isotropy_error(data: np.ndarray) -> float:
    """max over disk texels of |p(x, y) − p(r, 0)| / max p (0 for a radial or empty NDF)."""
    height, width = data.shape[:2]
    x, y = pixel_centres(height, width)
    inside = disk_mask(height, width)
    centre_row = sample_bilinear(data, (np.arange(width) + 0.5) * 2.0 / width - 1.0, np.zeros(width))
    peak = change = 0.0
    for start in range(0, height, ROWS_PER_BLOCK):
        rows = slice(start, start + ROWS_PER_BLOCK)
        mask = inside[rows]
        if not mask.any():
            continue
        values = data[rows][mask]
        radial = _radial_profile(centre_row, np.hypot(x[rows], y[rows])[mask])
        peak = max(peak, float(values.max()))
        change = max(change, float(np.abs(values - radial).max()))
    return change / peak if peak > 0 else 0.0


def _radial_profile(centre_row: np.ndarray, r: np.ndarray) -> np.ndarray:
    """p(r, 0) as `sample_bilinear` gives it, in O(n): every lookup lies on the row y = 0, whose
    vertical blend (`centre_row`, W×C at the texel columns) is done once; the horizontal one is a
    clamped 1-D interpolation."""
    width = centre_row.shape[0]
    columns = (r + 1.0) * 0.5 * width - 0.5
    return np.stack(
        [np.interp(columns, np.arange(width), centre_row[:, c]) for c in range(centre_row.shape[1])], axis=-1
    )


def is_isotropic(data: np.ndarray, tolerance: float = ISOTROPY_TOLERANCE) -> bool:
    """True when the isotropic shortcut changes no texel by more than `tolerance` × peak."""
    return isotropy_error(data) <= tolerance
