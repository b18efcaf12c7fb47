"""The seed's Fig. 3 behaviour in the GL tiers: with f0 = (1, .57, .57) the highlight is tinted
at normal incidence, whiter towards grazing (Schlick), and white with Fresnel off."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.ndf.presets import beckmann
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Light

from .scenes import sphere_scene

pytestmark = pytest.mark.gl

METAL = Material(ndf_image=encode_png16(beckmann(64, 0.15)), kd=(0.0, 0.0, 0.0), f0=(1.0, 0.57, 0.57))


def highlight_green_over_red(direction, tier: str, fresnel: bool = True) -> float:
    """G/R of the brightest pixel (no diffuse, so this is F's tint)."""
    scene = sphere_scene(size=80, subdivisions=4, lights=(Light(vector=direction, intensity=3.0),))
    image = render(scene, METAL.with_terms(fresnel=fresnel), RenderOptions(tier=tier))
    row, column = np.unravel_index(np.argmax(image[..., 0]), image.shape[:2])
    red, green = image[row, column, :2]
    assert red > 0.05
    return float(green / red)


@pytest.mark.parametrize("tier", ["vertex", "pixel"])
def test_highlight_tint_follows_fresnel(tier):
    facing = highlight_green_over_red((0.0, 0.0, 1.0), tier)
    grazing = highlight_green_over_red((1.0, 0.0, -1.5), tier)  # back light: h·v ≈ 0.3
    assert facing == pytest.approx(0.57, abs=0.01)
    assert grazing > facing + 0.04
    assert highlight_green_over_red((1.0, 0.0, -1.5), tier, fresnel=False) == pytest.approx(1.0, abs=1e-5)
