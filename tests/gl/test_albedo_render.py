"""Directional albedo at normal incidence measured from renders, in the reference and a GL tier.

The model is reciprocal (S, G, F(h·v) = F(h·l) and p(h) are symmetric in l and v), so
A(0) = ∫ f(n, v)(n·v) dv: light along n, and a wide camera one unit above a plane z = 0 whose
pixels see every v of the hemisphere. Pixel centres map uniformly onto a plane parallel to
the image, dω_v = dA cos θ / r² = dA / r³ and n·v = 1 / r, so A(0) = Σ Lo dA / r⁴.
F = 1, no masking, kd = 0: the specular convention alone sets the answer.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.ndf.presets import beckmann
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.camera import pixel_rays
from ndfshade_core.scene import Camera, Light, MeshSpec, Scene

pytestmark = pytest.mark.gl

SIZE, PIXELS = 10.0, 256
EXPECTED = {"microfacet": 1.0, "seed": 4.0 / math.pi}


def measured_albedo(tier: str, convention: str) -> float:
    material = Material(
        ndf_image=encode_png16(beckmann(128, 0.2)),
        ka=(0.0,) * 3,
        kd=(0.0,) * 3,
        ks=(1.0,) * 3,
        shadowing=False,
        fresnel=False,
        specular_convention=convention,
    )
    camera = Camera(eye=(0.0, 0.0, 1.0), yfov_deg=math.degrees(2 * math.atan(SIZE / 2)))
    scene = Scene(
        mesh=MeshSpec(builtin="plane", parameters=(("size", SIZE),)),
        camera=camera,
        lights=(Light(vector=(0.0, 0.0, 1.0)),),
        width=PIXELS,
        height=PIXELS,
    )
    image = render(scene, material, RenderOptions(tier=tier))
    rays = pixel_rays(camera, PIXELS, PIXELS)
    hits = np.asarray(camera.eye) + rays / -rays[..., 2:3]
    r = np.sqrt(hits[..., 0] ** 2 + hits[..., 1] ** 2 + 1.0)
    cell = (SIZE / PIXELS) ** 2
    return float(np.sum(image[..., 0] * image[..., 3] * cell / r**4))


@pytest.mark.parametrize("tier", ["reference", "pixel"])
@pytest.mark.parametrize("convention", ["microfacet", "seed"])
def test_albedo_at_normal_incidence_follows_the_convention(tier, convention):
    assert measured_albedo(tier, convention) == pytest.approx(EXPECTED[convention], abs=1e-3)
