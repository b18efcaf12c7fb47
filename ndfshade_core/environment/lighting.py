"""The resolved environment as renderers use it: radiance, placement, lookups and quadrature sets.

E(l) is the bilinear interpolant of the texel values in (u, v) (GL LINEAR: u wraps, v clamps at
the poles' rows), so the reference and the GL tiers light with the same function. The
`blurred` background is the image area-averaged to BLUR_WIDTH × BLUR_WIDTH/2 texels, looked up
the same way.

For the reference tier's quadrature (ndfshade_core/render/reference.py) E is split exactly
into a *sparse* part, the bilinear interpolant of the few texels far brighter than the mean (a
sun, a hot texel), each a tent over its 2×2 texel neighbourhood, and the smooth rest, looked up
bilinearly or summed on a coarse lighting grid. The sparse part is integrated as an area
source (`sparse_area_lights`): sub-texel directional lights of E_sparse × their exact solid
angle. The GL tiers take each sparse texel as one light of E Ω from its centre (`QuadratureSet`'s
`sparse_*`, the same lights at one sub-texel per texel).

A map coarser than a lighting grid is first `supersampled`: E evaluated at sub-texel centres,
so a coarse map's power is spread over the sphere where E puts it, not gathered at its few
texel centres.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..ndf.normalize import LUMINANCE_WEIGHTS
from .load import load_radiance
from .mapping import direction_to_uv, rotate_about_y, texel_directions, texel_solid_angles, uv_to_direction
from .spec import EnvironmentSpec

BLUR_WIDTH = 32
SPARSE_RATIO = 20.0
"""A texel whose luminance exceeds this many times the environment's mean is sparse."""
SPARSE_MAX = 64
DIFFUSE_GRID_HEIGHT = 64


@dataclass(frozen=True, eq=False)
class Environment:
    """Radiance E (H, W, 3) float32, intensity not applied, and how it is placed and shown."""

    radiance: np.ndarray
    intensity: float = 1.0
    rotation_deg: float = 0.0
    background: str = "environment"

    @property
    def dark(self) -> bool:
        """Intensity 0 or an all-zero map: the environment adds exactly 0 to every pixel it lights."""
        return self.intensity == 0 or not np.any(self.radiance)

    def to_environment_frame(self, d: np.ndarray) -> np.ndarray:
        """World directions → the image's frame (`mapping`: turned by −rotation_deg)."""
        return rotate_about_y(d, -self.rotation_deg)

    def lookup(self, d: np.ndarray) -> np.ndarray:
        """intensity × E(d) (..., 3) float64 for world directions d."""
        return self.intensity * sample_equirect(self.radiance, self.to_environment_frame(d))

    def background_radiance(self, d: np.ndarray, colour: tuple[float, float, float]) -> np.ndarray:
        """What uncovered pixels show looking along world d: E, the blurred E, or `colour`."""
        if self.background == "colour":
            return np.broadcast_to(np.asarray(colour, dtype=np.float64), np.shape(d)).copy()
        image = self.radiance if self.background == "environment" else blurred_radiance(self.radiance)
        return self.intensity * sample_equirect(image, self.to_environment_frame(d))


def resolve_environment(
    spec: EnvironmentSpec, base_dir: Path | None = None, radiance: np.ndarray | None = None
) -> Environment:
    """The spec with its radiance decoded (`radiance` given: an upload the server decoded)."""
    if radiance is None:
        radiance = load_radiance(spec, base_dir)
    return Environment(
        radiance=radiance, intensity=spec.intensity, rotation_deg=spec.rotation_deg, background=spec.background
    )


def sample_equirect(image: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Bilinear lookup of an equirectangular image at environment-frame directions, (..., 3) float64."""
    return bilinear_uv(image, *direction_to_uv(d))


def bilinear_uv(image: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """E at (u, v): the bilinear interpolant of the texels (u wraps, v clamps), (..., 3) float64."""
    height, width = image.shape[:2]
    px, py = np.asarray(u) * width - 0.5, np.asarray(v) * height - 0.5
    x0, y0 = np.floor(px), np.floor(py)
    fx, fy = (px - x0)[..., None], (py - y0)[..., None]
    x0, y0 = x0.astype(np.int64), y0.astype(np.int64)
    c0, c1 = x0 % width, (x0 + 1) % width
    r0, r1 = np.clip(y0, 0, height - 1) * width, np.clip(y0 + 1, 0, height - 1) * width
    flat = np.asarray(image, dtype=np.float64).reshape(height * width, -1)
    top = np.take(flat, r0 + c0, axis=0) * (1.0 - fx) + np.take(flat, r0 + c1, axis=0) * fx
    bottom = np.take(flat, r1 + c0, axis=0) * (1.0 - fx) + np.take(flat, r1 + c1, axis=0) * fx
    return top * (1.0 - fy) + bottom * fy


def area_resample(image: np.ndarray, height: int, width: int) -> np.ndarray:
    """The image averaged onto a coarser height × width equirectangular grid, weighted by solid
    angle, so every coarse texel holds the mean radiance of what it covers (power is kept)."""
    source_h, source_w = image.shape[:2]
    power = np.asarray(image, dtype=np.float64) * texel_solid_angles(source_h, source_w)[..., None]
    rows = _overlaps(source_h, height)
    cols = _overlaps(source_w, width)
    coarse_power = np.einsum("Jj,Ijc->IJc", cols, np.einsum("Ii,ijc->Ijc", rows, power))
    return coarse_power / texel_solid_angles(height, width)[..., None]


def supersampled(image: np.ndarray, min_height: int, min_width: int) -> np.ndarray:
    """E at the sub-texel centres of an (a H) × (b W) equirectangular grid, (aH, bW, 3) float64.

    a (b) is 1 where H ≥ min_height (W ≥ min_width), else the smallest even factor reaching it:
    even, so the sub-texel edges include the texel centres and E is linear across each sub-texel
    in u. A map at least that fine comes back as it is (float64).
    """
    height, width = image.shape[:2]
    rows, cols = _factor(height, min_height), _factor(width, min_width)
    if rows == cols == 1:
        return np.asarray(image, dtype=np.float64)
    u = (np.arange(width * cols) + 0.5) / (width * cols)
    v = (np.arange(height * rows) + 0.5) / (height * rows)
    return bilinear_uv(image, u[None, :], v[:, None])


def _factor(size: int, minimum: int) -> int:
    """1 if size ≥ minimum, else the smallest even k with k · size ≥ minimum."""
    if size >= minimum:
        return 1
    k = -(-minimum // size)
    return k + k % 2


def blurred_radiance(image: np.ndarray) -> np.ndarray:
    """The `blurred` background's image: area-averaged to BLUR_WIDTH × BLUR_WIDTH/2 (no finer than the source)."""
    height = min(BLUR_WIDTH // 2, image.shape[0])
    return area_resample(image, height, min(BLUR_WIDTH, image.shape[1]))


@dataclass(frozen=True)
class QuadratureSet:
    """The reference tier's split of intensity × E: `sparse_*` as lights, the rest smooth."""

    sparse_directions: np.ndarray
    """(K, 3) world directions of the sparse texels' centres."""
    sparse_radiance: np.ndarray
    """(K, 3) intensity × E Ω of each: the radiance of the directional light it stands for."""
    smooth: np.ndarray
    """(H, W, 3) E with the sparse texels set to 0 (intensity not applied)."""
    diffuse_directions: np.ndarray
    """(M, 3) world directions of the coarse lighting grid's texel centres."""
    diffuse_power: np.ndarray
    """(M, 3) intensity × mean smooth E × Ω of each coarse texel."""


def quadrature_set(environment: Environment) -> QuadratureSet:
    """Split the environment for the reference tier (module docstring)."""
    image = np.asarray(environment.radiance, dtype=np.float64)
    height, width = image.shape[:2]
    omega = texel_solid_angles(height, width)
    luminance = image @ LUMINANCE_WEIGHTS
    mean = float((luminance * omega).sum() / (4.0 * np.pi))
    order = np.argsort(luminance, axis=None)[::-1][:SPARSE_MAX]
    chosen = order[luminance.flat[order] > SPARSE_RATIO * mean] if mean > 0 else order[:0]
    rows, cols = np.unravel_index(chosen, (height, width))
    smooth = image.copy()
    smooth[rows, cols] = 0.0
    rotate = environment.rotation_deg
    sparse_directions = rotate_about_y(texel_directions(height, width)[rows, cols], rotate)
    sparse_radiance = environment.intensity * image[rows, cols] * omega[rows, cols][:, None]
    fine = supersampled(smooth, DIFFUSE_GRID_HEIGHT, 2 * DIFFUSE_GRID_HEIGHT)
    grid_h = min(DIFFUSE_GRID_HEIGHT, fine.shape[0])
    grid_w = min(2 * grid_h, fine.shape[1])
    coarse = area_resample(fine, grid_h, grid_w) * texel_solid_angles(grid_h, grid_w)[..., None]
    diffuse_directions = rotate_about_y(texel_directions(grid_h, grid_w), rotate).reshape(-1, 3)
    return QuadratureSet(
        sparse_directions, sparse_radiance, smooth, diffuse_directions, environment.intensity * coarse.reshape(-1, 3)
    )


def sparse_area_lights(
    environment: Environment, quadrature: QuadratureSet, subdivisions: int
) -> tuple[np.ndarray, np.ndarray]:
    """(directions (L, 3) world, radiance (L, 3)): the sparse part of intensity × E as an area source.

    E_sparse, the bilinear interpolant of the sparse texels alone (each a tent over its 2×2
    texel neighbourhood), is evaluated at the centres of `subdivisions`² sub-texels of every
    texel within one of a sparse texel; each is a directional light of intensity × E_sparse × its
    exact solid angle (those where E_sparse is 0 are left out). With one subdivision these are
    the sparse texels' centres with E Ω, the split's own lights (`QuadratureSet.sparse_*`).
    """
    sparse = np.asarray(environment.radiance, dtype=np.float64) - quadrature.smooth
    height, width = sparse.shape[:2]
    rows, cols = np.nonzero(np.any(sparse > 0, axis=-1))
    if len(rows) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    k = subdivisions
    offsets = np.arange(-k, 2 * k)  # the sub-texels of the texels before, at and after, per axis
    fine_rows = np.clip(rows[:, None] * k + offsets[None, :], 0, height * k - 1)
    fine_cols = (cols[:, None] * k + offsets[None, :]) % (width * k)
    pairs = np.unique(
        np.stack(np.broadcast_arrays(fine_rows[:, :, None], fine_cols[:, None, :]), axis=-1).reshape(-1, 2), axis=0
    )
    u, v = (pairs[:, 1] + 0.5) / (width * k), (pairs[:, 0] + 0.5) / (height * k)
    value = bilinear_uv(sparse, u, v)
    power = value * texel_solid_angles(height * k, width * k)[pairs[:, 0], 0][:, None]
    lit = np.any(power > 0, axis=-1)
    directions = rotate_about_y(uv_to_direction(u[lit], v[lit]), environment.rotation_deg)
    return directions, environment.intensity * power[lit]


def _overlaps(fine: int, coarse: int) -> np.ndarray:
    """(coarse, fine) fractions of each fine cell inside each coarse cell along one axis (rows sum to 1)."""
    fine_edges = np.arange(fine + 1) / fine
    coarse_edges = np.arange(coarse + 1) / coarse
    low = np.maximum(coarse_edges[:-1, None], fine_edges[None, :-1])
    high = np.minimum(coarse_edges[1:, None], fine_edges[None, 1:])
    return np.clip(high - low, 0.0, None) * fine
