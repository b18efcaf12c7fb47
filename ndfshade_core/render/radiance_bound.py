"""The float32 bound every render is held to: max(1, ks) × NDF peak × radiance ≤ MAX_RADIANCE_PRODUCT.

Each input has its own range (ks ≤ 1e6, a light's colour × intensity ≤ 1e12, an environment's
E × intensity ≤ 1e24, a raw NDF's peak ≤ 1e18), but the specular term multiplies them, so
together they can overflow float32 (3.4e38) in the GL tiers and in the reference's float32
output. What the GL tiers form, with the cosines floored at ε = 1e-4 (`shading.EPSILON`),
G ≤ 1 and F ≤ 1:

* a light's term (ks · S(n·l)) · p: S(n·l) ≤ Li / (c ε) ≤ 3.2e3 Li, so at most 3.2e3 · ks · Li · peak;
* an environment sample E · S(n·l) · p / density (env.glsl): p / density ≤ 4 (h·v) / (n·h) times
  the NDF's disk integral (≤ π peak), with n·h ≥ 0.02 at the samples, so at most 2e6 · E · peak,
  before ks multiplies the mean;
* a sparse texel is a light of radiance E Ω, and Σ Ω = 4π, so all of them together are at most
  one light of 4π E.

With radiance R = Σ_lights max(colour × intensity) + 4π · max(E) · intensity, the product
max(1, max ks) · peak · R ≤ 1e32 keeps every one of these below 2e38 and their sum finite.
Ambient and diffuse are far inside it (kd ≤ 1e6, irradiance ≤ 4π E). A scene and material
beyond it are refused, naming the radiance field that contributes most.
"""

from __future__ import annotations

import numpy as np

from ..environment.lighting import Environment
from ..errors import InputError
from ..material import Material
from ..scene import Scene

MAX_RADIANCE_PRODUCT = 1e32


def check_radiance_bound(scene: Scene, material: Material, environment: Environment | None) -> None:
    """Raise InputError when max(1, ks) × NDF peak × the scene's radiance exceeds MAX_RADIANCE_PRODUCT."""
    sources = {
        f"lights[{i}].intensity": float(max(light.color)) * light.intensity for i, light in enumerate(scene.lights)
    }
    if environment is not None:
        brightest = float(np.max(environment.radiance, initial=0.0))
        sources["environment.intensity"] = 4.0 * np.pi * brightest * environment.intensity
    radiance = sum(sources.values())
    if radiance == 0.0:
        return
    ks = max(1.0, *material.ks)
    peak = material.normalized_ndf().peak
    if ks * peak * radiance <= MAX_RADIANCE_PRODUCT:
        return
    field = max(sources, key=sources.__getitem__)
    raise InputError(
        f"radiance {radiance:.3g} × NDF peak {peak:.3g} × ks {ks:.3g} = {radiance * peak * ks:.3g} is "
        f"above {MAX_RADIANCE_PRODUCT:.0e}, where float32 shading overflows; lower the light or "
        "environment intensity, ks, or normalize the NDF",
        field,
    )
