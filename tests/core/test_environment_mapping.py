"""The equirectangular mapping of docs/environment.md "Environment lighting", checked against the issue's
formulas written out independently here, and the builtins' determinism."""

import math

import numpy as np
import pytest

from ndfshade_core.environment.builtin import builtin_radiance
from ndfshade_core.environment.mapping import direction_to_uv, rotate_about_y, texel_directions, texel_solid_angles
from ndfshade_core.environment.spec import BUILTIN_NAMES


def test_texel_centres_map_back_to_their_uv():
    h, w = 6, 10
    u, v = direction_to_uv(texel_directions(h, w))
    assert np.allclose(u, (np.arange(w) + 0.5)[None, :] / w, atol=1e-12)
    assert np.allclose(v, (np.arange(h) + 0.5)[:, None] / h, atol=1e-12)


def test_landmarks_of_the_mapping():
    # u = 0.5 + atan2(x, -z)/(2π), v = acos(y)/π, by hand for the axes.
    cases = {
        (0, 1, 0): (None, 0.0),
        (0, -1, 0): (None, 1.0),
        (0, 0, -1): (0.5, 0.5),
        (1, 0, 0): (0.75, 0.5),
        (-1, 0, 0): (0.25, 0.5),
    }
    for d, (u_expected, v_expected) in cases.items():
        u, v = direction_to_uv(np.array(d, dtype=float))
        assert v == pytest.approx(v_expected, abs=1e-12)
        if u_expected is not None:
            assert u == pytest.approx(u_expected, abs=1e-12)
    directions = texel_directions(4, 8)
    assert directions[0, 0, 1] > 0.9 * math.cos(math.pi / 8) and directions[-1, 0, 1] < 0  # row 0 is +Y
    assert np.allclose(np.linalg.norm(directions, axis=-1), 1.0)


def test_solid_angles_are_exact_per_row_and_sum_to_4pi():
    h, w = 16, 32
    omega = texel_solid_angles(h, w)
    assert omega.sum() == pytest.approx(4 * math.pi, rel=1e-12)
    i = 3  # the band between polar angles π·3/16 and π·4/16 split into w columns
    assert omega[i, 5] == pytest.approx(2 * math.pi / w * (math.cos(math.pi * i / h) - math.cos(math.pi * (i + 1) / h)))
    assert np.allclose(omega, omega[:, :1])


def test_rotation_is_right_handed_about_y():
    assert np.allclose(rotate_about_y(np.array([0.0, 0.0, 1.0]), 90), [1, 0, 0], atol=1e-12)
    assert np.allclose(rotate_about_y(np.array([1.0, 0.0, 0.0]), 90), [0, 0, -1], atol=1e-12)
    d = np.array([0.3, -0.4, 0.5])
    assert np.allclose(rotate_about_y(rotate_about_y(d, 37), -37), d)
    # Seen from above (+Y down onto x right, z towards the viewer's bottom) +Z → +X is counter-clockwise:
    # in screen coordinates (x, −z) the angle grows.
    a0 = math.atan2(-1.0, 0.0)
    r = rotate_about_y(np.array([0.0, 0.0, 1.0]), 30)
    assert math.atan2(-r[2], r[0]) > a0


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_builtins_are_deterministic_finite_and_positive(name):
    image = builtin_radiance(name)
    assert image.shape == (256, 512, 3) and image.dtype == np.float32
    assert np.all(np.isfinite(image)) and image.min() > 0
    from ndfshade_core.environment.builtin import _generate

    _generate.cache_clear()
    assert np.array_equal(builtin_radiance(name), image)


def test_sunset_has_a_small_bright_sun():
    image = builtin_radiance("sunset").astype(np.float64)
    omega = texel_solid_angles(*image.shape[:2])
    bright = image.max(axis=-1) > 1000
    assert 0 < omega[bright].sum() < 1e-3  # a few texels (the sun is 0.6° in radius, 3.4e-4 sr)
    assert (image * omega[..., None])[bright].sum() > (image * omega[..., None])[~bright].sum()
