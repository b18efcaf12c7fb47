"""The reference's view of an environment: lookups, power-preserving resampling, the sparse split."""

import numpy as np
import pytest

from ndfshade_core.environment.builtin import builtin_radiance
from ndfshade_core.environment.lighting import (
    Environment,
    area_resample,
    blurred_radiance,
    quadrature_set,
    sample_equirect,
    sparse_area_lights,
    supersampled,
)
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
    turned = np.array(
        [
            d[0] * np.cos(np.pi / 6) + d[2] * np.sin(np.pi / 6),
            d[1],
            -d[0] * np.sin(np.pi / 6) + d[2] * np.cos(np.pi / 6),
        ]
    )
    assert np.min(np.linalg.norm(split.sparse_directions - turned, axis=1)) < 1e-12


def test_a_constant_environment_has_nothing_sparse():
    split = quadrature_set(Environment(np.ones((8, 16, 3), np.float32)))
    assert len(split.sparse_radiance) == 0


def test_sparse_area_lights_hold_the_tents_power_and_reduce_to_the_split_at_one_subdivision():
    sunset = builtin_radiance("sunset")
    environment = Environment(sunset, intensity=2.0, rotation_deg=30.0)
    split = quadrature_set(environment)
    directions, radiance = sparse_area_lights(environment, split, 1)
    assert len(radiance) == len(split.sparse_radiance)
    for d, li in zip(directions, radiance):  # each is one of the split's lights: its texel's centre, E Ω
        k = np.argmin(np.linalg.norm(split.sparse_directions - d, axis=1))
        assert np.linalg.norm(split.sparse_directions[k] - d) < 1e-9
        np.testing.assert_allclose(li, split.sparse_radiance[k], rtol=1e-9)
    fine_directions, fine = sparse_area_lights(environment, split, 8)
    assert len(fine) > 8 * len(radiance)
    # ∫ tent dω against E Ω: equal but for the tent's curvature in θ (a 256-row map: 1e-5)
    np.testing.assert_allclose(fine.sum(axis=0), split.sparse_radiance.sum(axis=0), rtol=1e-4)
    assert np.max(np.linalg.norm(fine_directions - split.sparse_directions[0], axis=1)) < 3 * np.pi / 256


@pytest.mark.parametrize("shape", [(1, 1), (3, 5), (64, 128)])
def test_supersampling_evaluates_e_on_a_fine_enough_grid_and_leaves_a_fine_map(shape):
    image = RNG.uniform(0.5, 1.5, shape + (3,))
    fine = supersampled(image, 64, 128)
    assert fine.shape[0] >= 64 and fine.shape[1] >= 128
    height, width = fine.shape[:2]
    directions = texel_directions(height, width)
    np.testing.assert_allclose(fine, sample_equirect(image, directions), atol=1e-9)  # E itself, at the centres
    if shape == (64, 128):
        assert np.array_equal(fine, image)
