"""The isotropy rule in the GL tiers: a painted glint on a round lobe is not erased, and
`ndf.isotropy: "anisotropic"` keeps the tangent frame for any NDF.

The glint NDF comes from the shared vector file (`tests/vectors/ndf_normalization.json`),
where Python and JS agree it is not isotropic.
"""

from __future__ import annotations

import base64
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.ndf import disk_mask, pixel_centres, sample_bilinear
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.reference import render_reference
from ndfshade_core.render.shaders import variant_for
from ndfshade_core.scene import Light

from .scenes import isotropic_material, linear_relative_error, sphere_scene
from .vertex_oracle import render_vertex_tier

pytestmark = pytest.mark.gl

VECTORS = Path(__file__).parents[1] / "vectors" / "ndf_normalization.json"
GLINT_CASE = "round lobe with a painted glint (anisotropic)"


def glint_material() -> Material:
    case = next(c for c in json.loads(VECTORS.read_text())["cases"] if c["name"] == GLINT_CASE)
    return Material(ndf_image=base64.b64decode(case["png_base64"]), kd=(0.05, 0.05, 0.05), f0=(0.9, 0.9, 0.9))


def radial_version(material: Material) -> Material:
    """The NDF as the isotropic shortcut would read it: p(r, 0) at every texel."""
    data = material.normalized_ndf().data
    x, y = pixel_centres(*data.shape[:2])
    radial = sample_bilinear(data, np.sqrt(x * x + y * y), np.zeros_like(x)) * disk_mask(*data.shape[:2])[..., None]
    return replace(material, ndf_image=encode_png16(radial))


@pytest.fixture(scope="module")
def glint_scene():
    scene = sphere_scene(size=128, subdivisions=4, lights=(Light(vector=(0.4, 0.5, 1.0), intensity=2.0),))
    return scene, build_mesh(scene.mesh)


def expected_image(scene, material: Material, options: RenderOptions, mesh) -> np.ndarray:
    """The float64 method a GL tier implements (as in test_render_tiers)."""
    if options.tier == "vertex":
        return render_vertex_tier(scene, material, options, mesh)
    return render_reference(scene, material, options, mesh)


@pytest.mark.parametrize("tier", ["pixel", "ndf", "vertex"])
def test_a_painted_glint_survives_every_gl_tier(glint_scene, tier):
    scene, mesh = glint_scene
    material = glint_material()
    options = RenderOptions(tier=tier)
    assert variant_for(scene, material, options, mesh).anisotropic
    reference = render(scene, material, RenderOptions(tier="reference"), mesh)
    without_glint = render(scene, radial_version(material), RenderOptions(tier="reference"), mesh)
    gain = reference[..., :3].sum(-1) - without_glint[..., :3].sum(-1)
    row, col = np.unravel_index(np.argmax(gain), gain.shape)  # the glint pixel
    assert reference[row, col, :3].sum() > 5 * without_glint[row, col, :3].sum()
    image = render(scene, material, options, mesh)
    expected = expected_image(scene, material, options, mesh)
    assert linear_relative_error(image, expected) < 1e-3
    assert image[row, col, :3].sum() > 0.9 * expected[row, col, :3].sum() > 0


def test_treat_as_anisotropic_keeps_the_frame_for_a_round_lobe():
    scene = sphere_scene()
    mesh = build_mesh(scene.mesh)
    material = isotropic_material()
    options = RenderOptions(tier="pixel")
    assert not variant_for(scene, material, options, mesh).anisotropic
    forced = replace(material, ndf_isotropy="anisotropic")
    assert variant_for(scene, forced, options, mesh).anisotropic
    reference = render(scene, forced, RenderOptions(tier="reference"), mesh)
    assert linear_relative_error(render(scene, forced, options, mesh), reference) < 1e-3
