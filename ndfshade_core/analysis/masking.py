"""Masking derived from the painted NDF: G1(k) = (k·n) / ∫ max(0, k·h) p(h) dω.

The form of Ashikhmin, Premože & Shirley 2000, equal to the Smith G1 of that NDF (Heitz 2014, "Understanding the masking-shadowing function
in microfacet-based BRDFs", through the projected-area identity): the macrosurface's projected
area towards k over the microsurface's. Integrated on the NDF's disk
(dω = dx dy/(n·h)) with the grid of `albedo.disk_grid` (`albedo.half_vectors`). Analysis only: the renderers keep the
V-groove G.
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
    weight = cell / np.maximum(h[:, 2], shading.EPSILON)
    out = []
    for theta in np.atleast_1d(np.asarray(theta_deg, dtype=np.float64)):
        k = view_direction(theta, phi_deg)
        projected = np.einsum("i,ic->c", np.maximum(h @ k, 0.0) * weight, p)
        out.append(np.divide(max(k[2], 0.0), projected, out=np.ones(3), where=projected > 0))
    return np.array(out)


def smith_beckmann_g1(theta_deg: np.ndarray, alpha: float) -> np.ndarray:
    """The closed-form Smith G1 of an isotropic Beckmann NDF, 1/(1 + Λ) with
    Λ = (erf(a) − 1)/2 + exp(−a²)/(2a√π), a = 1/(α tan θ) (Walter et al. 2007; Heitz 2014)."""
    from scipy.special import erf

    theta = np.radians(np.asarray(theta_deg, dtype=np.float64))
    with np.errstate(divide="ignore"):
        a = 1.0 / (alpha * np.tan(theta))
    lam = np.where(np.isinf(a), 0.0, (erf(a) - 1.0) / 2.0 + np.exp(-a * a) / (2.0 * a * np.sqrt(np.pi)))
    return 1.0 / (1.0 + lam)
