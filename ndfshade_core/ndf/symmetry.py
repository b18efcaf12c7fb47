"""Is an NDF isotropic? Decided by the exact error of the renderers' isotropic shortcut.

An isotropic NDF depends only on n·h, so the shaders may skip the tangent frame and look
p up at (r, 0) with r = sqrt(x² + y²) = sqrt(1 − (n·h)²). `isotropy_error` measures what that
shortcut changes: Σ_disk |p(x, y) − p(r, 0)| / Σ_disk p, with p(r, 0) bilinearly sampled.
"""

from __future__ import annotations

import numpy as np

from .projection import disk_mask, pixel_centres
from .sampling import sample_bilinear

ISOTROPY_TOLERANCE = 0.01


def isotropy_error(data: np.ndarray) -> float:
    """Relative L1 change of the NDF under the isotropic lookup (0 for a radial function)."""
    height, width = data.shape[:2]
    x, y = pixel_centres(height, width)
    inside = disk_mask(height, width)
    radial = sample_bilinear(data, np.sqrt(x * x + y * y)[inside], np.zeros(int(inside.sum())))
    total = float(data[inside].sum())
    return float(np.abs(data[inside] - radial).sum()) / total if total > 0 else 0.0


def is_isotropic(data: np.ndarray, tolerance: float = ISOTROPY_TOLERANCE) -> bool:
    """True when the isotropic shortcut changes the NDF by less than `tolerance` (relative L1)."""
    return isotropy_error(data) < tolerance
