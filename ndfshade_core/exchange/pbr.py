"""The standard glTF PBR approximation of an ndfshade material (docs/export.md, "glTF export").

Roughness and anisotropy come from the anisotropic GGX fit of the painted NDF
(`analysis.fit`): glTF's GGX has alpha = roughness² along the bitangent-side axis and
mix(alpha, 1, strength²) along the anisotropy direction, which is the tangent turned by
`anisotropyRotation` towards the bitangent (KHR_materials_anisotropy). The fit reports
alpha_x >= alpha_y and the rotation of the alpha_x axis from t towards b = n × t, so
roughness = sqrt(alpha_y) and strength = sqrt((alpha_x - alpha_y) / (1 - alpha_y)), both
alphas clamped to glTF's range [0, 1].

Reflectance: a material whose f0 is metal-like (luminance >= 0.5, which no dielectric
reaches) and whose diffuse is below a tenth of that is written as metallic with base colour
f0·ks; any other as a dielectric with base colour kd and KHR_materials_specular holding
F0 = f0·ks (specularColorFactor is relative to the default 0.04). With Fresnel switched off
f0 counts as 1. ka becomes the emissive colour.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analysis.fit import LUMINANCE, Fit, fit_ndf
from ..material import Material

DIELECTRIC_F0 = 0.04  # glTF's F0 for ior 1.5, which specularColorFactor scales
METAL_F0_LUMINANCE = 0.5
METAL_DIFFUSE_RATIO = 0.1


@dataclass(frozen=True)
class PbrApproximation:
    """glTF material parameters: core metallic-roughness plus the two extensions' values."""

    base_color: tuple[float, float, float]
    metallic: float
    roughness: float
    anisotropy_strength: float
    anisotropy_rotation: float  # radians, from the tangent towards the bitangent
    specular_factor: float | None  # None: metallic, KHR_materials_specular not needed
    specular_color: tuple[float, float, float] | None
    emissive: tuple[float, float, float]
    fit: Fit

    def anisotropic(self) -> bool:
        """Whether KHR_materials_anisotropy changes anything (strength above zero)."""
        return self.anisotropy_strength > 0.0


def roughness_and_anisotropy(fit: Fit) -> tuple[float, float, float]:
    """(roughness, anisotropyStrength, anisotropyRotation) of a GGX fit, alphas clamped to [0, 1]."""
    alpha_b = min(fit.alpha_y, 1.0)
    alpha_t = min(fit.alpha_x, 1.0)
    strength = 0.0 if alpha_b >= 1.0 else math.sqrt(max(alpha_t - alpha_b, 0.0) / (1.0 - alpha_b))
    return math.sqrt(alpha_b), min(strength, 1.0), math.radians(fit.rotation_deg)


def _triple(values: np.ndarray) -> tuple[float, float, float]:
    red, green, blue = (float(c) for c in values)
    return red, green, blue


def _clamp01(values: np.ndarray) -> tuple[float, float, float]:
    return _triple(np.clip(values, 0.0, 1.0))


def approximate(material: Material, isotropic: bool) -> PbrApproximation:
    """The PBR approximation of `material`; `isotropic` (the renderers' isotropy decision) drops
    the anisotropy, whose direction would then be the fit's noise."""
    fit = fit_ndf(material.normalized_ndf().data, "ggx")
    roughness, strength, rotation = roughness_and_anisotropy(fit)
    if isotropic:
        strength, rotation = 0.0, 0.0
    f0 = np.asarray(material.f0 if material.fresnel else (1.0, 1.0, 1.0))
    ks, kd = np.asarray(material.ks), np.asarray(material.kd)
    reflectance = f0 * ks
    f0_luminance = float(f0 @ LUMINANCE)
    metal = f0_luminance >= METAL_F0_LUMINANCE and float(kd @ LUMINANCE) < METAL_DIFFUSE_RATIO * f0_luminance
    if metal:
        base, metallic, factor, colour = _clamp01(reflectance), 1.0, None, None
    else:
        factor = min(1.0, float(ks.max()))
        colour = _triple(reflectance / (DIELECTRIC_F0 * factor) if factor > 0 else np.ones(3))
        base, metallic = _clamp01(kd), 0.0
    return PbrApproximation(
        base, metallic, roughness, strength, rotation, factor, colour, _clamp01(np.asarray(material.ka)), fit
    )
