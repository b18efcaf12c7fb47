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


def isotropy_error(data: np.ndarray) -> float:
    """max over disk texels of |p(x, y) − p(r, 0)| / max p (0 for a radial or empty NDF)."""
    height, width = data.shape[:2]
    x, y = pixel_centres(height, width)
    inside = disk_mask(height, width)
    peak = float(data[inside].max()) if inside.any() else 0.0
    if not peak > 0:
        return 0.0
    radial = sample_bilinear(data, np.sqrt(x * x + y * y)[inside], np.zeros(int(inside.sum())))
    return float(np.abs(data[inside] - radial).max()) / peak


def is_isotropic(data: np.ndarray, tolerance: float = ISOTROPY_TOLERANCE) -> bool:
    """True when the isotropic shortcut changes no texel by more than `tolerance` × peak."""
    return isotropy_error(data) <= tolerance
