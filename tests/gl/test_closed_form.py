"""GL radiance against the seed's eq. 4 in closed form, not against the reference tier.

A plane facing the camera, lit from the camera: the centre pixel has n = l = v = h, so
G = 1, F = f0, S = Li f0 / π and p(h) = p(0) = 1 / (π m²) for a normalized Beckmann lobe.
This pins the absolute scale (π in S and in the diffuse term, ambient once, the NDF's
normalization with dω = dx dy / (n·h)), which a GL-against-reference comparison cannot
see when both sides share a mistake.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.ndf.presets import beckmann
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Light, MeshSpec, Scene

pytestmark = pytest.mark.gl

ROUGHNESS = 0.3
KA, KD, KS, F0, LI = 0.02, 0.3, 0.8, 0.5, 1.5


def expected_centre(tier: str, lights: int) -> float:
    p0 = 1.0 / (math.pi * ROUGHNESS**2)
    specular = KS * LI * p0 * (1.0 if tier == "ndf" else F0 / math.pi)
    return KA + lights * (KD / math.pi * LI + specular)


@pytest.mark.parametrize("tier", ["pixel", "ndf", "reference"])
@pytest.mark.parametrize("lights", [1, 2])
def test_centre_pixel_matches_eq_4_in_closed_form(tier, lights):
    # odd size: the lobe's centre is a texel centre, so p(0) is exact up to normalization
    material = Material(
        ndf_image=encode_png16(beckmann(255, ROUGHNESS)), ka=(KA,) * 3, kd=(KD,) * 3, ks=(KS,) * 3, f0=(F0,) * 3
    )
    scene = Scene(
        mesh=MeshSpec(builtin="plane", parameters=()),
        width=65,
        height=65,
        lights=tuple(Light(vector=(0.0, 0.0, 1.0), intensity=LI) for _ in range(lights)),
    )
    centre = render(scene, material, RenderOptions(tier=tier))[32, 32, :3]
    np.testing.assert_allclose(centre, expected_centre(tier, lights), rtol=2e-3)
