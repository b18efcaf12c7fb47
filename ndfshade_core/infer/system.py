"""The image as a linear function of the NDF texels (docs/model.md, "Paint by example").

In the reference tier a pixel's radiance is ka + Σ_lights [(kd/π) Li (n·l) + ks S (n·l) p(h)], and
p(h) is the bilinear interpolant of the texels at h's disk coordinates: so, per channel, the image
minus ambient and diffuse is A p, where row i holds, for every light, ks S (n·l) times the four
bilinear weights of pixel i's half vector. Only texels inside the disk are unknowns (the others are
0 in every NDF).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse

from ..material import Material
from ..ndf.projection import disk_mask
from ..ndf.sampling import bilinear_taps
from ..render.reference import SurfacePoints
from ..shading import Terms, diffuse, half_vector, local_half_vector_xy, specular_factor


@dataclass(frozen=True)
class LinearSystem:
    """Per channel, `matrices[c] @ p_c ≈ rhs[c]` over the used pixels; p_c the disk texels of an
    size×size NDF in row-major order (`unknowns` marks them in the full grid)."""

    matrices: tuple[sparse.csr_matrix, sparse.csr_matrix, sparse.csr_matrix]
    rhs: np.ndarray  # (3, rows)
    seen: np.ndarray  # (unknowns,): Σ over pixels and lights of each texel's bilinear weight
    unknowns: np.ndarray  # (size, size) bool
    lit_rows: np.ndarray  # (rows,) bool: a light's specular term reaches the pixel


def build_system(
    points: SurfacePoints, radiance: np.ndarray, material: Material, terms: Terms, size: int
) -> LinearSystem:
    """A p = target − ka − diffuse for `points` (the used pixels) and their target `radiance` (N, 3)."""
    n, t, b, v = points.n, points.t, points.b, points.v
    unknowns = disk_mask(size, size)
    column_of = np.full(size * size, -1, dtype=np.int64)
    column_of[unknowns.ravel()] = np.arange(int(unknowns.sum()))
    ks, f0 = np.asarray(material.ks, dtype=np.float64), np.asarray(material.f0, dtype=np.float64)
    rhs = np.asarray(radiance, dtype=np.float64) - np.asarray(material.ka, dtype=np.float64)
    rows_list, columns_list, weights_list, factors_list = [], [], [], []
    lit_rows = np.zeros(len(n), dtype=bool)
    for l, li in points.lights:
        rhs = rhs - diffuse(n, l, li, points.kd)
        factor = specular_factor(n, l, v, li, f0, terms, t, b)
        lit = np.flatnonzero(np.any(factor > 0, axis=-1))
        lit_rows[lit] = True
        h, _ = half_vector(l[lit], v[lit])
        x, y = local_half_vector_xy(h, t[lit], b[lit])
        indices, weights = bilinear_taps(size, size, x, y)
        columns = column_of[indices]
        keep = (columns >= 0) & (weights > 0)
        rows_list.append(np.broadcast_to(lit[:, None], indices.shape)[keep])
        columns_list.append(columns[keep])
        weights_list.append(weights[keep])
        factors_list.append((ks * factor[lit])[:, None, :].repeat(4, axis=1)[keep])
    rows, columns = np.concatenate(rows_list), np.concatenate(columns_list)
    weights, factors = np.concatenate(weights_list), np.concatenate(factors_list)
    shape = (len(n), int(unknowns.sum()))
    matrices = tuple(sparse.csr_matrix((weights * factors[:, c], (rows, columns)), shape=shape) for c in range(3))
    seen = np.bincount(columns, weights, minlength=shape[1])
    return LinearSystem(matrices, rhs.T.copy(), seen, unknowns, lit_rows)


def difference_operator(unknowns: np.ndarray) -> sparse.csr_matrix:
    """D with one row p_i − p_j per pair of 4-neighbouring disk texels: ‖D p‖² = pᵀ L p, L the graph
    Laplacian of the disk's texels (the smoothness prior, whose minimizer fills unseen texels
    harmonically: each the mean of its neighbours)."""
    index = np.full(unknowns.shape, -1, dtype=np.int64)
    index[unknowns] = np.arange(int(unknowns.sum()))
    pairs = []
    for a, b in ((index[:, :-1], index[:, 1:]), (index[:-1, :], index[1:, :])):
        both = (a >= 0) & (b >= 0)
        pairs.append(np.stack([a[both], b[both]], axis=1))
    pair = np.concatenate(pairs)
    count = len(pair)
    rows = np.repeat(np.arange(count), 2)
    values = np.tile([1.0, -1.0], count)
    return sparse.csr_matrix((values, (rows, pair.ravel())), shape=(count, int(unknowns.sum())))
