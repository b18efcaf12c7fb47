"""What the GL tiers read of an environment: the sparse/smooth split, mips, irradiance.

All are made on the CPU, the same way in Python and in the browser (`static/js/env/prefilter.js`,
checked by `tests/vectors/env_prefilter.json`), so no GL's own mipmap generation (which
float textures do not always allow in WebGL2) enters the image.

Mip chain: level k+1 is level k halved (GL's sizes, floor(w/2) × floor(h/2), at least 1), each
texel the mean of its 2×2 block (a trailing odd row or column is dropped).

Irradiance: I(n) = ∫ E(l) max(n·l, 0) dω_l, the diffuse term being kd/π · intensity · I(n).
A map coarser than the blocks (fewer than BLOCK_ROWS rows or BLOCK_COLUMNS columns) is first
`lighting.supersampled` to at least that grid, E (the bilinear interpolant) at sub-texel
centres, so its power lies where E puts it (a 1×1 map is then uniform, not one block at the
horizon). E is then summed into at most BLOCK_ROWS × BLOCK_COLUMNS blocks of whole texels, each block
its radiant sum R = Σ E Ω (Ω the exact texel solid angles) at the luminance-weighted mean
direction of its texels, so a single bright texel (a sun) keeps its exact direction; then
I(n) = Σ_blocks R max(n·D, 0) at the texel centres of an IRRADIANCE_HEIGHT × IRRADIANCE_WIDTH
equirectangular map, read bilinearly by env.glsl.

Split: the few texels far brighter than the map's mean (a sun, a hot texel; the rule of
`lighting.quadrature_set`, which the reference tier uses) are taken out of the map and shaded
as directional lights of radiance E Ω from their centres; the mips, the irradiance and the
importance-sampled specular term use the smooth rest.
"""

from __future__ import annotations

import numpy as np

from ..ndf.normalize import LUMINANCE_WEIGHTS
from .lighting import Environment, quadrature_set, supersampled
from .mapping import texel_directions, texel_solid_angles

BLOCK_ROWS, BLOCK_COLUMNS = 64, 128
IRRADIANCE_HEIGHT, IRRADIANCE_WIDTH = 32, 64
BLURRED_BACKGROUND_WIDTH = 32  # the "blurred" background reads the level about this many texels wide


def mip_chain(radiance: np.ndarray) -> list[np.ndarray]:
    """Levels 0 … down to 1×1 of an H×W×3 map, float64 (level 0 is the map itself)."""
    levels = [np.asarray(radiance, dtype=np.float64)]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        level = levels[-1]
        height, width = level.shape[:2]
        if height > 1:
            rows = level[: height // 2 * 2]
            level = (rows[0::2] + rows[1::2]) * 0.5
        if width > 1:
            columns = level[:, : width // 2 * 2]
            level = (columns[:, 0::2] + columns[:, 1::2]) * 0.5
        levels.append(level)
    return levels


def block_edges(count: int, blocks: int) -> np.ndarray:
    """Start indices of `blocks` runs of whole texels covering `count`: floor(k · count / blocks)."""
    return (np.arange(blocks) * count) // blocks


def irradiance_blocks(radiance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R, D): radiant sums (B, 3) and unit mean directions (B, 3) of the map's blocks with light."""
    radiance = supersampled(radiance, BLOCK_ROWS, BLOCK_COLUMNS)
    height, width = radiance.shape[:2]
    solid = texel_solid_angles(height, width)
    weighted = radiance * solid[..., None]
    luminance = (weighted @ LUMINANCE_WEIGHTS)[..., None] * texel_directions(height, width)
    rows = block_edges(height, min(height, BLOCK_ROWS))
    columns = block_edges(width, min(width, BLOCK_COLUMNS))

    def block_sum(values: np.ndarray) -> np.ndarray:
        return np.add.reduceat(np.add.reduceat(values, rows, axis=0), columns, axis=1).reshape(-1, 3)

    sums, directions = block_sum(weighted), block_sum(luminance)
    length = np.linalg.norm(directions, axis=1)
    lit = length > 0
    return sums[lit], directions[lit] / length[lit, None]


def irradiance_map(radiance: np.ndarray) -> np.ndarray:
    """IRRADIANCE_HEIGHT × IRRADIANCE_WIDTH × 3 irradiance of the H×W×3 map (intensity not applied)."""
    sums, directions = irradiance_blocks(radiance)
    normals = texel_directions(IRRADIANCE_HEIGHT, IRRADIANCE_WIDTH).reshape(-1, 3)
    cosines = np.maximum(normals @ directions.T, 0.0)
    return (cosines @ sums).reshape(IRRADIANCE_HEIGHT, IRRADIANCE_WIDTH, 3)


def blurred_background_lod(width: int) -> float:
    """The mip level of the "blurred" background: the one about BLURRED_BACKGROUND_WIDTH texels wide."""
    return max(0.0, float(np.log2(width / BLURRED_BACKGROUND_WIDTH)))


def split_environment(radiance: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(smooth, directions, power): the reference tier's split (`lighting.quadrature_set`) of the
    map at intensity 1 and no turn: the map with its sparse texels set to 0, and those texels'
    centre directions (K, 3) in the environment's frame and E Ω (K, 3)."""
    split = quadrature_set(Environment(radiance=np.asarray(radiance)))
    return split.smooth, split.sparse_directions, split.sparse_radiance
