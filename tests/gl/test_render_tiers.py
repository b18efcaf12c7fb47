"""Each GL tier against an independent float64 evaluation of the same method.

pixel → the reference tier; ndf → the reference of the S-dropped model; vertex → the vertex
oracle (per-vertex factor, interpolated). Shading is compared where both cover a pixel
(GL's fixed-point edge rule may flip a few silhouette pixels, counted separately), twice:
PSNR of display values, and the largest relative error of linear, unclipped radiance
(`scenes.linear_relative_error`), which sees the highlight cores above 1 that display
values clip. The NDF is mirror-symmetric in neither axis, so a flipped lookup shows. The
thresholds sit far below float32 agreement (> 100 dB; ≈ 1e-5 relative) and far above what
a missing or wrong term gives (≈ 25 dB; a Fresnel exponent of 4 is ≈ 4e-3 relative).
"""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.metrics import error_stats
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.reference import render_reference
from ndfshade_core.render.shaders import variant_for

from .scenes import (
    anisotropic_material,
    asymmetric_material,
    checker_png,
    common_coverage,
    isotropic_material,
    linear_relative_error,
    sphere_scene,
)
from .vertex_oracle import render_vertex_tier

pytestmark = pytest.mark.gl

AGREEMENT_DB = 80.0
AGREEMENT_RELATIVE = 1e-3
MAX_EDGE_PIXELS = 0.004  # fraction of the image whose coverage may differ


def compare(image: np.ndarray, expected: np.ndarray) -> dict:
    both = common_coverage(image, expected)
    edge = np.count_nonzero((image[..., 3] > 0) != (expected[..., 3] > 0))
    assert edge <= MAX_EDGE_PIXELS * both.size
    return {**error_stats(image[both], expected[both]), "max_relative": linear_relative_error(image, expected)}


def agrees(stats: dict) -> bool:
    """Both measures within the float32 bars."""
    return stats["psnr_db"] > AGREEMENT_DB and stats["max_relative"] < AGREEMENT_RELATIVE


@pytest.fixture(scope="module")
def scene():
    return sphere_scene()


@pytest.fixture(scope="module")
def mesh(scene):
    return build_mesh(scene.mesh)


@pytest.mark.parametrize(
    "shadowing, fresnel, clamp_s",
    [(True, True, False), (False, True, False), (True, False, False), (False, False, True)],
)
def test_pixel_tier_matches_the_reference(scene, mesh, shadowing, fresnel, clamp_s):
    material = asymmetric_material()
    options = RenderOptions(tier="pixel", shadowing=shadowing, fresnel=fresnel, clamp_s=clamp_s)
    reference = render(
        scene, material, RenderOptions(tier="reference", shadowing=shadowing, fresnel=fresnel, clamp_s=clamp_s), mesh
    )
    assert agrees(compare(render(scene, material, options, mesh), reference))


def test_a_wrong_term_fails_the_threshold(scene, mesh):
    material = anisotropic_material()
    reference = render(scene, material, RenderOptions(tier="reference"), mesh)
    for wrong in (RenderOptions(tier="pixel", fresnel=False), RenderOptions(tier="pixel", shadowing=False)):
        assert compare(render(scene, material, wrong, mesh), reference)["psnr_db"] < AGREEMENT_DB - 30


def test_pixel_tier_with_uv_tangents_and_diffuse_texture(scene, mesh):
    material = asymmetric_material(tangent_source="uv", tangent_axis=(0.0, 0.0, 1.0), diffuse_texture=checker_png())
    reference = render(scene, material, RenderOptions(tier="reference"), mesh)
    assert agrees(compare(render(scene, material, RenderOptions(tier="pixel"), mesh), reference))


def test_ndf_tier_matches_the_s_dropped_reference(scene, mesh):
    material = asymmetric_material()
    expected = render_reference(scene, material, RenderOptions(tier="ndf"), mesh)
    assert agrees(compare(render(scene, material, RenderOptions(tier="ndf"), mesh), expected))


@pytest.mark.parametrize("vertex_ndf_coords, tangent_source", [(False, "axis"), (True, "axis"), (True, "uv")])
def test_vertex_tier_matches_the_vertex_method(scene, mesh, vertex_ndf_coords, tangent_source):
    material = asymmetric_material(tangent_source=tangent_source)
    options = RenderOptions(tier="vertex", vertex_ndf_coords=vertex_ndf_coords)
    stats = compare(render(scene, material, options, mesh), render_vertex_tier(scene, material, options, mesh))
    assert agrees(stats)


def test_vertex_ndf_coords_with_an_isotropic_ndf_are_the_seeds_projected_h(scene, mesh):
    # A round lobe would allow the isotropic shortcut, but per-vertex coordinates are the
    # seed's (h·t, h·b), interpolated: the same method as for any NDF.
    material = isotropic_material()
    options = RenderOptions(tier="vertex", vertex_ndf_coords=True)
    assert variant_for(scene, material, options, mesh).anisotropic
    assert agrees(compare(render(scene, material, options, mesh), render_vertex_tier(scene, material, options, mesh)))


def test_vertex_tier_approximates_the_reference_on_a_smooth_sphere():
    scene = sphere_scene(size=96, subdivisions=5)
    mesh = build_mesh(scene.mesh)
    material = anisotropic_material()
    reference = render(scene, material, RenderOptions(tier="reference"), mesh)
    assert compare(render(scene, material, RenderOptions(tier="vertex"), mesh), reference)["psnr_db"] > 35.0


def test_isotropic_ndf_uses_the_shortcut_without_tangents(scene, mesh):
    from ndfshade_core.render.gl import warm_renderer

    material = isotropic_material(tangent_source="uv")
    reference = render(scene, material, RenderOptions(tier="reference"), mesh)
    image = render(scene, material, RenderOptions(tier="pixel"), mesh)
    assert compare(image, reference)["psnr_db"] > 60.0  # the shortcut's own small lookup error
    entry = next(reversed(warm_renderer().meshes.values()))
    assert entry.node.mesh.is_visible
    assert all(primitive.tangents is None and primitive.texcoord_0 is None for primitive in entry.node.mesh.primitives)


def test_background_where_nothing_is_drawn(mesh):
    scene = sphere_scene(background=(0.25, 2.5, 0.0))
    image = render(scene, isotropic_material(), RenderOptions(tier="pixel"), mesh)
    empty = image[..., 3] == 0
    assert empty[0, 0] and np.all(image[empty, :3] == np.float32([0.25, 2.5, 0.0]))
    assert np.all(image[~empty, 3] == 1.0)
