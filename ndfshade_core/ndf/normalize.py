"""NDF normalization: ∫ p(h)(n·h) dω = 1 for the p the renderers sample; scale and integral.

Under the orthographic projection of `projection.py`, dω = dx dy / (n·h), so the condition is
∫_disk p dx dy = 1, taken over the function the renderers actually sample (the bilinear
interpolant of the texels, 0 outside the disk), exactly, by the weights of `weights.py`.
Modes:
  luminance   one scale for all channels, from Rec. 709 luminance (keeps a tint);
  per-channel each channel integrates to 1 on its own;
  none        the raw bitmap, as in the seed; brightness comes from ks.
The largest texel a normalized NDF may hold is MAX_PEAK, so that every GL evaluation stays
finite in float32 (only `none` can reach it, with a float image of huge values).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .projection import disk_row_spans
from .weights import disk_weights

LUMINANCE_WEIGHTS = np.array([0.2126, 0.7152, 0.0722])
NORMALIZE_MODES = ("luminance", "per-channel", "none")
# ks ≤ 1e6 (material.MAX_COEFFICIENT) times S·(n·l) ≤ Li/(π ε²) ≈ 3.2e13 for Li ≤ 1e6
# (shading.py) times p ≤ 1e18 is 3.2e37, summed over 4 lights still below float32's 3.4e38.
MAX_PEAK = 1e18


@dataclass(frozen=True)
class NormalizedNDF:
    """A normalized NDF: H×W×3 float64 texels (0 outside the disk) and how they were made.

    `scale` multiplies the raw texels (3 values, equal except in per-channel mode);
    `integral` is the raw disk integral of the sampled NDF the scale came from (luminance,
    or per channel).
    """

    data: np.ndarray
    scale: tuple[float, float, float]
    integral: tuple[float, float, float]
    mode: str

    @property
    def peak(self) -> float:
        """Largest texel value; the GL renderers store data/peak and pass peak as a uniform."""
        return float(self.data.max())


def normalize_ndf(raw: np.ndarray, mode: str = "luminance", field: str = "ndf.image") -> NormalizedNDF:
    """Normalize an H×W or H×W×3 raw NDF; errors name `field`.

    Three passes over the image: a matrix-vector product with the sampling weights gives
    the channel integrals (and propagates any NaN/Inf, anywhere, since 0·Inf is NaN), a min
    finds negatives, and one scaled copy zeroes the texels outside the disk row by row.
    """
    if mode not in NORMALIZE_MODES:
        raise InputError(
            f"unknown normalization mode {mode!r} (use one of {', '.join(NORMALIZE_MODES)})", "ndf.normalize"
        )
    raw = np.asarray(raw, dtype=np.float64)
    if raw.ndim == 2:
        raw = np.repeat(raw[:, :, None], 3, axis=2)
    if raw.ndim != 3 or raw.shape[2] != 3 or raw.shape[0] < 1 or raw.shape[1] < 1:
        raise InputError(f"NDF must be H×W or H×W×3, got shape {raw.shape}", field)
    height, width = raw.shape[:2]
    flat = np.ascontiguousarray(raw).reshape(-1, 3)
    with np.errstate(invalid="ignore", over="ignore"):
        channel_sums = _flat_weights(height, width) @ flat
    if not np.all(np.isfinite(channel_sums)):
        raise InputError("NDF image contains NaN or Inf values", field)
    if flat.min() < 0:
        raise InputError("NDF image contains negative values", field)
    if mode == "per-channel":
        if np.any(channel_sums <= 0):
            dead = ", ".join("RGB"[c] for c in np.flatnonzero(channel_sums <= 0))
            raise InputError(
                f"NDF channel {dead} is zero inside the disk; per-channel "
                "normalization needs every channel painted (or use luminance)",
                field,
            )
        red, green, blue = (float(s) for s in channel_sums)
        integral = (red, green, blue)
        scale = (1.0 / red, 1.0 / green, 1.0 / blue)
    else:
        luminance_integral = float(channel_sums @ LUMINANCE_WEIGHTS)
        if not luminance_integral > 0:
            raise InputError("NDF is empty: its integral over the unit disk is 0 (paint inside the circle)", field)
        integral = (luminance_integral,) * 3
        scale = (1.0 / luminance_integral,) * 3 if mode == "luminance" else (1.0, 1.0, 1.0)
    data = raw * scale[0] if scale[0] == scale[1] == scale[2] else raw * np.array(scale)
    for row, (start, stop) in enumerate(disk_row_spans(height, width)):
        data[row, :start] = 0.0
        data[row, stop:] = 0.0
    # A normalizing mode's peak is at most 1 / (the smallest disk texel's weight), 8.4e6
    # at 4096²; only `none` keeps raw values, so only it needs the extra pass.
    peak = float(data.max()) if mode == "none" else 0.0
    if peak > MAX_PEAK:
        raise InputError(
            f"NDF peak {peak:.3g} is above {MAX_PEAK:.0e}, where GL float32 shading would "
            f"overflow (normalize: {mode}); use luminance or per-channel, or scale the image",
            field,
        )
    return NormalizedNDF(data=data, scale=scale, integral=integral, mode=mode)


@functools.lru_cache(maxsize=16)
def _flat_weights(height: int, width: int) -> np.ndarray:
    """The sampling weights as a flat vector, for the integral's matrix-vector product."""
    return np.ascontiguousarray(disk_weights(height, width)).ravel()
