"""Directional albedo A(θv) = ∫ f(l,v)(n·l) dl of a material, per RGB channel and term.

The specular integral runs over the half vector on the NDF's own disk (x, y) = (h·t, h·b):
l = 2(h·v)h − v, dl = 4(h·v) dh (the reflection Jacobian of Walter et al. 2007) and dh = dx dy/(n·h) (docs/model.md,
"Normalization"), so a sharp painted lobe is integrated where its mass is, on a grid (`ndf.disk`) whose
cells are those of the bilinear interpolant split `subdivisions`² ways (exact for p itself).
The BRDF is `shading.specular_factor` and `shading.diffuse` (Li = 1), nothing re-derived.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .. import shading
from ..material import Material
from ..ndf.disk import half_vectors, view_direction
from ..options import RenderOptions

DEFAULT_ANGLES_DEG = tuple(float(a) for a in range(90))


@dataclass(frozen=True)
class Albedo:
    """A(θv) per term: `diffuse` and `specular` are (N, 3) over `angles_deg` (N,)."""

    angles_deg: np.ndarray
    diffuse: np.ndarray
    specular: np.ndarray

    @property
    def total(self) -> np.ndarray:
        """Diffuse plus specular, (N, 3)."""
        return self.diffuse + self.specular

    def energy_gain(self) -> tuple[float, float] | None:
        """(angle in degrees, value) of the largest total A where it exceeds 1, else None."""
        per_angle = self.total.max(axis=1)
        k = int(np.argmax(per_angle))
        return (float(self.angles_deg[k]), float(per_angle[k])) if per_angle[k] > 1.0 else None

    def to_json(self) -> dict:
        """Plain lists, for the CLI and the shared test vectors."""
        gain = self.energy_gain()
        return {
            "angles_deg": self.angles_deg.tolist(),
            "diffuse": self.diffuse.tolist(),
            "specular": self.specular.tolist(),
            "energy_gain": None if gain is None else {"angle_deg": gain[0], "value": gain[1]},
        }


def specular_albedo(
    ndf: np.ndarray, v: np.ndarray, ks: np.ndarray, f0: np.ndarray, terms: shading.Terms, subdivisions: int = 2
) -> np.ndarray:
    """∫ ks S(l,v) p(h) (n·l) dl for one unit v in the local frame (n = z, t = x, b = y); (3,)."""
    h, p, cell = half_vectors(ndf, subdivisions)
    nh = h[:, 2]
    hv = h @ v
    l = 2.0 * hv[:, None] * h - v
    n = np.broadcast_to([0.0, 0.0, 1.0], h.shape)
    vs = np.broadcast_to(v, h.shape)
    t, b = np.broadcast_to([1.0, 0.0, 0.0], h.shape), np.broadcast_to([0.0, 1.0, 0.0], h.shape)
    factor = shading.specular_factor(n, l, vs, np.ones(3), np.asarray(f0, dtype=np.float64), terms, t, b)
    # dl = 4 (h·v) dh, dh = dx dy / (n·h): the rim (n·h → 0) carries p·(h·v)/(n·h), kept finite
    # by the same floor the model uses
    jacobian = 4.0 * np.maximum(hv, 0.0) / np.maximum(nh, shading.EPSILON)
    return np.asarray(ks, dtype=np.float64) * np.einsum("ic,i,ic->c", factor, jacobian * cell, p)


def diffuse_albedo(kd: np.ndarray, samples: int = 256) -> np.ndarray:
    """∫ (kd/π)(n·l) dl over the hemisphere by midpoint quadrature in θ (the term has no φ); (3,)."""
    theta = (np.arange(samples) + 0.5) * (np.pi / 2) / samples
    l = np.stack([np.sin(theta), np.zeros_like(theta), np.cos(theta)], axis=-1)
    n = np.broadcast_to([0.0, 0.0, 1.0], l.shape)
    values = shading.diffuse(n, l, np.ones(3), np.asarray(kd, dtype=np.float64))
    return 2.0 * np.pi * np.einsum("ic,i->c", values, np.sin(theta)) * (np.pi / 2) / samples


def directional_albedo(
    material: Material, angles_deg: ArrayLike = DEFAULT_ANGLES_DEG, phi_deg: float = 0.0, subdivisions: int = 2
) -> Albedo:
    """A(θv) of a material at view azimuth φ (from the tangent), per term and channel."""
    ndf = material.normalized_ndf().data
    terms = RenderOptions(tier="reference").terms(material)  # the material's G, F, convention and masking
    angles = np.asarray(angles_deg, dtype=np.float64)
    ks, f0 = np.asarray(material.ks, dtype=np.float64), np.asarray(material.f0, dtype=np.float64)
    specular = np.array([specular_albedo(ndf, view_direction(a, phi_deg), ks, f0, terms, subdivisions) for a in angles])
    diffuse = np.broadcast_to(diffuse_albedo(np.asarray(material.kd, dtype=np.float64)), specular.shape).copy()
    return Albedo(angles, diffuse, specular)
