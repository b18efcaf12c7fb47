"""The reference's view of an environment: lookups, power-preserving resampling, the sparse split."""

import numpy as np
import pytest

from ndfshade_core.environment.builtin import builtin_radiance
from ndfshade_core.environment.lighting import (Environment, area_resample, blurred_radiance, quadrature_set,
                                                sample_equirect)
from ndfshade_core.environment.mapping import texel_directions, texel_solid_angles

RNG = np.random.default_rng(7)


def power(image: np.ndarray) -> np.ndarray:
    return (image * texel_solid_angles(*image.shape[:2])[..., None]).sum(axis=(0, 1))


def test_lookup_at_texel_centres_returns_the_texels():
    image = RNG.random((8, 16, 3))
    np.testing.assert_allclose(sample_equirect(image, texel_directions(8, 16)), image, atol=1e-12)


def test_lookup_wraps_in_u_and_clamps_at_the_poles():
    image = np.zeros((4, 8, 3))
    image[:, 0] = 1.0
    image[:, 7] = 3.0
    seam = np.array([[0.0, 0.0, 1.0]])  # +Z is u = 0 = 1: halfway between the first and last columns
    assert sample_equirect(image, seam)[0, 0] == pytest.approx(2.0)
    top = np.array([[0.0, 1.0, 0.0]])
    assert 0.0 <= sample_equirect(image, top)[0, 0] <= 3.0


@pytest.mark.parametrize("shape", [(16, 32), (5, 14)])
def test_area_resampling_keeps_power(shape):
    image = RNG.random((40, 80, 3))
    np.testing.assert_allclose(power(area_resample(image, *shape)), power(image), rtol=1e-12)
    assert blurred_radiance(image).shape == (16, 32, 3)


def test_sparse_split_is_exact_and_finds_the_sun():
    sunset = builtin_radiance("sunset")
    split = quadrature_set(Environment(sunset, intensity=2.0, rotation_deg=30.0))
    sun = split.sparse_radiance.sum(axis=0)
    assert 0 < len(split.sparse_radiance) <= 64 and sun[0] > 10  # the 0.6° sun holds most of the light
    np.testing.assert_allclose(sun + 2.0 * power(split.smooth), 2.0 * power(sunset.astype(np.float64)), rtol=1e-9)
    np.testing.assert_allclose(split.diffuse_power.sum(axis=0), 2.0 * power(split.smooth), rtol=1e-9)
    brightest = np.unravel_index(np.argmax(sunset.sum(-1)), sunset.shape[:2])
    d = texel_directions(*sunset.shape[:2])[brightest]
    turned = np.array([d[0] * np.cos(np.pi / 6) + d[2] * np.sin(np.pi / 6), d[1],
                       -d[0] * np.sin(np.pi / 6) + d[2] * np.cos(np.pi / 6)])
    assert np.min(np.linalg.norm(split.sparse_directions - turned, axis=1)) < 1e-12


def test_a_constant_environment_has_nothing_sparse():
    split = quadrature_set(Environment(np.ones((8, 16, 3), np.float32)))
    assert len(split.sparse_radiance) == 0
