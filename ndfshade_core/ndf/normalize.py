"""NDF normalization: make ∫∫_disk p dx dy = 1 (DESIGN §2), reporting scale and integral.

Under the orthographic projection dω = dx dy / (n·h), so ∫ p(h)(n·h) dω = 1 is the plain
disk integral of the texels. Modes:
  luminance   one scale for all channels, from Rec. 709 luminance (keeps a tint);
  per-channel each channel integrates to 1 on its own;
  none        the raw bitmap, as in the seed; brightness comes from ks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .projection import disk_mask, texel_area

LUMINANCE_WEIGHTS = np.array([0.2126, 0.7152, 0.0722])
NORMALIZE_MODES = ("luminance", "per-channel", "none")


@dataclass(frozen=True)
class NormalizedNDF:
    """A normalized NDF: H×W×3 float64 texels (0 outside the disk) and how they were made.

    `scale` multiplies the raw texels (3 values, equal except in per-channel mode);
    `integral` is the raw disk integral the scale came from (luminance, or per channel).
    """

    data: np.ndarray
    scale: tuple[float, float, float]
    integral: tuple[float, float, float]
    mode: str

    @property
    def peak(self) -> float:
        """Largest texel value; the GL renderers store data/peak and pass peak as a uniform."""
        return float(self.data.max())


def check_ndf_values(raw: np.ndarray, field: str = "ndf.image") -> None:
    """Reject NaN/Inf and negative texels with one clear line."""
    if not np.all(np.isfinite(raw)):
        raise InputError("NDF image contains NaN or Inf values", field)
    if np.any(raw < 0):
        raise InputError("NDF image contains negative values", field)


def normalize_ndf(raw: np.ndarray, mode: str = "luminance", field: str = "ndf.image") -> NormalizedNDF:
    """Normalize an H×W or H×W×3 raw NDF; errors name `field`."""
    if mode not in NORMALIZE_MODES:
        raise InputError(f"unknown normalization mode {mode!r} (use one of {', '.join(NORMALIZE_MODES)})",
                         "ndf.normalize")
    raw = np.asarray(raw, dtype=np.float64)
    if raw.ndim == 2:
        raw = np.repeat(raw[:, :, None], 3, axis=2)
    if raw.ndim != 3 or raw.shape[2] != 3 or raw.shape[0] < 1 or raw.shape[1] < 1:
        raise InputError(f"NDF must be H×W or H×W×3, got shape {raw.shape}", field)
    check_ndf_values(raw, field)
    height, width = raw.shape[:2]
    inside = disk_mask(height, width)
    data = np.where(inside[:, :, None], raw, 0.0)
    area = texel_area(height, width)
    channel_sums = data.reshape(-1, 3).sum(axis=0) * area
    if mode == "per-channel":
        if np.any(channel_sums <= 0):
            dead = ", ".join("RGB"[c] for c in np.flatnonzero(channel_sums <= 0))
            raise InputError(f"NDF channel {dead} is zero inside the disk; per-channel "
                             "normalization needs every channel painted (or use luminance)", field)
        integral = tuple(float(s) for s in channel_sums)
        scale = tuple(1.0 / s for s in integral)
    else:
        luminance_integral = float(channel_sums @ LUMINANCE_WEIGHTS)
        if not luminance_integral > 0:
            raise InputError("NDF is empty: its integral over the unit disk is 0 "
                             "(paint inside the circle)", field)
        integral = (luminance_integral,) * 3
        scale = (1.0 / luminance_integral,) * 3 if mode == "luminance" else (1.0, 1.0, 1.0)
    return NormalizedNDF(data=data * np.array(scale), scale=scale, integral=integral, mode=mode)
