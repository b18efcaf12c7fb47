"""The float32 bound of render/radiance_bound.py: inputs each in range but together beyond float32
are refused naming the field, and everything up to the bound renders finite in every tier."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.errors import InputError
from ndfshade_core.material import Material
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.radiance_bound import MAX_RADIANCE_PRODUCT
from ndfshade_core.scene import Camera, Light

from .scenes import sphere_scene
from .test_environment_gl import npy_uri
from .test_extremes import npy_bytes

pytestmark = pytest.mark.gl

TIERS = [
    RenderOptions(tier="ndf", env_samples=16),
    RenderOptions(tier="vertex", env_samples=16),
    RenderOptions(tier="pixel", env_samples=16),
    RenderOptions(tier="reference"),
]
GRAZING = Camera(eye=(0.0, 0.0, 1.6), yfov_deg=100.0)  # close and wide: views skim the silhouette


def raw_material(peak: float, ks: float) -> Material:
    """A raw float NDF used as is (normalize: none): a broad lobe at peak/2 with one texel at `peak`,
    so samples near the disk's rim carry mass too."""
    x, y = np.meshgrid(np.linspace(-1, 1, 32), np.linspace(1, -1, 32))
    ndf = (0.5 * peak * np.exp(-(x * x + y * y) / 0.5))[..., None].repeat(3, axis=2).astype(np.float32)
    ndf[15, 16] = peak
    return Material(
        ndf_image=npy_bytes(ndf), ndf_normalize="none", ks=(ks,) * 3, kd=(0.5, 0.5, 0.5), ka=(0.01, 0.01, 0.01)
    )


def uniform_environment(value: float, intensity: float = 1.0) -> EnvironmentSpec:
    radiance = np.full((8, 16, 3), value, dtype=np.float32)
    radiance[2, 5] = 40.0 * value  # a sparse texel too, shaded as a light
    return EnvironmentSpec(image=npy_uri(radiance), intensity=intensity, background="colour")


def test_the_reviews_environment_is_refused_naming_the_environment():
    # E = 1e18 (the loader's limit), intensity 1e6 (the spec's), a raw NDF of peak 1e17: each allowed
    scene = sphere_scene(32, lights=(), environment=uniform_environment(1e18 / 40.0, intensity=1e6))
    with pytest.raises(InputError) as error:
        render(scene, raw_material(1e17, 1.0), RenderOptions(tier="pixel", env_samples=16))
    assert error.value.field == "environment.intensity" and "float32" in error.value.message


def test_a_bright_coloured_light_is_refused_naming_the_light():
    # colour 1e6 × intensity 1e6 = Li 1e12, each within its range; with ks 1e6 and peak 1e18 the GL
    # tiers' specular term reaches 3e39 where n·v is near ε and h meets the peak texel
    scene = sphere_scene(
        32, lights=(Light(vector=(0.0, 0.0, 1.0)), Light(vector=(1.0, 0.0, 1e-4), color=(1e6, 1.0, 1.0), intensity=1e6))
    )
    with pytest.raises(InputError) as error:
        render(scene, raw_material(1e18, 1e6), RenderOptions(tier="pixel"))
    assert error.value.field == "lights[1].intensity"


def test_a_dark_scene_has_no_product_to_bound():
    scene = sphere_scene(16, lights=(Light(intensity=0.0),))
    image = render(scene, raw_material(1e18, 1e6), RenderOptions(tier="pixel"))
    assert np.all(np.isfinite(image))


@pytest.mark.parametrize("options", TIERS, ids=lambda o: o.tier)
def test_lights_at_the_bound_stay_finite(options):
    ks, peak = 1e6, 1e18
    li = MAX_RADIANCE_PRODUCT / (ks * peak) / 2.0  # two lights, together at the bound
    lights = (Light(vector=(1.0, 0.0, 1e-4), intensity=li), Light(vector=(0.0, 0.0, 1.0), intensity=li))
    image = render(sphere_scene(48, lights=lights, camera=GRAZING), raw_material(peak, ks), options)
    assert np.all(np.isfinite(image)) and np.all(image >= 0.0)
    assert image[..., :3].max() > 1e25  # the huge product is seen, not flushed


@pytest.mark.parametrize("options", TIERS, ids=lambda o: o.tier)
def test_an_environment_at_the_bound_stays_finite(options):
    peak = 1e18
    brightest = MAX_RADIANCE_PRODUCT / (4.0 * np.pi * peak)  # ks ≤ 1 counts as 1
    scene = sphere_scene(48, lights=(), camera=GRAZING, environment=uniform_environment(brightest / 40.0))
    image = render(scene, raw_material(peak, 0.5), options)
    assert np.all(np.isfinite(image)) and np.all(image >= 0.0)
    assert image[..., :3].max() > 1e25
