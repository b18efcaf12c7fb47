"""The NDF-shading model of seed eq. 4/5 (docs/model.md, "The model") in vectorized float64 numpy.

This module is the single Python home of the model's math; `static/shaders/model.glsl` is
its single GLSL twin. Every function takes arrays of shape (..., 3) (or (...,) for dot
products), so the same code serves per-vertex and per-pixel evaluation.

    Lo = ka + Σ_lights [ (kd/π) Li (n·l) + ks S(l,v) p(h) (n·l) ]
    S(l,v) = Li G(l,v) F(h·v) / (c (n·l)(n·v)),  c = π (seed) or 4 (microfacet)

G is the seed's V-groove term, or with `"shadowing": "ndf"` the masking derived from the painted
NDF, G = G1(l) G1(v) (Ashikhmin, Premože & Shirley 2000; Heitz 2014), G1 looked up in a table of
the material's: for an isotropic NDF by polar angle θ (`ndf.masking.g1_table`), interpolated
linearly in θ between whole degrees; for an anisotropic one by θ and the azimuth φ of the
direction in the tangent frame, φ = atan2(k·b, k·t) (`ndf.masking.g1_table_by_azimuth`),
bilinear in θ (whole degrees) and φ (steps of 360°/MASKING_AZIMUTHS, wrapping at 360°).

The constant c is the material's `specular_convention`: the seed's eq. 5 has π; the
microfacet BRDF of Walter et al. 2007 has 4, under which a normalized NDF with F = G = 1
reflects exactly what arrives (directional albedo 1 at normal incidence).

Guards, where the model is undefined (the same in GLSL):
  * n·l ≤ 0 → the light adds nothing; n·v ≤ 0 → no specular; n·h ≤ 0 → no specular.
  * l = −v (|l+v| below 1e-12) → h undefined → no specular.
  * The denominators n·l, n·v and h·v are floored at EPSILON = 1e-4 (a cosine of
    89.994°). Above the floor the model is exact; below it S stays finite, bounded by
    Li/(c ε²), so no renderer produces Inf or NaN for any angle or Li up to 1e6, and every
    term is a product of non-negative factors, so nothing is negative.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

EPSILON = 1e-4
HALF_VECTOR_MIN_LENGTH = 1e-12
TIERS = ("ndf", "vertex", "pixel", "reference")
SPECULAR_CONVENTIONS = {"seed": np.pi, "microfacet": 4.0}
"""specular_convention → the constant c of S's denominator (module docstring)."""
MASKING_ANGLES_DEG = np.arange(91, dtype=np.float64)
"""The polar angles (degrees) of a masking table: G1 at θ = 0°, 1°, …, 90°."""
MASKING_AZIMUTHS = 36
"""Columns of an anisotropic NDF's masking table: G1 at φ = 0°, 10°, …, 350° from t towards b."""

NdfLookup = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""p at local disk coordinates (x, y) = (h·t, h·b) → (..., 3) linear RGB."""


@dataclass(frozen=True)
class Terms:
    """Which terms of the model are evaluated.

    shadowing/fresnel switch G and F (off means 1); drop_s is the `ndf` tier (seed §4.2:
    S dropped, specular = ks Li p(h) n·l); clamp_s clamps S to [0, 1] as fixed-function
    hardware did (seed §5.1); specular_convention picks S's constant (π or 4); masking, when
    given, is the G1 table that replaces the V-groove G: 91 values (at MASKING_ANGLES_DEG), or
    91 rows (θ) of MASKING_AZIMUTHS values (φ) for an anisotropic NDF (`masking_by_azimuth`).
    """

    shadowing: bool = True
    fresnel: bool = True
    drop_s: bool = False
    clamp_s: bool = False
    specular_convention: str = "seed"
    masking: tuple[float, ...] | tuple[tuple[float, ...], ...] | None = None


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot product of (..., 3) arrays."""
    return np.einsum("...i,...i->...", a, b)


def normalize(a: np.ndarray) -> np.ndarray:
    """Unit vectors; zero vectors stay zero instead of becoming NaN."""
    length = np.sqrt(dot(a, a))[..., None]
    return np.divide(a, length, out=np.zeros_like(a, dtype=np.float64), where=length > 0)


def half_vector(l: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """h = normalize(l + v) and a mask of where it is defined (l ≠ −v)."""
    s = l + v
    length = np.sqrt(dot(s, s))
    defined = length > HALF_VECTOR_MIN_LENGTH
    h = s / np.where(defined, length, 1.0)[..., None]
    return h, defined


def vgroove_shadowing(nh: np.ndarray, nv: np.ndarray, nl: np.ndarray, hv: np.ndarray) -> np.ndarray:
    """Seed eq. 2 with the original Torrance–Sparrow 2s: min(1, 2 nh nv/hv, 2 nh nl/hv)."""
    hv = np.maximum(hv, EPSILON)
    return np.minimum(1.0, np.minimum(2.0 * nh * nv / hv, 2.0 * nh * nl / hv))


def masking_by_azimuth(table: tuple | None) -> bool:
    """Whether a G1 table is by polar angle and azimuth (rows of values) rather than by angle alone."""
    return table is not None and np.ndim(table) == 2


def masking_azimuth(k: np.ndarray, t: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The azimuth of k in the tangent frame, atan2(k·b, k·t) in degrees in [0, 360); 0 along n."""
    return np.degrees(np.arctan2(dot(k, b), dot(k, t))) % 360.0


def ndf_masking(table: tuple, cosine: np.ndarray, azimuth_deg: np.ndarray | None = None) -> np.ndarray:
    """G1 at the polar angle acos(cosine), linear in θ between the table's whole degrees; for a
    table by azimuth also linear in φ (`azimuth_deg`) between its columns, the last wrapping to the first.

    The table's values are clamped to [0, 1] as read: a table from elsewhere (an older server's G1,
    above 1 for an off-centre NDF) keeps G ≤ 1 and G·Li finite."""
    theta = np.degrees(np.arccos(np.clip(cosine, 0.0, 1.0)))
    index = np.minimum(np.floor(theta), MASKING_ANGLES_DEG[-1] - 1).astype(int)
    weights = np.clip(np.asarray(table, dtype=np.float64), 0.0, 1.0)
    if weights.ndim == 2:
        count = weights.shape[1]
        step = np.asarray(azimuth_deg, dtype=np.float64) * (count / 360.0)
        column = np.floor(step)
        left = column.astype(int) % count
        right, fraction = (left + 1) % count, step - column
        below, above = (
            weights[rows, left] + fraction * (weights[rows, right] - weights[rows, left]) for rows in (index, index + 1)
        )
    else:
        below, above = weights[index], weights[index + 1]
    return below + (theta - index) * (above - below)


def schlick_fresnel(f0: np.ndarray, hv: np.ndarray) -> np.ndarray:
    """Seed eq. 3 per RGB channel: f0 + (1 − f0)(1 − h·v)^5."""
    m = np.clip(1.0 - hv, 0.0, 1.0)[..., None]
    return f0 + (1.0 - f0) * m**5


def s_factor(
    nl: np.ndarray,
    nv: np.ndarray,
    nh: np.ndarray,
    hv: np.ndarray,
    li: np.ndarray,
    f0: np.ndarray,
    terms: Terms,
    azimuths: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Seed eq. 5: S = Li G F / (c (n·l)(n·v)), denominators floored at EPSILON; (..., 3).

    `azimuths` (of l and v, `masking_azimuth`) are read by a G1 table by azimuth only.
    """
    if not terms.shadowing:
        g = np.ones_like(nl)
    elif terms.masking is not None:
        phi_l: np.ndarray | None = None
        phi_v: np.ndarray | None = None
        if masking_by_azimuth(terms.masking):
            if azimuths is None:
                raise ValueError("a G1 table by azimuth needs the azimuths of l and v")
            phi_l, phi_v = azimuths
        g = ndf_masking(terms.masking, nl, phi_l) * ndf_masking(terms.masking, nv, phi_v)
    else:
        g = vgroove_shadowing(nh, nv, nl, hv)
    f = schlick_fresnel(f0, hv) if terms.fresnel else np.ones(np.shape(nl) + (3,))
    c = SPECULAR_CONVENTIONS[terms.specular_convention]
    denominator = c * np.maximum(nl, EPSILON) * np.maximum(nv, EPSILON)
    s = li * (g / denominator)[..., None] * f
    return np.clip(s, 0.0, 1.0) if terms.clamp_s else s


def specular_factor(
    n: np.ndarray,
    l: np.ndarray,
    v: np.ndarray,
    li: np.ndarray,
    f0: np.ndarray,
    terms: Terms,
    t: np.ndarray | None = None,
    b: np.ndarray | None = None,
) -> np.ndarray:
    """Everything of the specular term but ks and p(h): S·(n·l), or Li·(n·l) with S dropped.

    This is what the vertex tier computes per vertex and interpolates; it is 0 wherever the
    specular term is undefined. The tangent frame (t, b) is read only by a G1 table by azimuth,
    which needs it.
    """
    h, defined = half_vector(l, v)
    nl, nv, nh, hv = dot(n, l), dot(n, v), dot(n, h), dot(h, v)
    valid = defined & (nl > 0) & (nv > 0) & (nh > 0)
    if terms.drop_s:
        factor = li * np.maximum(nl, 0.0)[..., None]
    else:
        azimuths = None
        if terms.shadowing and masking_by_azimuth(terms.masking):
            if t is None or b is None:
                raise ValueError("a G1 table by azimuth needs the tangent frame (t, b)")
            azimuths = (masking_azimuth(l, t, b), masking_azimuth(v, t, b))
        factor = s_factor(nl, nv, nh, hv, li, f0, terms, azimuths) * np.maximum(nl, 0.0)[..., None]
    return np.where(valid[..., None], factor, 0.0)


def local_half_vector_xy(h: np.ndarray, t: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """NDF texture coordinates of h: x = h·t, y = h·b (seed Fig. 1; `ndf.projection`)."""
    return dot(h, t), dot(h, b)


def diffuse(n: np.ndarray, l: np.ndarray, li: np.ndarray, kd: np.ndarray) -> np.ndarray:
    """Seed eq. 4's diffuse term (kd/π) Li max(n·l, 0)."""
    return kd / np.pi * li * np.maximum(dot(n, l), 0.0)[..., None]


def diffuse_irradiance(irradiance: np.ndarray, kd: np.ndarray) -> np.ndarray:
    """Seed eq. 4's diffuse term under distributed light: (kd/π) ∫ Li (n·l)⁺ dω, given that integral.

    `diffuse` is the case of one directional light, whose irradiance is Li (n·l)⁺.
    """
    return kd / np.pi * irradiance


def radiance(
    n: np.ndarray,
    t: np.ndarray,
    b: np.ndarray,
    v: np.ndarray,
    lights: list[tuple[np.ndarray, np.ndarray]],
    ka: np.ndarray,
    kd: np.ndarray,
    ks: np.ndarray,
    f0: np.ndarray,
    ndf: NdfLookup,
    terms: Terms,
) -> np.ndarray:
    """Seed eq. 4 summed over lights, everything per element (the `pixel`/`reference` tiers).

    `lights` holds (l, Li) pairs: l the unit direction towards the light, shaped like n,
    Li its RGB radiance (3,). ka is added once.
    """
    out = np.broadcast_to(np.asarray(ka, dtype=np.float64), n.shape).copy()
    for l, li in lights:
        out += diffuse(n, l, li, kd)
        factor = specular_factor(n, l, v, li, f0, terms, t, b)
        lit = np.any(factor > 0, axis=-1)
        if not np.any(lit):
            continue
        h, _ = half_vector(l[lit], v[lit])
        x, y = local_half_vector_xy(h, t[lit], b[lit])
        out[lit] += ks * factor[lit] * ndf(x, y)
    return out
