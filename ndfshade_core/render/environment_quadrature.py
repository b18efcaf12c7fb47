"""The environment's share of the reference tier: deterministic quadrature, float64, no noise.

With the split of `environment.lighting.quadrature_set` (E = smooth + sparse):

* sparse texels (a sun, a hot texel) are an area source, the bilinear tents of their texels,
  integrated by sub-texel directional lights (`lighting.sparse_area_lights`) shaded by
  `shading.radiance` like the scene's lights (the caller adds them there); the sub-texels are
  at most an eighth of the NDF's texel, seen in l, apart (`sparse_subdivisions`), so a lobe as
  sharp as the painted NDF can be is resolved across the sun;
* diffuse of the smooth part: (kd/π) Σ_k E_k Ω_k (n·l_k)⁺ over a coarse, power-preserving
  lighting grid (`shading.diffuse_irradiance`);
* specular of the smooth part: a sum over the normalized NDF's disk, h = x t + y b + z n,
  l = reflect(v, h) = 2(h·v)h − v, dω_l = 4(h·v) dω_h, dω_h = dx dy/(n·h), E(l) looked up
  bilinearly and the BRDF from `shading.specular_factor`.

The disk is sampled on a fine grid: an NDF at least FINE_SIDE a side by its texels with the
exact weights of its bilinear interpolant (ndf/weights.py), a smaller one by the midpoints of
sub-cells aligned with its bilinear cells (exact for p too, as in analysis/albedo.py). The grid is
summed in blocks:
each block is one sample of its mass Σ p dx dy at its mass centroid (exact where the rest of the
integrand is linear over it). Where the integrand is not smooth over a block its fine samples are
used instead: where l lies within a band about the horizon (n·l = 0 cuts the integrand off), and
where l looks at an edge of E (luminance within a block's footprint spanning more than
ROUGH_STEP × the mean: a sun's glow, a horizon, a soft box). docs/environment.md, "Environment
lighting", gives the convergence checks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..environment.lighting import Environment, QuadratureSet, sample_equirect
from ..environment.mapping import direction_to_uv
from ..ndf.normalize import LUMINANCE_WEIGHTS
from ..ndf.projection import pixel_centres
from ..ndf.sampling import sample_bilinear
from ..ndf.weights import disk_weights
from ..shading import EPSILON, Terms, diffuse_irradiance, dot, specular_factor

PAIRS_PER_CHUNK = 1 << 17  # point × sample pairs per chunk (about 50 ms here): the stretch between checkpoints
FINE_SIDE = 256
BLOCK_SIDE = 64
HORIZON_BAND = 3.0
"""Blocks whose n·l is within this many block widths of 0 are refined."""
ROUGH_STEP = 0.25
SPARSE_SPACING = 0.125
"""Sub-texels of a sparse texel are at most this fraction of the NDF texel's width in l apart."""
SPARSE_MAX_SUBDIVISIONS = 16


@dataclass(frozen=True, eq=False)
class NdfQuadrature:
    """Blocks (S) of the fine disk grid and their C fine samples each; h local (n = z)."""

    local: np.ndarray  # (S, 3) mass centroids
    mass: np.ndarray  # (S, 3) Σ p dx dy
    child_local: np.ndarray  # (S, C, 3)
    child_mass: np.ndarray  # (S, C, 3)
    width: float  # a block's side in disk units


def sparse_subdivisions(ndf_shape: tuple[int, int], environment_shape: tuple[int, int]) -> int:
    """Sub-texels per side of an environment texel for `lighting.sparse_area_lights`.

    p is the bilinear interpolant of texels 2/N apart on the disk, about 2/N rad in h at its
    centre and 4/N in l = reflect(v, h): no lobe varies faster. The texel's widest side
    (π/H in v, 2π/W in u at the equator) is cut until sub-texels are SPARSE_SPACING of that
    apart: 1 (the texel's centre, a point light) where the NDF's texel in l is at least 1/SPARSE_SPACING
    texels wide, else an even count (E is then linear across each sub-texel), at most
    SPARSE_MAX_SUBDIVISIONS.
    """
    ndf_step = 4.0 / max(ndf_shape)
    height, width = environment_shape
    texel = max(np.pi / height, 2.0 * np.pi / width)
    k = int(np.ceil(texel / (SPARSE_SPACING * ndf_step) - 1e-9))
    return 1 if k <= 1 else min(SPARSE_MAX_SUBDIVISIONS, k + k % 2)


def ndf_quadrature(ndf: np.ndarray, fine_side: int | None = None, block_side: int | None = None) -> NdfQuadrature:
    """The two-level sample set of an H×W NDF (module docstring; default sides FINE_SIDE, BLOCK_SIDE);
    blocks without mass are left out."""
    fine_side, block_side = fine_side or FINE_SIDE, block_side or BLOCK_SIDE
    height, width = ndf.shape[:2]
    if max(height, width) >= fine_side:  # the texels themselves, with their exact bilinear weights
        fh, fw = height, width
        x, y = pixel_centres(height, width)
        mass = ndf * disk_weights(height, width)[..., None]
    else:
        sub = 2 * -(-fine_side // (2 * max(height, width)))
        fh, fw = height * sub, width * sub
        x, y = np.meshgrid(-1.0 + (np.arange(fw) + 0.5) * 2.0 / fw, 1.0 - (np.arange(fh) + 0.5) * 2.0 / fh)
        mass = sample_bilinear(ndf, x, y) * ((x * x + y * y < 1.0) * (4.0 / (fh * fw)))[..., None]
    k = max(1, -(-max(fh, fw) // block_side))
    rows, cols = -(-fh // k), -(-fw // k)
    z = np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0))
    fine_local = _blocks(np.stack([x, y, z], axis=-1), k, rows, cols)
    fine_mass = _blocks(mass, k, rows, cols)
    weight = fine_mass @ LUMINANCE_WEIGHTS
    weight = np.where(weight > 0, weight, fine_mass.sum(axis=-1))
    total = weight.sum(axis=1)
    keep = total > 0
    centre = np.einsum("sc,scj->sj", weight[keep], fine_local[keep, :, :2]) / total[keep, None]
    local = np.concatenate([centre, np.sqrt(np.maximum(1.0 - (centre**2).sum(-1), 0.0))[:, None]], axis=-1)
    return NdfQuadrature(local, fine_mass[keep].sum(axis=1), fine_local[keep], fine_mass[keep], 2.0 * k / fw)


def _blocks(a: np.ndarray, k: int, rows: int, cols: int) -> np.ndarray:
    """(rows·cols, k², ...) k × k blocks of an (H, W, ...) array, zero-padded at the edges."""
    padded = np.zeros((rows * k, cols * k) + a.shape[2:])
    padded[: a.shape[0], : a.shape[1]] = a
    split = padded.reshape(rows, k, cols, k, *a.shape[2:]).swapaxes(1, 2)
    return split.reshape(rows * cols, k * k, *a.shape[2:])


def environment_specular(
    n: np.ndarray,
    t: np.ndarray,
    b: np.ndarray,
    v: np.ndarray,
    environment: Environment,
    quadrature: QuadratureSet,
    ks: np.ndarray,
    f0: np.ndarray,
    ndf: np.ndarray,
    terms: Terms,
    checkpoint: Callable[[], None] | None = None,
) -> np.ndarray:
    """ks ∫ E_smooth(l) S(l,v) p(h) (n·l) dω_l per point, (N, 3); `checkpoint` is called before each
    chunk of point × sample pairs (it raises to stop the work)."""
    samples = ndf_quadrature(ndf)
    out = np.zeros(n.shape)
    if len(samples.mass) == 0:
        return out
    frame = (n, t, b, v)
    band = HORIZON_BAND * samples.width
    rough = _rough_texels(quadrature.smooth, samples.width)
    step = max(1, PAIRS_PER_CHUNK // len(samples.mass))
    fine_step = max(1, PAIRS_PER_CHUNK // samples.child_mass.shape[1])
    for start in range(0, len(n), step):
        if checkpoint is not None:
            checkpoint()
        index = np.arange(start, min(start + step, len(n)))
        coarse, nl, l = _contributions(
            frame, index, samples.local[None], samples.mass[None], environment, quadrature.smooth, f0, terms
        )
        near_p, near_s = np.nonzero((np.abs(nl) < band) | _looks_at(rough, environment.to_environment_frame(l)))
        coarse[near_p, near_s] = 0.0
        out[index] = coarse.sum(axis=1)
        for first in range(0, len(near_p), fine_step):
            if checkpoint is not None:
                checkpoint()
            p, s = near_p[first : first + fine_step], near_s[first : first + fine_step]
            fine, _, _ = _contributions(
                frame,
                index[p],
                samples.child_local[s],
                samples.child_mass[s],
                environment,
                quadrature.smooth,
                f0,
                terms,
            )
            np.add.at(out, index[p], fine.sum(axis=1))
    return ks * out


def _contributions(
    frame: tuple[np.ndarray, ...],
    index: np.ndarray,
    local: np.ndarray,
    mass: np.ndarray,
    environment: Environment,
    smooth: np.ndarray,
    f0: np.ndarray,
    terms: Terms,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """S·(n·l)·E(l)·dω_l·p per pair of the points `index` (A,) and samples (A or 1, M, 3), n·l and l."""
    n, t, b, v = (a[index, None] for a in frame)
    h = local[..., 0:1] * t + local[..., 1:2] * b + local[..., 2:3] * n
    hv = dot(h, v)
    l = 2.0 * hv[..., None] * h - v
    e = environment.intensity * sample_equirect(smooth, environment.to_environment_frame(l))
    jacobian = 4.0 * np.maximum(hv, 0.0) / np.maximum(local[..., 2], EPSILON)
    return specular_factor(n, l, v, e, f0, terms, t, b) * mass * jacobian[..., None], dot(n, l), l


def _rough_texels(smooth: np.ndarray, block_width: float) -> np.ndarray:
    """(H, W) bool: texels whose neighbourhood of a block's footprint in l (about 2 block widths)
    spans more luminance than ROUGH_STEP × the mean: an edge a block's one sample would alias."""
    from scipy.ndimage import maximum_filter, minimum_filter

    height, width = smooth.shape[:2]
    luminance = smooth @ LUMINANCE_WEIGHTS
    mean = float(luminance.mean())
    if mean <= 0:
        return np.zeros((height, width), bool)
    size = 2 * int(np.ceil(2.0 * block_width / (np.pi / height))) + 1
    spread = maximum_filter(luminance, size=size, mode=("nearest", "wrap")) - minimum_filter(
        luminance, size=size, mode=("nearest", "wrap")
    )
    return spread > ROUGH_STEP * mean


def _looks_at(mask: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The mask at the texel each environment-frame direction d (..., 3) falls in."""
    height, width = mask.shape
    u, v = direction_to_uv(d)
    return mask[np.clip((v * height).astype(np.int64), 0, height - 1), (u * width).astype(np.int64) % width]


def environment_diffuse(n: np.ndarray, quadrature: QuadratureSet, kd: np.ndarray) -> np.ndarray:
    """(kd/π) Σ_k E_k Ω_k (n·l_k)⁺ over the coarse lighting grid, (N, 3)."""
    directions, power = quadrature.diffuse_directions, quadrature.diffuse_power
    irradiance = np.zeros(n.shape)
    step = max(1, PAIRS_PER_CHUNK // max(1, len(directions)))
    for start in range(0, len(n), step):
        cosines = np.maximum(n[start : start + step] @ directions.T, 0.0)
        irradiance[start : start + step] = cosines @ power
    return diffuse_irradiance(irradiance, kd)
