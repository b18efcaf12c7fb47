"""The reference tier under an environment: the white furnace against the independently
integrated directional albedo, one hot texel against a directional light, rotation, background."""

import math

import numpy as np
import pytest

from ndfshade_core.analysis.albedo import directional_albedo
from ndfshade_core.colour import display_values
from ndfshade_core.environment.lighting import Environment
from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.metrics import psnr
from ndfshade_core.ndf import presets
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.raster import rasterize
from ndfshade_core.scene import Light, MeshSpec, Scene
from ndfshade_core.shading import normalize

from .helpers import material_from_ndf

REFERENCE = RenderOptions(tier="reference")
SIZE = 32


def sphere(lights=(), size=SIZE, **fields) -> Scene:
    return Scene(
        mesh=MeshSpec(parameters=(("subdivisions", 4),)), lights=tuple(lights), width=size, height=size, **fields
    )


@pytest.mark.parametrize("convention", ["seed", "microfacet"])
def test_white_furnace_equals_the_directional_albedo(convention):
    material = material_from_ndf(
        presets.beckmann(64, 0.3),
        kd=(0, 0, 0),
        ks=(1, 1, 1),
        fresnel=False,
        shadowing=False,
        specular_convention=convention,
    )
    scene = sphere()
    image = render(scene, material, REFERENCE, environment=Environment(np.ones((32, 64, 3), np.float32)))
    mesh = build_mesh(scene.mesh)
    gbuffer = rasterize(mesh.vertices, mesh.faces, scene.camera, SIZE, SIZE)
    n = normalize(gbuffer.interpolate(mesh.faces, mesh.normals))
    v = normalize(np.asarray(scene.camera.eye) - gbuffer.interpolate(mesh.faces, mesh.vertices))
    theta_v = np.degrees(np.arccos(np.clip(np.sum(n * v, axis=-1), -1.0, 1.0)))
    chosen = np.arange(0, len(theta_v), 7)
    assert theta_v[chosen].max() > 75  # grazing views are among them
    albedo = directional_albedo(material, angles_deg=theta_v[chosen]).specular  # isotropic: φ does not matter
    ours = image[gbuffer.coverage][chosen, :3]
    assert np.max(np.abs(ours - albedo) / albedo) <= 5e-3


def texel_direction(i: int, j: int, height: int, width: int) -> np.ndarray:
    """The issue's mapping inverted by hand: θ = π(i+½)/H, φ = 2π((j+½)/W − ½)."""
    theta, phi = math.pi * (i + 0.5) / height, 2 * math.pi * ((j + 0.5) / width - 0.5)
    return np.array([math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi)])


def texel_solid_angle(i: int, height: int, width: int) -> float:
    return 2 * math.pi / width * (math.cos(math.pi * i / height) - math.cos(math.pi * (i + 1) / height))


def hot_texel(i: int, j: int, height: int = 32, width: int = 64, value: float = 500.0) -> np.ndarray:
    image = np.zeros((height, width, 3), np.float32)
    image[i, j] = (value, 0.8 * value, 0.6 * value)
    return image


MATERIAL = dict(ka=(0.0, 0.0, 0.0), kd=(0.2, 0.15, 0.1), f0=(0.9, 0.6, 0.5))


@pytest.mark.parametrize("i,j", [(9, 50), (5, 20)])
def test_one_hot_texel_lights_like_a_directional_light(i, j):
    material = material_from_ndf(presets.beckmann(64, 0.25, 0.4), tangent_axis=(0.0, 1.0, 0.0), **MATERIAL)
    image = hot_texel(i, j)
    lit = render(sphere(), material, REFERENCE, environment=Environment(image))
    light = Light(
        vector=tuple(texel_direction(i, j, 32, 64)),
        color=(1.0, 0.8, 0.6),
        intensity=500.0 * texel_solid_angle(i, 32, 64),
    )
    expected = render(sphere([light]), material, REFERENCE)
    assert expected[..., :3].max() > 0.05  # the light reaches the visible side
    # the texel is an area source (its bilinear tent, 11° across) seen by a lobe about 30° wide: close
    # to the light from its centre, not equal (test_environment_convergence checks the integral itself)
    assert psnr(display_values(lit[..., :3]), display_values(expected[..., :3])) >= 45.0


def test_rotation_turns_the_environment_counter_clockwise_seen_from_above():
    material = material_from_ndf(presets.beckmann(64, 0.3), **MATERIAL)
    i, j = 12, 63  # near +Z, the camera's side (u ≈ 1)
    rotated = render(sphere(), material, REFERENCE, environment=Environment(hot_texel(i, j), rotation_deg=90.0))
    x, y, z = texel_direction(i, j, 32, 64)
    # 90° right-handed about +Y takes +Z to +X: (x, y, z) → (z, y, −x)
    light = Light(vector=(z, y, -x), color=(1.0, 0.8, 0.6), intensity=500.0 * texel_solid_angle(i, 32, 64))
    expected = render(sphere([light]), material, REFERENCE)
    assert psnr(display_values(rotated[..., :3]), display_values(expected[..., :3])) >= 45.0
    brightness = rotated[..., :3].sum(axis=-1)
    assert brightness[:, SIZE // 2 :].sum() > 20 * brightness[:, : SIZE // 2].sum()  # lit from the right (+X)


def test_background_shows_the_environment_the_right_way_round():
    image = np.zeros((32, 64, 3), np.float32)
    image[:, 30:] = (1.0, 0.0, 0.0)  # u > 0.47: −Z and +X
    image[:, :30] = (0.0, 0.0, 1.0)  # u < 0.47: towards −X
    material = material_from_ndf(presets.beckmann(32, 0.3), **MATERIAL)
    scene = sphere(size=24, background=(0.0, 1.0, 0.0))  # looks along −Z; its corners are 15° off the axis
    shown = render(scene, material, REFERENCE, environment=Environment(image, intensity=2.0))
    assert shown[0, 0, 3] == 0 and shown[0, -1, 3] == 0
    assert np.allclose(shown[0, -1, :3], [2, 0, 0]) and np.allclose(shown[0, 0, :3], [0, 0, 2])  # right is +X
    plain = render(scene, material, REFERENCE, environment=Environment(image, background="colour"))
    assert np.array_equal(plain[0, 0, :3], [0.0, 1.0, 0.0])
    blurred = render(scene, material, REFERENCE, environment=Environment(image, background="blurred"))
    assert 0.05 < blurred[0, 0, 0] < 0.5  # the top-left corner (u ≈ 0.458) now sees some of the red
    assert np.allclose(blurred[0, -1, :3], [1, 0, 0])
