"""The GL tiers under an environment (docs/environment.md, "Environment lighting"): a hot texel lights like
a directional light, constant environments give the closed forms, backgrounds and the
elimination of a dark environment behave, all through the real pyrender/EGL renderer."""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest

from ndfshade_core.environment.mapping import rotate_about_y, texel_directions, texel_solid_angles
from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.metrics import error_stats
from ndfshade_core.ndf.presets import PRESETS
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Light

from .scenes import anisotropic_material, asymmetric_material, furnace_albedo, isotropic_material, sphere_scene

pytestmark = pytest.mark.gl

DARK = (Light(intensity=0.0),)


def npy_uri(radiance: np.ndarray) -> str:
    """An environment image as a `data:` URI of a .npy float array."""
    buffer = io.BytesIO()
    np.save(buffer, np.asarray(radiance, dtype=np.float32))
    return "data:application/octet-stream;base64," + base64.b64encode(buffer.getvalue()).decode()


def hot_texel(height: int = 64, width: int = 128, row: int = 21, column: int = 83, value: float = 800.0):
    """A black map with one hot texel: (radiance, its centre direction, E Ω)."""
    radiance = np.zeros((height, width, 3), dtype=np.float32)
    radiance[row, column] = (value, 0.8 * value, 0.6 * value)
    omega = texel_solid_angles(height, width)[row, column]
    return radiance, texel_directions(height, width)[row, column], radiance[row, column].astype(np.float64) * omega


@pytest.mark.parametrize("tier", ["pixel", "vertex", "ndf"])
@pytest.mark.parametrize("make_material", [asymmetric_material, isotropic_material], ids=["asymmetric", "isotropic"])
def test_one_hot_texel_lights_like_a_directional_light(tier, make_material):
    radiance, direction, power = hot_texel()
    rotation, intensity = 35.0, 1.5
    world = rotate_about_y(direction, rotation)  # where the turned environment puts the texel
    material = make_material()
    lit = sphere_scene(
        72,
        lights=(
            Light(vector=tuple(world), color=tuple(power / power.max()), intensity=float(power.max() * intensity)),
        ),
    )
    environment = EnvironmentSpec(
        image=npy_uri(radiance), intensity=intensity, rotation_deg=rotation, background="colour"
    )
    # the environment's S is per pixel in every tier (env.glsl): the vertex tier's light is compared per pixel
    expected = render(lit, material, RenderOptions(tier="pixel" if tier == "vertex" else tier))
    got = render(
        sphere_scene(72, lights=DARK, environment=environment), material, RenderOptions(tier=tier, env_samples=256)
    )
    assert float(expected[..., :3].max()) > 0.5  # the light shows
    assert error_stats(got, expected)["psnr_db"] >= 40.0
    turned = render(
        sphere_scene(
            72,
            lights=DARK,
            environment=EnvironmentSpec(
                image=npy_uri(radiance), intensity=intensity, rotation_deg=-rotation, background="colour"
            ),
        ),
        material,
        RenderOptions(tier=tier, env_samples=256),
    )
    assert error_stats(turned, expected)["psnr_db"] < 30.0  # the turn's sense matters


def _uniform(value: float = 1.0) -> EnvironmentSpec:
    return EnvironmentSpec(image=npy_uri(np.full((32, 64, 3), value, dtype=np.float32)), background="colour")


def test_a_constant_environment_lights_the_diffuse_term_with_pi_times_its_radiance():
    """Irradiance of E = c is π c everywhere, so the diffuse term is kd c exactly."""
    material = isotropic_material(ka=(0.0, 0.0, 0.0), ks=(0.0, 0.0, 0.0))
    scene = sphere_scene(
        48,
        lights=DARK,
        environment=EnvironmentSpec(
            image=npy_uri(np.full((32, 64, 3), 0.7, dtype=np.float32)), intensity=2.0, background="colour"
        ),
    )
    image = render(scene, material)
    covered = image[..., 3] > 0
    np.testing.assert_allclose(
        image[covered, :3], np.broadcast_to(np.array(material.kd) * 1.4, (covered.sum(), 3)), rtol=2e-3
    )


@pytest.mark.parametrize(
    "shape", [(1, 1), (8, 1), (1, 8), (2, 4), (3, 5), (7, 3), (5, 9), (32, 64)], ids=lambda s: f"{s[0]}x{s[1]}"
)
def test_a_uniform_map_of_any_size_lights_the_diffuse_term_to_kd(shape):
    """E = 1, kd = 1, ks = 0 in the pixel tier: 1 at every pixel to 1e-3 for every size the loader
    takes (the irradiance map integrates the bilinear E: `prefilter.irradiance_map`)."""
    material = Material(ndf_image=encode_png16(PRESETS["beckmann"](16, 0.3)), ka=(0, 0, 0), kd=(1, 1, 1), ks=(0, 0, 0))
    environment = EnvironmentSpec(image=npy_uri(np.ones(shape + (3,))), background="colour")
    image = render(sphere_scene(32, lights=DARK, environment=environment), material, RenderOptions(tier="pixel"))
    covered = image[..., 3] > 0
    np.testing.assert_allclose(image[covered, :3], 1.0, atol=1e-3)


def test_white_furnace_specular_matches_the_directional_albedo():
    """E = 1, kd = 0, G = F = 1: each pixel is the specular albedo A(θv) (analysis.albedo, an
    independent quadrature over the NDF's disk); 256 samples within 1 % on average."""
    material = Material(
        ndf_image=encode_png16(PRESETS["beckmann"](96, 0.25)),
        ka=(0, 0, 0),
        kd=(0, 0, 0),
        shadowing=False,
        fresnel=False,
    )
    scene = sphere_scene(64, subdivisions=4, lights=DARK, environment=_uniform())
    coverage, theta, expected = furnace_albedo(scene, material)
    image = render(scene, material, RenderOptions(env_samples=256))
    inside = theta < 75.0
    relative = np.abs(image[coverage, 0][inside] - expected[inside]) / expected[inside]
    assert relative.mean() < 0.01
    assert np.percentile(relative, 95) < 0.03


def test_an_environment_of_intensity_zero_is_eliminated_bit_for_bit():
    material = anisotropic_material()
    lights = (Light(vector=(1.0, 1.0, 1.0), intensity=2.0),)
    plain = render(sphere_scene(48, lights=lights), material)
    dark = render(
        sphere_scene(
            48, lights=lights, environment=EnvironmentSpec(builtin="studio", intensity=0.0, background="colour")
        ),
        material,
    )
    assert np.array_equal(plain, dark)


def test_the_sample_count_changes_the_specular_term_only():
    material = anisotropic_material()
    scene = sphere_scene(48, lights=DARK, environment=EnvironmentSpec(builtin="studio", background="colour"))
    few, many = (render(scene, material, RenderOptions(env_samples=n)) for n in (4, 128))
    assert not np.array_equal(few, many)
    diffuse = anisotropic_material(ks=(0.0, 0.0, 0.0))
    assert np.array_equal(
        render(scene, diffuse, RenderOptions(env_samples=4)), render(scene, diffuse, RenderOptions(env_samples=128))
    )


def test_backgrounds_show_the_environment_its_blur_or_the_colour():
    sky = np.zeros((64, 128, 3), dtype=np.float32)
    sky[:32] = (0.2, 0.4, 0.9)  # the upper hemisphere
    sky[32:] = (0.3, 0.2, 0.1)
    material = isotropic_material()
    images = {}
    for background in ("environment", "blurred", "colour"):
        scene = sphere_scene(
            64,
            lights=DARK,
            background=(0.05, 0.6, 0.05),
            environment=EnvironmentSpec(image=npy_uri(sky), background=background),
        )
        images[background] = render(scene, material)
    empty = images["colour"][..., 3] == 0
    assert np.all(images["colour"][empty, :3] == np.float32([0.05, 0.6, 0.05]))
    environment = images["environment"]
    top, bottom = environment[0, :, :3].mean(axis=0), environment[-1, :, :3].mean(axis=0)
    # the camera looks along −z level: the image's top rows see the sky, its bottom rows the ground
    np.testing.assert_allclose(top, (0.2, 0.4, 0.9), rtol=1e-5)
    np.testing.assert_allclose(bottom, (0.3, 0.2, 0.1), rtol=1e-5)
    # the horizon's step in blue, down the image's left column: spread over more rows when blurred
    steps = {name: np.abs(np.diff(images[name][:, 0, 2])) for name in ("environment", "blurred")}
    assert steps["blurred"].max() < 0.5 * steps["environment"].max()
    assert np.count_nonzero(steps["blurred"] > 1e-3) > 2 * np.count_nonzero(steps["environment"] > 1e-3)
    for image in images.values():  # the mesh is the same whatever is behind it
        assert np.array_equal(image[~empty], images["colour"][~empty])


def test_env_samples_is_validated_and_named():
    from ndfshade_core.errors import InputError

    for bad in (0, 1025, 2.5, True):
        with pytest.raises(InputError) as caught:
            RenderOptions(env_samples=bad)
        assert caught.value.field == "env_samples"


def _small_sky() -> np.ndarray:
    """A 32×64 sky: a blue gradient over warm ground, a soft bright patch, and a sparse sun."""
    direction = texel_directions(32, 64)
    sky = np.where(
        direction[..., 1:2] > 0, np.array([0.3, 0.5, 1.0]) * (0.4 + direction[..., 1:2]), np.array([0.35, 0.25, 0.15])
    )
    sky = sky + 4.0 * np.exp(-np.sum((direction - np.array([0.6, 0.5, 0.62])) ** 2, axis=-1) / 0.02)[..., None]
    sky[9, 20] = (900.0, 700.0, 400.0)
    return sky.astype(np.float32)


@pytest.mark.parametrize("make_material", [asymmetric_material, isotropic_material], ids=["asymmetric", "isotropic"])
def test_gl_tiers_match_the_reference_under_an_environment(make_material):
    """Pixel and vertex tiers at 64 samples against the float64 quadrature (sparse sun, smooth sky,
    turned, scaled, seen in the background): above the 35 dB the default is chosen for."""
    material = make_material()
    scene = sphere_scene(
        40,
        subdivisions=3,
        lights=(Light(vector=(1.0, 1.0, 1.0), intensity=0.5),),
        environment=EnvironmentSpec(
            image=npy_uri(_small_sky()), intensity=0.8, rotation_deg=-50.0, background="environment"
        ),
    )
    reference = render(scene, material, RenderOptions(tier="reference"))
    for tier in ("pixel", "vertex"):
        assert (
            error_stats(render(scene, material, RenderOptions(tier=tier, env_samples=64)), reference)["psnr_db"] >= 35.0
        )


def test_a_stretched_lobe_under_the_studio_meets_35_db_at_64_samples():
    """The issue's N = 64 target on its hardest case: the studio's soft boxes in a GGX lobe
    stretched 0.15 × 0.4. The mip level spans the shorter side of each sample's footprint
    (env.glsl); the level of its area, which blurs the lobe across, measured 34.9 dB here."""
    material = Material(
        ndf_image=encode_png16(PRESETS["ggx"](32, 0.15, 0.4)),
        kd=(0.1, 0.1, 0.1),
        f0=(1.0, 0.57, 0.57),
        tangent_axis=(1.0, 0.0, 0.0),
    )
    scene = sphere_scene(
        32, subdivisions=4, lights=DARK, environment=EnvironmentSpec(builtin="studio", background="colour")
    )
    reference = render(scene, material, RenderOptions(tier="reference"))
    assert (
        error_stats(render(scene, material, RenderOptions(tier="pixel", env_samples=64)), reference)["psnr_db"] >= 35.0
    )
