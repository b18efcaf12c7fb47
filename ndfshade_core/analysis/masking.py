"""Masking derived from the painted NDF: G1(k) = (k·n) / ∫ max(0, k·h) p(h) dω.

The form of Ashikhmin, Premože & Shirley 2000, equal to the Smith G1 of that NDF (Heitz 2014, "Understanding the masking-shadowing function
in microfacet-based BRDFs", through the projected-area identity): the macrosurface's projected
area towards k over the microsurface's. Integrated on the NDF's disk
(dω = dx dy/(n·h)) with the grid of `albedo.disk_grid` (`albedo.half_vectors`). `g1_table` is what
the renderers use for `"shadowing": "ndf"` (shading.ndf_masking): G1 of the NDF's luminance by
polar angle, the mean over azimuths, for an isotropic NDF; `g1_table_by_azimuth`, by polar angle and
azimuth in the tangent frame, for an anisotropic one.
"""

from __future__ import annotations

import numpy as np

from .. import shading
from .albedo import half_vectors, view_direction


def derived_g1(ndf: np.ndarray, theta_deg: np.ndarray, phi_deg: float = 0.0, subdivisions: int = 2) -> np.ndarray:
    """G1 per direction at polar angles θ (degrees, from n) and azimuth φ, per RGB channel; (N, 3).

    A channel without mass gets G1 = 1 (nothing to mask); a direction with k·n ≤ 0 gets 0.
    """
    h, p, cell = half_vectors(ndf, subdivisions)
    weighted = p * (cell / np.maximum(h[:, 2], shading.EPSILON))[:, None]
    k = np.array([view_direction(theta, phi_deg) for theta in np.atleast_1d(np.asarray(theta_deg, dtype=np.float64))])
    return _g1(k, _projected_areas(h, weighted, k))


def _projected_areas(h: np.ndarray, weighted: np.ndarray, k: np.ndarray, chunk: int = 16) -> np.ndarray:
    """∫ max(0, k·h) p(h) dω for each row of k (M, 3) by the weights of `half_vectors`; (M, C)."""
    return np.concatenate([np.maximum(h @ k[i:i + chunk].T, 0.0).T @ weighted for i in range(0, len(k), chunk)])


def _g1(k: np.ndarray, projected: np.ndarray) -> np.ndarray:
    cosine = np.maximum(k[:, 2], 0.0)[:, None]
    return np.divide(np.broadcast_to(cosine, projected.shape), projected, out=np.ones_like(projected),
                     where=projected > 0)


TABLE_AZIMUTHS = 8   # azimuths averaged per angle of `g1_table` (exact for an isotropic NDF)
TABLE_BINS = (256, 128)  # (u, z) bins of `g1_table`'s moments


def g1_table(ndf: np.ndarray, azimuths: int = TABLE_AZIMUTHS) -> np.ndarray:
    """G1 of the NDF's Rec. 709 luminance at θ = `shading.MASKING_ANGLES_DEG`, averaged over
    `azimuths` azimuths; (N,), 1 at θ = 0 for a normalized NDF, 0 at 90°. The table of an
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
    give every angle's ∫ max(0, k·h) p dω by one search.
    """
    h, p, cell = half_vectors(ndf)
    w = p @ np.array([0.2126, 0.7152, 0.0722]) * cell / np.maximum(h[:, 2], shading.EPSILON)
    keep = w > 0
    h, w = h[keep], w[keep]
    theta = np.radians(shading.MASKING_ANGLES_DEG)
    cosine = np.maximum(np.cos(theta), 0.0)
    z_bin = np.minimum((h[:, 2] * TABLE_BINS[1]).astype(int), TABLE_BINS[1] - 1)
    wz = w * h[:, 2]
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
        facing = np.searchsorted(cut[order], theta, side="right")   # the first bin with a cut-off above θ
        projected = (np.sin(theta) * (mu[ahead].sum() + tails[0][facing])
                     + np.cos(theta) * (mz[ahead].sum() + tails[1][facing]))
        rows.append(np.divide(cosine, projected, out=np.ones_like(projected), where=projected > 0))
    return np.array(rows)


def smith_beckmann_g1_anisotropic(theta_deg: np.ndarray, phi_deg: np.ndarray, alpha_x: float, alpha_y: float,
                                  rotation_deg: float = 0.0) -> np.ndarray:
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
