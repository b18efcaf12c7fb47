"""The `pathtraced` tier against our reference tier, an independent implementation of the same
integral: direct light of a directional light and of the studio environment on the exact sphere
(the same mesh, normals and pixel centres in both), the white furnace against the directional
albedo, and Mitsuba's envmap against our environment mapping. A wrong reference fails here too
(tests/mutants/run.py, column `pathtraced`: the environment's reflection Jacobian)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from core.helpers import material_from_ndf, sphere_scene

from ndfshade_core.analysis.albedo import directional_albedo
from ndfshade_core.colour import display_values
from ndfshade_core.environment.lighting import Environment
from ndfshade_core.environment.mapping import rotate_about_y, texel_directions
from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.metrics import psnr
from ndfshade_core.ndf import presets
from ndfshade_core.options import RenderOptions
from ndfshade_core.pathtrace.render import render_pathtraced
from ndfshade_core.render import render
from ndfshade_core.render.raster import rasterize
from ndfshade_core.shading import normalize

REFERENCE = RenderOptions(tier="reference")


def covered_psnr(test: np.ndarray, reference: np.ndarray) -> float:
    """PSNR of display values over the pixels both images cover."""
    both = (test[..., 3] > 0) & (reference[..., 3] > 0)
    assert both.sum() > 0.5 * (reference[..., 3] > 0).sum()
    return psnr(display_values(test[both, :3]), display_values(reference[both, :3]))


MATERIALS = {
    "isotropic, V-groove, seed": lambda: material_from_ndf(presets.beckmann(64, 0.3), kd=(0.3, 0.3, 0.3)),
    "anisotropic, NDF masking, microfacet": lambda: material_from_ndf(
        presets.ggx(64, 0.15, 0.4),
        kd=(0.1, 0.2, 0.3),
        f0=(0.9, 0.6, 0.3),
        masking="ndf",
        specular_convention="microfacet",
    ),
}


@pytest.mark.parametrize("name", list(MATERIALS))
def test_direct_light_of_a_directional_light_agrees_with_the_reference(name):
    material, scene = MATERIALS[name](), sphere_scene(64, subdivisions=4, direction=(1.0, 0.6, 0.8))
    traced = render_pathtraced(scene, material, spp=64, max_depth=2)
    value = covered_psnr(traced, render(scene, material, REFERENCE))
    print(f"\n{name}: {value:.1f} dB at 64 spp")
    assert value >= 35.0


def test_uv_tangents_orient_the_lobe_as_the_reference_does():
    """An anisotropic lobe laid along the sphere's +u (around the equator), not its axis (the
    meridians): the path tracer reads the mesh's UV tangents as the reference does, and the two
    frames give visibly different highlights, so a path tracer falling back to the axis fails."""
    material = material_from_ndf(presets.ggx(64, 0.1, 0.45), kd=(0.1, 0.1, 0.1), tangent_source="uv")
    scene = sphere_scene(48, subdivisions=4, direction=(1.0, 0.6, 0.8))
    reference = render(scene, material, REFERENCE)
    traced = render_pathtraced(scene, material, spp=64, max_depth=2)
    along_axis = render(scene, replace(material, tangent_source="axis"), REFERENCE)
    value, apart = covered_psnr(traced, reference), covered_psnr(along_axis, reference)
    print(f"\nUV tangents: {value:.1f} dB at 64 spp (the axis frame's reference: {apart:.1f} dB)")
    assert value >= 35.0 and apart < value - 6.0


def test_direct_light_of_the_studio_environment_agrees_with_the_reference():
    material = MATERIALS["isotropic, V-groove, seed"]()
    scene = replace(
        sphere_scene(32, subdivisions=4), lights=(), environment=EnvironmentSpec(builtin="studio", rotation_deg=40.0)
    )
    traced = render_pathtraced(scene, material, spp=256, max_depth=2)
    value = covered_psnr(traced, render(scene, material, REFERENCE))
    print(f"\nstudio: {value:.1f} dB at 256 spp")
    assert value >= 36.0  # the issue asks 30; measured 38.7, and 33.2 with the reference's Jacobian halved


def test_direct_light_of_a_uniform_environment_agrees_with_the_reference():
    """No sparse texel: the reference's whole specular term comes from its NDF-disk quadrature."""
    material = MATERIALS["anisotropic, NDF masking, microfacet"]()
    scene = replace(sphere_scene(32, subdivisions=4), lights=())
    environment = Environment(np.full((16, 32, 3), 0.8, np.float32))
    traced = render_pathtraced(scene, material, spp=256, max_depth=2, environment=environment)
    value = covered_psnr(traced, render(scene, material, REFERENCE, environment=environment))
    print(f"\nuniform environment: {value:.1f} dB at 256 spp")
    assert value >= 35.0


def test_white_furnace_reflects_the_directional_albedo():
    """A constant environment, G = F = 1, kd = 0: each pixel reflects A(θv) of its view angle."""
    material = material_from_ndf(
        presets.beckmann(64, 0.4), kd=(0.0, 0.0, 0.0), shadowing=False, fresnel=False, specular_convention="microfacet"
    )
    scene = replace(sphere_scene(64, subdivisions=4), lights=())
    traced = render_pathtraced(
        scene, material, spp=64, max_depth=2, environment=Environment(np.ones((16, 32, 3), np.float32))
    )
    mesh = build_mesh(scene.mesh)
    gbuffer = rasterize(mesh.vertices, mesh.faces, scene.camera, scene.width, scene.height)
    n = normalize(gbuffer.interpolate(mesh.faces, mesh.normals))
    v = normalize(np.asarray(scene.camera.eye) - gbuffer.interpolate(mesh.faces, mesh.vertices))
    theta = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", n, v), 0.0, 1.0)))
    albedo = directional_albedo(material)
    expected = np.interp(theta, albedo.angles_deg, albedo.specular[:, 1])
    measured = traced[gbuffer.coverage, 1]
    print(f"\nfurnace: mean {measured.mean():.4f}, directional albedo {expected.mean():.4f}")
    assert measured.mean() == pytest.approx(expected.mean(), rel=0.01)


def test_mitsubas_envmap_shows_our_environment_where_we_do(tmp_path):
    """A hot texel on a dim map, turned by 30°: the envmap's radiance equals our lookup everywhere."""
    from ndfshade_core.pathtrace.bsdf import register
    from ndfshade_core.pathtrace.scene import ENVIRONMENT_FILE, environment_bitmap, environment_emitter, resolve

    register()
    import drjit as dr
    import mitsuba as mi

    radiance = np.full((16, 32, 3), 0.1, np.float32)
    radiance[5, 11] = (50.0, 20.0, 5.0)
    environment = Environment(radiance, intensity=2.0, rotation_deg=30.0)
    mi.Bitmap(environment_bitmap(environment)).write(str(tmp_path / ENVIRONMENT_FILE))
    emitter = mi.load_dict(resolve(environment_emitter(environment), tmp_path))
    hot = rotate_about_y(texel_directions(16, 32)[5, 11], 30.0)
    rng = np.random.default_rng(3)
    directions = normalize(np.concatenate([hot[None], rng.normal(size=(2000, 3))]))
    si = dr.zeros(mi.SurfaceInteraction3f, len(directions))
    si.wi = mi.Vector3f(*(-directions).T.astype(np.float32))
    theirs = np.asarray(emitter.eval(si), dtype=np.float64).reshape(3, -1).T
    ours = environment.lookup(directions)
    np.testing.assert_allclose(theirs[0], 2.0 * radiance[5, 11], rtol=1e-5)
    np.testing.assert_allclose(theirs, ours, rtol=1e-4, atol=1e-5)
