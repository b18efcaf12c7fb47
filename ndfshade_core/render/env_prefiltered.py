"""The `prefiltered` environment method: a split sum (Karis 2013) for the *painted* lobe.

The specular term of the smooth environment at a pixel (normal n, view v) is

    L(v) = ks ∫ E(l) S(l, v) p(h) (n·l) dω_l,

which `sampled` estimates per pixel with N samples. `prefiltered` splits it into two factors,
each built once per NDF (and environment) on the CPU, so a pixel pays a few fetches:

    L(v) ≈ ks × M(C(v)) × D(v),   C(v) ≈ R = reflect(−v, n),
    M(R)  = ∫ E(l) p(h) dx dy / ∫ p(h) dx dy   over the disk where n·l > 0, with n = v = R,
    D(v)  = ∫ S p (n·l) dω_l = f0 A(v) + (1 − f0) B(v)   (Schlick: F = f0 + (1 − f0)(1 − h·v)⁵).

M (`prefiltered_map`) is the mean of E over the painted lobe seen at normal incidence: at
n = v, dω_l = 4 dx dy and S (n·l) is G F / (c n·v), so without G and F the lobe's weight is
p dx dy itself; its samples are the sampling module's (the exact bilinear CDF, a Hammersley
set) and E is read at the mip level `sampled` would use for that many samples. For an
anisotropic NDF the lobe around R is laid out in the frame the tangent axis gives at normal R
(`frame.axis_tangents`). M has levels of the lobe narrowed by s (MAP_SCALES), read at s² = n·v:
an oblique view's reflected lobe narrows across the plane of incidence by cos θv, and the level
of that solid angle stands in for it. D (`directional_table`) is the directional albedo of the specular term
with the scene's G, masking and S convention, A with F = 1 and B with F = (1 − h·v)⁵, over
the view angle (and its azimuth in the tangent frame for an anisotropic NDF), integrated by
importance samples of p; with it the lobe's centroid C(v) (its mean direction of l, weighted by
S p (n·l)), where M is read: R at normal view, pulled towards n at grazing views. For an isotropic
NDF the table also holds the S-weighted lobe's spread (`lobe_spread`): a level of M as narrow as the
lobe across the plane of incidence, and three reads along the plane that give it its length there
(the levels' isotropic narrowing alone left the studio 10 dB lower).

The split is exact for a constant E (the white furnace: M = E, D is the albedo) and, without
G and F, at normal view. It is an approximation elsewhere: it assumes the lobe around R keeps
its normal-incidence shape but for the levels' isotropic narrowing, where grazing views narrow
it one way only and clip it at the horizon; the
anisotropic lobe's frame at R is not the pixel's transported frame away from normal view; and
E is averaged independently of S (a sharp glint under a strong G or F is only as good as the
product of means). The sparse texels (a sun) stay directional lights, exactly as in `sampled`.
`static/js/env/prefiltered.js` ports both builds; `tests/vectors/env_prefiltered.json` holds them together.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .. import shading
from ..environment.lighting import bilinear_uv
from ..environment.mapping import direction_to_uv, texel_directions
from ..environment.prefilter import mip_chain
from ..environment.sampling import build_tables, draw_samples
from ..mesh.frame import axis_tangents
from ..ndf.normalize import LUMINANCE_WEIGHTS
from ..ndf.sampling import sample_bilinear

MAP_SAMPLES = 256  # lobe samples per texel of each level of M
MAP_SCALES = (1.0, 2.0**-0.5, 0.5, 2.0**-1.5)  # M's levels: the lobe narrowed by s, read where n·v = s²
MAP_WIDTHS = (64, 128, 256)  # M is W × W/2; the narrowest with a texel under half the lobe's narrower width
TABLE_SAMPLES = 2048  # importance samples per entry of D
TABLE_ANGLES = 32  # rows of D at θv = (i + ½)/TABLE_ANGLES × 90° (uniform in angle, so C is exact near n)
TABLE_AZIMUTHS = 16  # columns of D at φ_v = 2π j / TABLE_AZIMUTHS (an anisotropic NDF; else 1)


def lobe_width(samples: np.ndarray) -> float:
    """The lobe's narrower width (radians) of l around R for samples (x, y, density): 2 × 1.4826 ×
    the smaller median of |x| and |y| (a Gaussian's σ from its median; robust to GGX's tails)."""
    inside = samples[:, 2] > 0
    narrower = min(np.median(np.abs(samples[inside, 0])), np.median(np.abs(samples[inside, 1])))
    return float(2.0 * 1.4826 * narrower)


def map_width(samples: np.ndarray) -> int:
    """M's width: the smallest of MAP_WIDTHS whose texel (2π / W) is at most half the lobe's width."""
    for width in MAP_WIDTHS:
        if 2.0 * np.pi / width <= 0.5 * lobe_width(samples):
            return width
    return MAP_WIDTHS[-1]


def lobe_samples(
    samples: np.ndarray, ndf_data: np.ndarray, scale: float = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(l, weight, shorter) of MAP_SAMPLES lobe samples (x, y, density) at n = v = (0, 0, 1), the
    lobe narrowed by `scale` (its samples at (s x, s y), of density density / s², same weights).

    l (K, 3) the reflected directions, weight (K, 3) p / density (0 outside the disk or below
    the horizon), shorter (K,) the shorter side of each sample's footprint on the sphere of l
    divided by √(K density), as env.glsl's level rule reads it at v = n.
    """
    p = sample_bilinear(ndf_data, samples[:, 0], samples[:, 1])
    x, y, density = scale * samples[:, 0], scale * samples[:, 1], samples[:, 2] / (scale * scale)
    z = np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0))
    l = np.stack([2.0 * z * x, 2.0 * z * y, 2.0 * z * z - 1.0], axis=-1)
    keep = (density > 0) & (l[:, 2] > 0)
    weight = np.where(keep[:, None], p / np.where(keep, samples[:, 2], 1.0)[:, None], 0.0)
    # env.glsl: dl = 2 ((dh·v) h + (h·v) dh), dh/dx = t − (x/z) n, dh/dy = b − (y/z) n, here v = n
    safe_z = np.where(keep, z, 1.0)
    h = np.stack([x, y, z], axis=-1)
    dhx = np.stack([np.ones_like(x), np.zeros_like(x), -x / safe_z], axis=-1)
    dhy = np.stack([np.zeros_like(x), np.ones_like(x), -y / safe_z], axis=-1)
    side_x = np.linalg.norm(dhx[:, 2:3] * h + z[:, None] * dhx, axis=-1)
    side_y = np.linalg.norm(dhy[:, 2:3] * h + z[:, None] * dhy, axis=-1)
    shorter = 2.0 * np.minimum(side_x, side_y) / np.sqrt(MAP_SAMPLES * np.where(keep, density, 1.0))
    return l, weight, shorter


def isotropic_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """env.glsl's envFrame (Duff et al. 2017) for unit normals (..., 3); b = n × t."""
    s = np.where(n[..., 2] >= 0, 1.0, -1.0)
    a = -1.0 / (s + n[..., 2])
    c = n[..., 0] * n[..., 1] * a
    t = np.stack([1.0 + s * n[..., 0] ** 2 * a, s * c, -s * n[..., 0]], axis=-1)
    b = np.stack([c, s + n[..., 1] ** 2 * a, -n[..., 1]], axis=-1)
    return t, b


def mip_lookup(levels: list[np.ndarray], d: np.ndarray, lod: float) -> np.ndarray:
    """E at environment-frame directions d (..., 3) at fractional mip `lod` (GL's LINEAR_MIPMAP_LINEAR)."""
    lod = float(np.clip(lod, 0.0, len(levels) - 1))
    low = int(np.floor(lod))
    u, v = direction_to_uv(d)
    value = bilinear_uv(levels[low], u, v)
    fraction = lod - low
    if fraction > 0:
        value = value + fraction * (bilinear_uv(levels[low + 1], u, v) - value)
    return value


def map_lobes(ndf_data: np.ndarray) -> tuple[int, np.ndarray]:
    """M's width and its lobe table, len(MAP_SCALES) × 2 × MAP_SAMPLES × 4: for level k (the lobe
    narrowed by MAP_SCALES[k]) row 0 (l, the shorter footprint side) and row 1 (weight, kept) of
    `lobe_samples`, kept = 1 where a channel's weight is positive (a sample not kept is all 0).
    What env_prefilter.frag reads."""
    samples = draw_samples(build_tables(ndf_data), MAP_SAMPLES)
    table = np.zeros((len(MAP_SCALES), 2, MAP_SAMPLES, 4))
    for k, scale in enumerate(MAP_SCALES):
        l, weight, shorter = lobe_samples(samples, ndf_data, scale)
        kept = np.any(weight > 0, axis=-1)
        table[k, 0, kept, :3], table[k, 0, kept, 3] = l[kept], shorter[kept]
        table[k, 1, kept, :3], table[k, 1, kept, 3] = weight[kept], 1.0
    return map_width(samples), table


def texel_tangents(width: int, tangent_axis: np.ndarray | None) -> np.ndarray:
    """(W/2, W, 3) the tangent t of the frame M's lobe is laid out in at each texel direction n
    (b = n × t): the isotropic frame, or `tangent_axis` (environment frame) projected (`frame.axis_tangents`)."""
    normals = texel_directions(width // 2, width)
    if tangent_axis is None:
        return isotropic_frame(normals)[0]
    return axis_tangents(normals, np.asarray(tangent_axis, dtype=np.float64))


def prefiltered_map(smooth: np.ndarray, ndf_data: np.ndarray, tangent_axis: np.ndarray | None = None) -> np.ndarray:
    """M, len(MAP_SCALES) levels of (W/2) × W × 3 stacked by rows (level k at rows k W/2 …), float64
    equirectangular in the environment's frame (intensity not applied): the definition that
    env_prefilter.frag (`gl_prefilter`) draws on the GPU, tested against it.

    Level k is the mean of E over the lobe narrowed by MAP_SCALES[k]: at a view angle θv the
    reflected lobe narrows across the plane of incidence by cos θv, so env.glsl reads the level
    whose lobe has that solid angle, s² = n·v. `smooth` is the map less its sparse texels
    (`prefilter.split_environment`); `tangent_axis` (in the environment's frame) lays out an
    anisotropic lobe, None an isotropic one.
    """
    width, lobes = map_lobes(ndf_data)
    normals = texel_directions(width // 2, width)
    t = texel_tangents(width, tangent_axis)
    b = np.cross(normals, t)
    levels = mip_chain(smooth)
    texel_solid_angle = 4.0 * np.pi / (smooth.shape[0] * smooth.shape[1])
    stacked = []
    for samples, weights in lobes:
        total = np.zeros(normals.shape)
        for k in np.flatnonzero(weights[:, 3] > 0):
            l = samples[k]
            direction = l[0] * t + l[1] * b + l[2] * normals
            total += mip_lookup(levels, direction, np.log2(l[3] / np.sqrt(texel_solid_angle))) * weights[k, :3]
        stacked.append(total / weights[:, :3].sum(axis=0))
    return np.concatenate(stacked, axis=0)


def directional_table(ndf_data: np.ndarray, terms: shading.Terms, anisotropic: bool) -> np.ndarray:
    """D's factors, the lobe's centroid and its spread, TABLE_ANGLES × azimuths × 4 × 3: [..., 0, :] =
    A (F = 1), [..., 1, :] = B (F = (1 − h·v)⁵), [..., 2, :] = the unit mean direction of l weighted by
    the luminance of S p (n·l) (t, b, n components), where M is read: grazing views pull it from R
    towards n (the off-specular peak), which a lookup at R misses; [..., 3, :] = (level, tap, 0), how
    env.glsl reads M for an isotropic NDF (`lobe_spread`; 0 for an anisotropic one).

    Entry (i, j) is at θv = (i + ½)/TABLE_ANGLES × 90° and view azimuth 2πj/azimuths from t (one
    azimuth, φ = 0, for an isotropic NDF), in the local frame n = z, t = x, b = y.
    """
    samples = draw_samples(build_tables(ndf_data), TABLE_SAMPLES)
    x, y, density = samples[:, 0], samples[:, 1], samples[:, 2]
    keep = density > 0
    x, y, density = x[keep], y[keep], density[keep]
    h = np.stack([x, y, np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0))], axis=-1)
    p = sample_bilinear(ndf_data, x, y)
    no_fresnel = replace(terms, fresnel=False)
    azimuths = TABLE_AZIMUTHS if anisotropic else 1
    table = np.zeros((TABLE_ANGLES, azimuths, 4, 3))
    spreads = np.zeros((TABLE_ANGLES, azimuths, 2))
    phis = 2.0 * np.pi * np.arange(azimuths) / azimuths
    shape = (azimuths * len(h), 3)  # every azimuth of one view angle in one evaluation
    n = np.broadcast_to([0.0, 0.0, 1.0], shape)
    t, b = np.broadcast_to([1.0, 0.0, 0.0], shape), np.broadcast_to([0.0, 1.0, 0.0], shape)
    for i in range(TABLE_ANGLES):
        cosine = np.cos((i + 0.5) / TABLE_ANGLES * np.pi / 2)
        sine = np.sqrt(1.0 - cosine * cosine)
        views = np.stack([sine * np.cos(phis), sine * np.sin(phis), np.full(azimuths, cosine)], axis=-1)
        hv = views @ h.T  # (azimuths, K)
        l = 2.0 * hv[..., None] * h - views[:, None, :]
        v = np.broadcast_to(views[:, None, :], l.shape)
        factor = shading.specular_factor(
            n, l.reshape(shape), v.reshape(shape), np.ones(3), np.ones(3), no_fresnel, t, b
        ).reshape(l.shape)
        # dω_l = 4 (h·v) dx dy / (n·h), n·h floored as albedo.py floors it; over the density per dx dy
        weight = 4.0 * np.maximum(hv, 0.0) / np.maximum(h[:, 2], shading.EPSILON) / density
        contribution = factor * p * weight[..., None]
        table[i, :, 0] = contribution.sum(axis=1) / TABLE_SAMPLES
        table[i, :, 1] = (contribution * (np.clip(1.0 - hv, 0.0, 1.0) ** 5)[..., None]).sum(axis=1) / TABLE_SAMPLES
        luminance = contribution @ LUMINANCE_WEIGHTS
        for j, phi in enumerate(phis):
            centroid = luminance[j] @ l[j]
            length = np.linalg.norm(centroid)
            table[i, j, 2] = centroid / length if length > 0 else 2.0 * cosine * np.array([0.0, 0.0, 1.0]) - views[j]
            if not anisotropic:
                spreads[i, j] = _spreads(l[j], luminance[j], table[i, j, 2], phi)
    if not anisotropic:  # env.glsl reads an anisotropic lobe's M at the level n.v gives, without taps
        table[..., 3, :2] = lobe_spread(spreads)
    return table


def _spreads(l: np.ndarray, weight: np.ndarray, centre: np.ndarray, phi: float) -> tuple[float, float]:
    """The weighted standard deviations (radians) of directions l (K, 3) about the unit `centre`: along
    the plane of incidence (of n and the view at azimuth phi) and across it."""
    across = np.array([-np.sin(phi), np.cos(phi), 0.0])
    along = np.cross(across, centre)
    along /= np.linalg.norm(along)
    across = np.cross(centre, along)
    total = weight.sum()
    if total <= 0:
        return 0.0, 0.0
    deviations = []
    for axis in (along, across):
        offset = l @ axis
        mean = (weight @ offset) / total
        deviations.append(float(np.sqrt(max((weight @ (offset * offset)) / total - mean * mean, 0.0))))
    return deviations[0], deviations[1]


def lobe_spread(spreads: np.ndarray) -> np.ndarray:
    """(level, tap) per entry from the S-weighted lobe's spreads (..., 2) along and across the plane of
    incidence: an oblique view's reflected lobe keeps its width along the plane and narrows across it.
    The level is M's (MAP_SCALES[k] = 2^(−k/2)) whose isotropic lobe is as narrow as the view's across,
    against the first entry's (normal view); tap = √3 × the spread along the plane left over after that
    level's, so three reads of M at the centroid and ± tap along the plane, weighted 2/3, 1/6, 1/6 (a
    Gauss–Hermite rule: the spreads add), give the lobe its length there."""
    along0, across0 = spreads[0, 0]
    ratio = np.maximum(spreads[..., 1] / across0, 1e-12) if across0 > 0 else np.ones(spreads.shape[:-1])
    level = np.clip(-2.0 * np.log2(ratio), 0.0, len(MAP_SCALES) - 1.0)
    kept = along0 * 2.0 ** (-level / 2.0)
    tap = np.sqrt(3.0 * np.maximum(spreads[..., 0] ** 2 - kept**2, 0.0))
    return np.stack([level, tap], axis=-1)
