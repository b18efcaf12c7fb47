"""The material as a BSDF in numpy: its value, its sampling density and its samples, in a local
frame where n = z (Mitsuba's shading frame), for arrays of directions.

The value is the model's own (`shading`: the diffuse term and `specular_factor` times p(h), with
Li = 1), so the path tracer and the reference cannot drift apart in the formulas. Sampling mixes
two lobes: with probability `specular_weight` a half vector drawn from p(h)(n·h) dω_h by the
NDF's bilinear-exact tables (`environment.sampling`, the GL tiers' environment sampler) and
reflected, l = 2(h·v)h − v, density p_h / (4 h·v); otherwise a cosine-weighted l for the
diffuse term. Ambient is no reflection: the path tracer adds it as the surface's emission.
"""

from __future__ import annotations

import numpy as np

from ..environment.sampling import SamplingTables, build_tables, density, invert
from ..material import Material
from ..ndf import sample_bilinear
from ..ndf.normalize import LUMINANCE_WEIGHTS
from ..ndf.sampling import sample_texture
from ..shading import Terms, diffuse, half_vector, local_half_vector_xy, specular_factor

NORMAL = np.array([0.0, 0.0, 1.0])


class PaintedLobes:
    """The BSDF of one material under `terms` (the render's switches applied)."""

    def __init__(self, material: Material, terms: Terms) -> None:
        self.ndf = material.normalized_ndf().data
        self.ks, self.f0 = np.asarray(material.ks, dtype=np.float64), np.asarray(material.f0, dtype=np.float64)
        self.kd = np.asarray(material.kd, dtype=np.float64)
        self.texture = material.diffuse_texture_linear()
        self.terms = terms
        specular, matte = float(self.ks @ LUMINANCE_WEIGHTS), float(self.kd @ LUMINANCE_WEIGHTS)
        has_mass = bool(np.any(self.ndf @ LUMINANCE_WEIGHTS > 0))
        self.tables: SamplingTables | None = build_tables(self.ndf) if has_mass else None
        total = specular + matte
        self.specular_weight = 0.0 if self.tables is None or specular <= 0 else specular / total if matte > 0 else 1.0

    def diffuse_colour(self, uv: np.ndarray | None) -> np.ndarray:
        """kd at texture coordinates uv (N, 2), times the diffuse texture as the reference reads it."""
        if self.texture is None or uv is None:
            return self.kd
        return self.kd * sample_texture(self.texture, uv[:, 0], 1.0 - uv[:, 1], repeat=True)

    def value(
        self, v: np.ndarray, l: np.ndarray, t: np.ndarray, b: np.ndarray, uv: np.ndarray | None = None
    ) -> np.ndarray:
        """f(l, v)(n·l) per pair, (N, 3): what the model reflects towards v of unit light from l."""
        n = np.broadcast_to(NORMAL, v.shape)
        out = diffuse(n, l, np.ones(3), self.diffuse_colour(uv))
        factor = specular_factor(n, l, v, np.ones(3), self.f0, self.terms, t, b)
        lit = np.any(factor > 0, axis=-1)
        if np.any(lit):
            h, _ = half_vector(l[lit], v[lit])
            x, y = local_half_vector_xy(h, t[lit], b[lit])
            out[lit] += self.ks * factor[lit] * sample_bilinear(self.ndf, x, y)
        return out

    def pdf(self, v: np.ndarray, l: np.ndarray, t: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The density per solid angle with which `sample` draws l, (N,); 0 below the surface."""
        above = l[:, 2] > 0
        out = (1.0 - self.specular_weight) * np.maximum(l[:, 2], 0.0) / np.pi
        if self.tables is not None and self.specular_weight > 0:
            h, defined = half_vector(l, v)
            hv = np.einsum("ij,ij->i", h, v)
            x, y = local_half_vector_xy(h, t, b)
            per_h = density(self.tables, x, y) * np.maximum(h[:, 2], 0.0)
            reflected = np.where(defined & (hv > 0), per_h / (4.0 * np.where(hv > 0, hv, 1.0)), 0.0)
            out = out + self.specular_weight * reflected
        return np.where(above, out, 0.0)

    def sample(self, v: np.ndarray, t: np.ndarray, b: np.ndarray, pick: np.ndarray, xi: np.ndarray) -> np.ndarray:
        """Directions l (N, 3) drawn from `pdf`: `pick` (N,) chooses the lobe, xi (N, 2) places l in it;
        a draw that gives no direction above the surface points below it (−n), where pdf and value are 0."""
        r, phi = np.sqrt(xi[:, 0]), 2.0 * np.pi * xi[:, 1]
        l = np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(np.maximum(1.0 - xi[:, 0], 0.0))], axis=-1)
        specular = pick < self.specular_weight
        if self.tables is not None and np.any(specular):
            drawn = invert(self.tables, xi[specular])
            x, y = drawn[:, 0:1], drawn[:, 1:2]
            z = np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0))
            h = x * t[specular] + y * b[specular] + z * NORMAL
            hv = np.einsum("ij,ij->i", h, v[specular])[:, None]
            # a point outside the disk is no half vector (density 0): l points below the surface, pdf 0
            l[specular] = np.where(drawn[:, 2:3] > 0, 2.0 * hv * h - v[specular], -NORMAL)
        return l
