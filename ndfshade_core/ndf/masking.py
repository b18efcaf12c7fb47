"""Masking derived from the painted NDF: Smith's G1(k) = 1 / (1 + Λ(k)) with

    Λ(k) = ∫ max(0, −k·h) p(h) dω / ((k·n) ∫ (n·h) p(h) dω),

the projected area of the microfacets facing away from k over that of the macrosurface (Heitz
2014, "Understanding the masking-shadowing function in microfacet-based BRDFs", eq. 72 and §5),
so 0 ≤ G1 ≤ 1 for every NDF; θ = 90° (k·n = 0) gets 0, a direction no facet faces away from 1.

Dividing by the NDF's projected mass ∫ (n·h) p dω (1 for a normalized NDF) makes masking a
property of the NDF's shape, not its scale (it matters for `"normalize": "none"`): G1 is the Smith
G1 of the NDF scaled to unit projected area. For an NDF whose mean microfacet normal is n (zero mean
slope, every centred lobe) this equals the form of Ashikhmin, Premože & Shirley 2000,
(k·n) / ∫ max(0, k·h) p dω, through the projected-area identity ∫ (k·h) p dω = k·n. For an
off-centre NDF (a lobe painted away from n) the identity fails: that older form then exceeds 1
(1.51 at 30° for a lobe 30° off n), while here masking comes from the facets facing away from k
only and never exceeds 1, but the BRDF no longer conserves energy in the Smith sense.

Integrated on the NDF's disk (dω = dx dy/(n·h)) with the grid of `disk.disk_grid`
(`disk.half_vectors`). `g1_table` is what the renderers use for `"shadowing": "ndf"`
(shading.ndf_masking): G1 of the NDF's luminance by polar angle, the mean over azimuths, for an
isotropic NDF; `g1_table_by_azimuth`, by polar angle and azimuth in the tangent frame, for an
anisotropic one.
"""

from __future__ import annotations

import numpy as np

from .. import shading
from .disk import half_vectors, view_direction

CHUNK = 16  # directions per matrix product of `derived_g1` (bounds its memory)


def derived_g1(ndf: np.ndarray, theta_deg: np.ndarray, phi_deg: float = 0.0, subdivisions: int = 2) -> np.ndarray:
    """Smith's G1 (module docstring) at polar angles θ (degrees, from n) and azimuth φ, per RGB channel; (N, 3).

    A channel without mass gets G1 = 1 (nothing to mask); a direction with θ ≥ 90° gets 0.
    """
    h, p, cell = half_vectors(ndf, subdivisions)
    weighted = p * (cell / np.maximum(h[:, 2], shading.EPSILON))[:, None]  # p dω
    theta = np.atleast_1d(np.asarray(theta_deg, dtype=np.float64))
    k = np.array([view_direction(angle, phi_deg) for angle in theta])
    away = np.concatenate([np.maximum(-(h @ k[i : i + CHUNK].T), 0.0).T @ weighted for i in range(0, len(k), CHUNK)])
    return smith_g1(_cosines(theta)[:, None], away, h[:, 2] @ weighted)


def _cosines(theta_deg: np.ndarray) -> np.ndarray:
    """k·n at polar angles θ (degrees): exactly 0 from the horizon θ = 90° on (cos 90° is 6e-17 in floats)."""
    return np.where(theta_deg < 90.0, np.cos(np.radians(theta_deg)), 0.0)


def smith_g1(cosine: np.ndarray, away: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """1 / (1 + Λ), Λ = away / (cosine · mass), as cosine·mass / (cosine·mass + away) (no division by 0).

    `away` = ∫ max(0, −k·h) p dω (clamped at 0: a binned estimate can fall below it), `mass` =
    ∫ (n·h) p dω, `cosine` = k·n; broadcast together. 0 where cosine is 0, 1 where there is no mass.
    """
    scaled = np.maximum(cosine, 0.0) * mass
    denominator = scaled + np.maximum(away, 0.0)
    g1 = np.divide(scaled, denominator, out=np.zeros(np.shape(denominator)), where=denominator > 0)
    return np.where(np.asarray(mass) > 0, g1, 1.0)


TABLE_AZIMUTHS = 8  # azimuths averaged per angle of `g1_table` (exact for an isotropic NDF)
TABLE_BINS = (256, 128)  # (u, z) bins of `g1_table`'s moments


def g1_table(ndf: np.ndarray, azimuths: int = TABLE_AZIMUTHS) -> np.ndarray:
    """G1 of the NDF's Rec. 709 luminance at θ = `shading.MASKING_ANGLES_DEG`, averaged over
    `azimuths` azimuths; (N,), in [0, 1]: 1 at θ = 0, 0 at 90°. The table of an
    isotropic NDF (`g1_table_by_azimuth` holds the anisotropic one's)."""
    return np.mean(_g1_by_azimuth(ndf, 360.0 * np.arange(azimuths) / azimuths), axis=0)


def g1_table_by_azimuth(ndf: np.ndarray, azimuths: int = shading.MASKING_AZIMUTHS) -> np.ndarray:
    """G1 of the NDF's luminance at θ = `shading.MASKING_ANGLES_DEG` (rows) and azimuth
    φ = 360° j / `azimuths` from t towards b (columns); (91, azimuths). The table of an anisotropic
    NDF, read by `shading.ndf_masking` (bilinear in θ and φ, φ wrapping)."""
    return _g1_by_azimuth(ndf, 360.0 * np.arange(azimuths) / azimuths).T


def _g1_by_azimuth(ndf: np.ndarray, azimuths_deg: np.ndarray) -> np.ndarray:
    """G1 of the NDF's luminance at each azimuth (rows) and θ = `shading.MASKING_ANGLES_DEG` (columns).

    For azimuth φ, k·h = sin θ u + cos θ z with u = h·(cos φ, sin φ, 0): the samples are binned
    in (u, z) with their weight and weighted means (exact where max(0, k·h) is linear over a bin,
    i.e. everywhere but the bins its zero crosses). A bin faces k while θ is below its cut-off
    atan2(z, −u) (always where u ≥ 0), so the bins sorted by cut-off and their cumulative moments
    give every angle's ∫ max(0, k·h) p dω by one search; the part facing away from k is that minus
    the total ∫ (k·h) p dω = sin θ Σ w u + cos θ Σ w z, exact from the samples' moments.
    """
    h, p, cell = half_vectors(ndf)
    w = p @ np.array([0.2126, 0.7152, 0.0722]) * cell / np.maximum(h[:, 2], shading.EPSILON)
    keep = w > 0
    h, w = h[keep], w[keep]
    theta = np.radians(shading.MASKING_ANGLES_DEG)
    cosine = _cosines(shading.MASKING_ANGLES_DEG)
    z_bin = np.minimum((h[:, 2] * TABLE_BINS[1]).astype(int), TABLE_BINS[1] - 1)
    wz = w * h[:, 2]
    mass = wz.sum()
    size = TABLE_BINS[0] * TABLE_BINS[1]
    rows = []
    for phi in np.radians(azimuths_deg):
        u = h[:, 0] * np.cos(phi) + h[:, 1] * np.sin(phi)
        u_bin = np.clip(((u + 1.0) * (TABLE_BINS[0] / 2)).astype(int), 0, TABLE_BINS[0] - 1)
        bins = u_bin * TABLE_BINS[1] + z_bin
        moments = [np.bincount(bins, weights=m, minlength=size) for m in (w, w * u, wz)]
        keep = moments[0] > 0
        mu, mz = moments[1][keep], moments[2][keep]
        ahead = mu >= 0
        cut = np.arctan2(mz[~ahead], -mu[~ahead])
        order = np.argsort(cut)
        tails = [np.append(np.cumsum(m[~ahead][order][::-1])[::-1], 0.0) for m in (mu, mz)]
        facing = np.searchsorted(cut[order], theta, side="right")  # the first bin with a cut-off above θ
        projected = np.sin(theta) * (mu[ahead].sum() + tails[0][facing]) + np.cos(theta) * (
            mz[ahead].sum() + tails[1][facing]
        )
        # ∫ max(0, −k·h) p dω = ∫ max(0, k·h) p dω − ∫ (k·h) p dω, the last exact from the totals
        away = projected - (np.sin(theta) * mu.sum() + np.cos(theta) * mass)
        rows.append(smith_g1(cosine, away, mass))
    return np.array(rows)


def smith_beckmann_g1_anisotropic(
    theta_deg: np.ndarray, phi_deg: np.ndarray, alpha_x: float, alpha_y: float, rotation_deg: float = 0.0
) -> np.ndarray:
    """The closed-form Smith G1 of an anisotropic Beckmann NDF (αx along t turned by `rotation_deg`):
    the isotropic form with α = √(cos²φ' αx² + sin²φ' αy²), φ' = φ − rotation (Heitz 2014, eq. 80)."""
    turned = np.radians(np.asarray(phi_deg, dtype=np.float64) - rotation_deg)
    alpha = np.sqrt((np.cos(turned) * alpha_x) ** 2 + (np.sin(turned) * alpha_y) ** 2)
    return smith_beckmann_g1(theta_deg, alpha)


def smith_beckmann_g1(theta_deg: np.ndarray, alpha: float | np.ndarray) -> np.ndarray:
    """The closed-form Smith G1 of an isotropic Beckmann NDF, 1/(1 + Λ) with
    Λ = (erf(a) − 1)/2 + exp(−a²)/(2a√π), a = 1/(α tan θ) (Walter et al. 2007; Heitz 2014)."""
    from scipy.special import erf

    theta = np.radians(np.asarray(theta_deg, dtype=np.float64))
    with np.errstate(divide="ignore"):
        a = 1.0 / (alpha * np.tan(theta))
    lam = np.where(np.isinf(a), 0.0, (erf(a) - 1.0) / 2.0 + np.exp(-a * a) / (2.0 * a * np.sqrt(np.pi)))
    return 1.0 / (1.0 + lam)
