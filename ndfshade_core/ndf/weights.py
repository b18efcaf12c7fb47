"""Integration weights of the NDF as the renderers sample it, so normalization is exact.

Every renderer reads p through the bilinear interpolant of the texels (GL LINEAR with
CLAMP_TO_EDGE; `sampling.sample_bilinear`), and texels whose centre lies outside the unit
disk are 0. That function is linear in the texels, so its disk integral is a weighted sum,
∫_disk p dx dy = Σ w_ij p_ij, where w_ij integrates texel (i, j)'s bilinear basis (a tent
between neighbouring texel centres, flat beyond the outermost ones) over the disk. Cells
(rectangles between texel centres) wholly inside the disk give each corner a quarter of
their area; cells the rim crosses are integrated by Gauss–Legendre quadrature in θ = asin u,
split where the rim meets a cell side, so every piece is smooth and the quadrature exact to
rounding. A midpoint sum (w = texel area) would miss what the interpolant loses at the rim,
where painted rim texels blend with the zeroed outside (velvet at 32²: 10 %).

Both axes are handled alike in (x, u) with u = −y, since row 0 is the top (y = +1).
`static/js/ndf/weights.js` is the browser's port, step for step.
"""

from __future__ import annotations

import functools

import numpy as np

from .projection import disk_mask

# 8-point Gauss–Legendre on [-1, 1]; the same literals as static/js/ndf/weights.js.
GAUSS_NODES = np.array(
    [
        -0.9602898564975362,
        -0.7966664774136267,
        -0.525532409916329,
        -0.18343464249564978,
        0.18343464249564978,
        0.525532409916329,
        0.7966664774136267,
        0.9602898564975362,
    ]
)
GAUSS_WEIGHTS = np.array(
    [
        0.10122853629037706,
        0.22238103445337443,
        0.3137066458778869,
        0.36268378337836166,
        0.36268378337836166,
        0.3137066458778869,
        0.22238103445337443,
        0.10122853629037706,
    ]
)


def cell_edges(count: int) -> np.ndarray:
    """[-1, c_0, …, c_{n-1}, 1]: the texel centres along one axis with the image's borders."""
    return np.concatenate([[-1.0], (2.0 * np.arange(count) + 1.0) / count - 1.0, [1.0]])


def disk_weights(height: int, width: int) -> np.ndarray:
    """H×W weights w with Σ w·p = ∫_disk bilinear(p) dx dy for texels 0 outside the disk.

    Texels whose centre is outside the disk get weight 0 (their value is forced to 0).
    Cached per size; the array is read-only.
    """
    return _disk_weights(height, width)


@functools.lru_cache(maxsize=16)
def _disk_weights(height: int, width: int) -> np.ndarray:
    ex, eu = cell_edges(width), cell_edges(height)
    x0, x1 = ex[:-1], ex[1:]
    near_x = np.where((x0 <= 0) & (x1 >= 0), 0.0, np.minimum(np.abs(x0), np.abs(x1)))
    far_x = np.maximum(np.abs(x0), np.abs(x1))
    col_low = np.clip(np.arange(width + 1) - 1, 0, width - 1)
    col_high = np.clip(np.arange(width + 1), 0, width - 1)
    weights = np.zeros((height, width))
    for k in range(height + 1):
        u0, u1 = eu[k], eu[k + 1]
        near_u = 0.0 if u0 <= 0 <= u1 else min(abs(u0), abs(u1))
        far_u = max(abs(u0), abs(u1))
        inside = far_x**2 + far_u**2 <= 1.0
        crossing = (near_x**2 + near_u**2 < 1.0) & ~inside
        area = (x1 - x0) * (u1 - u0)
        # ∫∫ 1, fx, fu, fx·fu over cell ∩ disk, with fx, fu the cell's bilinear fractions
        m00 = np.where(inside, area, 0.0)
        m10, m01, m11 = m00 / 2.0, m00 / 2.0, m00 / 4.0
        if np.any(crossing):
            q = _crossing_moments(x0[crossing], x1[crossing], u0, u1)
            for moment, value in zip((m00, m10, m01, m11), q):
                moment[crossing] = value
        row_low, row_high = max(k - 1, 0), min(k, height - 1)
        weights[row_low] += np.bincount(col_low, m00 - m10 - m01 + m11, width) + np.bincount(col_high, m10 - m11, width)
        weights[row_high] += np.bincount(col_low, m01 - m11, width) + np.bincount(col_high, m11, width)
    weights[~disk_mask(height, width)] = 0.0
    weights.flags.writeable = False
    return weights


def _crossing_moments(x0: np.ndarray, x1: np.ndarray, u0: float, u1: float) -> tuple[np.ndarray, ...]:
    """The four moments over [x0, x1] × [u0, u1] ∩ disk for cells the rim crosses.

    With u = sin θ the disk's half-width at u is cos θ, smooth in θ; the integrand's only
    kinks are where cos θ = |x0| or |x1|, so the θ-range is split there.
    """
    theta_a, theta_b = np.arcsin(max(u0, -1.0)), np.arcsin(min(u1, 1.0))
    kinks = np.stack(
        [np.arccos(np.abs(x0)), -np.arccos(np.abs(x0)), np.arccos(np.abs(x1)), -np.arccos(np.abs(x1))], axis=1
    )
    points = np.sort(
        np.concatenate(
            [np.full((len(x0), 1), theta_a), np.full((len(x0), 1), theta_b), np.clip(kinks, theta_a, theta_b)], axis=1
        ),
        axis=1,
    )
    mid = (points[:, 1:] + points[:, :-1]) / 2.0
    half = (points[:, 1:] - points[:, :-1]) / 2.0
    theta = mid[..., None] + half[..., None] * GAUSS_NODES
    weight = half[..., None] * GAUSS_WEIGHTS * np.cos(theta)  # dθ weight × du/dθ
    half_width = np.cos(theta)
    lo, hi = x0[:, None, None], x1[:, None, None]
    a = np.maximum(lo, -half_width)
    b = np.minimum(hi, half_width)
    length = np.maximum(b - a, 0.0)
    first = np.where(length > 0, ((b - lo) ** 2 - (a - lo) ** 2) / (2.0 * (hi - lo)), 0.0)  # ∫ fx dx
    fu = (np.sin(theta) - u0) / (u1 - u0)
    axes = (1, 2)
    return (
        (weight * length).sum(axes),
        (weight * first).sum(axes),
        (weight * fu * length).sum(axes),
        (weight * fu * first).sum(axes),
    )
