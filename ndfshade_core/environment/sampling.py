"""Importance samples of the painted NDF: half vectors drawn from p(h)(n·h) dω_h = p dx dy.

Under the orthographic projection (`ndf/projection.py`) dω_h = dx dy / (n·h), so drawing h
with density p(h)(n·h) is drawing disk coordinates (x, y) with density p(x, y), and p is what
every renderer samples: the bilinear interpolant of the texels (`ndf/weights.py`). The tables
here sample that interpolant exactly (its luminance, Rec. 709, for a tinted NDF): the cells
between texel centres (`weights.cell_edges`, flat beyond the outermost centres as
CLAMP_TO_EDGE is) are picked through a marginal CDF over cell rows and a conditional CDF over
the cells of that row, and inside the cell the bilinear patch is inverted in closed form
(its marginal along u = −y is linear, and so is its conditional along x). The density of a
sample is then lum(p(x, y)) / M, M the interpolant's integral over the square, and a sample
outside the unit disk (no direction) carries density 0, i.e. it contributes nothing.

The GL tiers use one sample set for every pixel (Křivánek & Colbert, GPU Gems 3 ch. 20): the
points (x, y) live in the NDF's own frame, so they do not depend on the pixel. They come from
a Hammersley set, ξ1 = (i + ½)/N, ξ2 = radical inverse of i + 1/(2N).
`static/js/env/sampling.js` is the browser's port, step for step; `tests/vectors/env_sampling.json`
holds both to the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..ndf.normalize import LUMINANCE_WEIGHTS
from ..ndf.weights import cell_edges

MAX_ENV_SAMPLES = 1024


def check_env_samples(value: object, minimum: int = 1) -> int:
    """`value` if it is an integer sample count in [minimum, MAX_ENV_SAMPLES], else an error naming env_samples."""
    if isinstance(value, bool) or not isinstance(value, int) or not minimum <= value <= MAX_ENV_SAMPLES:
        raise InputError(f"must be an integer from {minimum} to {MAX_ENV_SAMPLES}", "env_samples")
    return value


@dataclass(frozen=True)
class SamplingTables:
    """The marginal/conditional CDFs of the cells between texel centres.

    `corners` is (H+1)×(W+1)×4 luminance at each cell's corners (x0,u0), (x1,u0), (x0,u1),
    (x1,u1); `row_cdf` (H+1) the cumulative cell-row masses; `column_cdf` (H+1)×(W+1) the
    cumulative masses within each row; `total` the interpolant's integral over the square.
    """

    x_edges: np.ndarray
    u_edges: np.ndarray
    corners: np.ndarray
    row_cdf: np.ndarray
    column_cdf: np.ndarray
    total: float


def build_tables(ndf_data: np.ndarray) -> SamplingTables:
    """Tables of an H×W×3 normalized NDF (`NormalizedNDF.data`); its luminance must not be all 0."""
    lum = np.asarray(ndf_data, dtype=np.float64) @ LUMINANCE_WEIGHTS
    height, width = lum.shape
    x_edges, u_edges = cell_edges(width), cell_edges(height)
    rows = np.clip(np.arange(height + 1) - 1, 0, height - 1), np.clip(np.arange(height + 1), 0, height - 1)
    cols = np.clip(np.arange(width + 1) - 1, 0, width - 1), np.clip(np.arange(width + 1), 0, width - 1)
    corners = np.stack(
        [lum[rows[0]][:, cols[0]], lum[rows[0]][:, cols[1]], lum[rows[1]][:, cols[0]], lum[rows[1]][:, cols[1]]],
        axis=-1,
    )
    area = np.diff(u_edges)[:, None] * np.diff(x_edges)[None, :]
    mass = area * (((corners[..., 0] + corners[..., 1]) + (corners[..., 2] + corners[..., 3])) * 0.25)
    column_cdf = np.cumsum(mass, axis=1)
    row_cdf = np.cumsum(column_cdf[:, -1])
    total = float(row_cdf[-1])
    if not total > 0:
        raise ValueError("the NDF's luminance is 0 everywhere: nothing to sample")
    return SamplingTables(x_edges, u_edges, corners, row_cdf, column_cdf, total)


def hammersley(count: int) -> np.ndarray:
    """count×2 points in [0, 1)²: ((i + ½)/N, radical inverse base 2 of i + 1/(2N))."""
    i = np.arange(count, dtype=np.uint64)
    bits = np.zeros(count, dtype=np.float64)
    scale = 0.5
    value = i.copy()
    while np.any(value):
        bits += (value & np.uint64(1)).astype(np.float64) * scale
        value >>= np.uint64(1)
        scale *= 0.5
    return np.stack([(np.arange(count) + 0.5) / count, bits + 0.5 / count], axis=1)


def sample_linear(xi: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """t in [0, 1] with density ∝ (1 − t) a + t b (a, b ≥ 0, not both 0) at CDF value xi.

    The root of the quadratic CDF in the form that never divides by a − b (pbrt-v4's SampleLinear).
    """
    denominator = a + np.sqrt((1.0 - xi) * a * a + xi * b * b)
    return np.where(denominator > 0, xi * (a + b) / np.where(denominator > 0, denominator, 1.0), xi)


def draw_samples(tables: SamplingTables, count: int) -> np.ndarray:
    """count×3 (x, y, density): the Hammersley set pushed through the tables (`invert`)."""
    return invert(tables, hammersley(count))


def invert(tables: SamplingTables, xi: np.ndarray) -> np.ndarray:
    """N×3 (x, y, density) of the points xi (N×2 in [0, 1)²) pushed through the tables.

    density = lum(p(x, y)) / total, the probability density per dx dy; 0 outside the disk.
    The path tracer's BSDF (`pathtrace.bsdf`) draws its half vectors here from random xi.
    """
    # The first row (then cell) whose cumulative mass exceeds the target: its own mass is > 0.
    target = xi[:, 0] * tables.total
    row = np.minimum(np.searchsorted(tables.row_cdf, target, side="right"), len(tables.row_cdf) - 1)
    below = np.where(row > 0, tables.row_cdf[np.maximum(row - 1, 0)], 0.0)
    xi_u = np.clip((target - below) / (tables.row_cdf[row] - below), 0.0, 1.0)
    cdf = tables.column_cdf
    column_target = xi[:, 1] * cdf[row, -1]
    column = np.minimum(_count_at_most(cdf, row, column_target), cdf.shape[1] - 1)
    left = np.where(column > 0, cdf[row, np.maximum(column - 1, 0)], 0.0)
    xi_x = np.clip((column_target - left) / (cdf[row, column] - left), 0.0, 1.0)
    a, b, c, d = np.moveaxis(tables.corners[row, column], -1, 0)
    fu = sample_linear(xi_u, a + b, c + d)
    fx = sample_linear(xi_x, (1.0 - fu) * a + fu * c, (1.0 - fu) * b + fu * d)
    x0, x1 = tables.x_edges[column], tables.x_edges[column + 1]
    u0, u1 = tables.u_edges[row], tables.u_edges[row + 1]
    x = x0 + fx * (x1 - x0)
    y = -(u0 + fu * (u1 - u0))
    value = (1.0 - fu) * ((1.0 - fx) * a + fx * b) + fu * ((1.0 - fx) * c + fx * d)
    density = np.where(x * x + y * y < 1.0, value / tables.total, 0.0)
    return np.stack([x, y, density], axis=1)


def _count_at_most(cdf: np.ndarray, row: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Per sample, how many entries of the non-decreasing cdf[row] are ≤ target: a binary search of
    all samples at once (log₂ W steps, where comparing whole rows costs N × W)."""
    low, high = np.zeros(len(row), dtype=np.int64), np.full(len(row), cdf.shape[1], dtype=np.int64)
    while np.any(low < high):
        middle = (low + high) // 2
        open_ = low < high
        at_most = cdf[row, np.minimum(middle, cdf.shape[1] - 1)] <= target
        low = np.where(open_ & at_most, middle + 1, low)
        high = np.where(open_ & ~at_most, middle, high)
    return low


def density(tables: SamplingTables, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The density per dx dy with which `invert` draws the disk point (x, y): the tables'
    bilinear luminance there over their total, 0 outside the unit disk; shaped like x."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    u = -y
    column = np.clip(np.searchsorted(tables.x_edges, x, side="right") - 1, 0, len(tables.x_edges) - 2)
    row = np.clip(np.searchsorted(tables.u_edges, u, side="right") - 1, 0, len(tables.u_edges) - 2)
    x0, x1 = tables.x_edges[column], tables.x_edges[column + 1]
    u0, u1 = tables.u_edges[row], tables.u_edges[row + 1]
    fx = np.clip((x - x0) / (x1 - x0), 0.0, 1.0)
    fu = np.clip((u - u0) / (u1 - u0), 0.0, 1.0)
    a, b, c, d = np.moveaxis(tables.corners[row, column], -1, 0)
    value = (1.0 - fu) * ((1.0 - fx) * a + fx * b) + fu * ((1.0 - fx) * c + fx * d)
    return np.where(x * x + y * y < 1.0, value / tables.total, 0.0)


def ndf_samples(ndf_data: np.ndarray, count: int) -> np.ndarray:
    """`draw_samples(build_tables(ndf_data), count)` as float32 count×4 (x, y, density, 0): the GL sample texture."""
    samples = np.zeros((count, 4), dtype=np.float32)
    samples[:, :3] = draw_samples(build_tables(ndf_data), count)
    return samples
