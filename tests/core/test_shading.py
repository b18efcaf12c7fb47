"""The model of seed eq. 2-5: hand-computed values, reciprocity, term combinations, extremes."""

import itertools
import math

import numpy as np
import pytest

from ndfshade_core.shading import (
    EPSILON,
    Terms,
    half_vector,
    radiance,
    s_factor,
    schlick_fresnel,
    specular_factor,
    vgroove_shadowing,
)

N = np.array([0.0, 0.0, 1.0])


def direction(theta_deg: float, phi_deg: float = 0.0) -> np.ndarray:
    t, p = math.radians(theta_deg), math.radians(phi_deg)
    return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])


def test_vgroove_keeps_the_factor_two():
    # l at 80°, v = n: h at 40°, so G = 2 (n·h)(n·l)/(h·v) = 2 cos 80°.
    l, v = direction(80), N
    h, _ = half_vector(l, v)
    g = vgroove_shadowing(h @ N, v @ N, l @ N, h @ v)
    assert g == pytest.approx(2 * math.cos(math.radians(80)), rel=1e-12)
    # unshadowed at normal incidence
    assert vgroove_shadowing(1.0, 1.0, 1.0, 1.0) == 1.0


def test_schlick_at_chosen_angles():
    f0 = np.array([0.0, 0.5, 1.0])
    np.testing.assert_allclose(schlick_fresnel(f0, 1.0), f0)
    np.testing.assert_allclose(schlick_fresnel(f0, 0.0), [1, 1, 1])
    c = math.cos(math.radians(40))
    np.testing.assert_allclose(schlick_fresnel(f0, c), f0 + (1 - f0) * (1 - c) ** 5, rtol=1e-14)


def test_s_factor_hand_computed():
    # Same geometry: S = Li G F / (π cos80° · 1) = Li · 2F/π.
    l, v = direction(80), N
    h, _ = half_vector(l, v)
    f0 = np.array([0.5, 0.5, 0.5])
    s = s_factor(l @ N, v @ N, h @ N, h @ v, np.array([3.0, 3.0, 3.0]), f0, Terms())
    expected = 3.0 * 2 * schlick_fresnel(f0, math.cos(math.radians(40))) / math.pi
    np.testing.assert_allclose(s, expected, rtol=1e-12)


def test_specular_term_is_reciprocal():
    rng = np.random.default_rng(5)
    for _ in range(200):
        l = direction(rng.uniform(0, 89), rng.uniform(0, 360))
        v = direction(rng.uniform(0, 89), rng.uniform(0, 360))
        f0 = rng.random(3)
        for terms in (Terms(), Terms(shadowing=False), Terms(fresnel=False)):
            one = np.ones(3)
            # BRDF = specular_factor / (Li n·l) · p(h) / ... — symmetric in l and v
            forward = specular_factor(N, l, v, one, f0, terms) / (l @ N)
            backward = specular_factor(N, v, l, one, f0, terms) / (v @ N)
            np.testing.assert_allclose(forward, backward, rtol=1e-10)


def chroma(rgb: np.ndarray) -> float:
    """Green/red ratio of a highlight colour (1 = white for f0 = (1, .57, .57))."""
    return float(rgb[1] / rgb[0])


F0_FIG3 = np.array([1.0, 0.57, 0.57])


def test_fresnel_and_shadowing_tint_at_normal_incidence_whiten_at_grazing():
    terms = Terms(shadowing=True, fresnel=True)
    normal = specular_factor(N, N, N, np.ones(3), F0_FIG3, terms)
    grazing = specular_factor(N, direction(84, 0), direction(84, 180), np.ones(3), F0_FIG3, terms)
    assert chroma(normal) == pytest.approx(0.57, rel=1e-9)
    assert chroma(grazing) > 0.75


def test_shadowing_only_stays_white():
    terms = Terms(shadowing=True, fresnel=False)
    for l, v in ((N, N), (direction(84, 0), direction(84, 160))):
        assert chroma(specular_factor(N, l, v, np.ones(3), F0_FIG3, terms)) == pytest.approx(1.0)


def test_fresnel_only_with_clamped_s_saturates_to_white_for_a_bright_light():
    terms = Terms(shadowing=False, fresnel=True, clamp_s=True)
    bright = np.full(3, 20.0)
    factor = specular_factor(N, N, N, bright, F0_FIG3, terms)
    np.testing.assert_allclose(factor, [1, 1, 1])  # S saturates at (1,1,1), n·l = 1
    unclamped = specular_factor(N, N, N, bright, F0_FIG3, Terms(shadowing=False, fresnel=True))
    assert chroma(unclamped) == pytest.approx(0.57)


def test_dropping_s_leaves_li_times_cosine():
    l = direction(60)
    factor = specular_factor(N, l, direction(30, 180), np.array([2.0, 1.0, 0.5]), F0_FIG3, Terms(drop_s=True))
    np.testing.assert_allclose(factor, np.array([2.0, 1.0, 0.5]) * 0.5, rtol=1e-12)


COSINES = [1.0, 1e-9, 0.0, -0.1]


def with_cosine(c: float, phi: float) -> np.ndarray:
    s = math.sqrt(max(0.0, 1 - c * c))
    return np.array([s * math.cos(math.radians(phi)), s * math.sin(math.radians(phi)), c])


@pytest.mark.parametrize("terms", [Terms(g, f, d, c) for g, f, d, c in itertools.product([0, 1], repeat=4)])
def test_extremes_are_finite_and_non_negative(terms):
    rows = []
    for nl, nv, phi, li, f0 in itertools.product(COSINES, COSINES, [0.0, 90.0, 180.0], [0.0, 1e6], [0.0, 1.0]):
        rows.append((with_cosine(nl, 0.0), with_cosine(nv, phi), li, f0))
    l = np.array([r[0] for r in rows])
    v = np.array([r[1] for r in rows])
    li = np.array([[r[2]] * 3 for r in rows])
    f0 = np.array([[r[3]] * 3 for r in rows])
    n = np.broadcast_to(N, l.shape)
    factor = specular_factor(n, l, v, li, f0, terms)
    assert np.all(np.isfinite(factor)) and np.all(factor >= 0)
    # no light from below the horizon, nothing seen from below it
    below = (l @ N <= 0) | (v @ N <= 0)
    assert np.all(factor[below] == 0)
    # bounded by the documented floor: S ≤ Li / (π ε²)
    assert np.all(factor <= 1e6 / (math.pi * EPSILON**2) + 1e-6)


def test_h_dot_v_to_zero_and_l_equals_minus_v():
    c = 1e-9
    l = np.array([math.sqrt(1 - c * c), 0.0, c])
    v = np.array([-math.sqrt(1 - c * c), 0.0, c])
    factor = specular_factor(N, l, v, np.full(3, 1e6), np.zeros(3), Terms())
    assert np.all(np.isfinite(factor)) and np.all(factor >= 0)
    exactly_opposite = specular_factor(
        N, np.array([1.0, 0, 0]), np.array([-1.0, 0, 0]), np.ones(3), np.zeros(3), Terms()
    )
    np.testing.assert_array_equal(exactly_opposite, 0.0)
    h, defined = half_vector(np.array([0.0, 0.6, 0.8]), np.array([0.0, -0.6, -0.8]))
    assert not defined and np.all(np.isfinite(h))


def test_radiance_with_delta_ndf_and_huge_light_is_finite():
    rng = np.random.default_rng(6)
    n = np.tile(N, (500, 1))
    v = rng.normal(size=(500, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    l = np.tile(direction(89.9999), (500, 1))
    t = np.tile([1.0, 0, 0], (500, 1))
    b = np.tile([0.0, 1, 0], (500, 1))

    def delta(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.where((np.abs(x) < 1e-2) & (np.abs(y) < 1e-2), 65536.0 * 1e3, 0.0)[..., None] * np.ones(3)

    for terms in (Terms(), Terms(shadowing=False), Terms(shadowing=False, fresnel=False)):
        out = radiance(
            n, t, b, v, [(l, np.full(3, 1e6))], np.zeros(3), np.full(3, 0.5), np.ones(3), np.ones(3), delta, terms
        )
        assert np.all(np.isfinite(out)) and np.all(out >= 0)


def test_radiance_sums_lights_and_adds_ambient_once():
    n = np.tile(N, (1, 1))
    t, b = np.array([[1.0, 0, 0]]), np.array([[0.0, 1, 0]])
    v = np.array([N])
    l1, l2 = np.array([direction(30)]), np.array([direction(50, 90)])

    def flat(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.full(np.shape(x) + (3,), 0.3)

    args = (np.full(3, 0.05), np.full(3, 0.4), np.full(3, 0.7), np.full(3, 0.9), flat, Terms())
    one = radiance(n, t, b, v, [(l1, np.ones(3))], *args)
    two = radiance(n, t, b, v, [(l2, np.ones(3))], *args)
    both = radiance(n, t, b, v, [(l1, np.ones(3)), (l2, np.ones(3))], *args)
    np.testing.assert_allclose(both, one + two - 0.05, rtol=1e-12)
    # ka once, however many lights: without ambient the two lights' sum is 0.05 lower
    unlit = radiance(n, t, b, v, [(l1, np.ones(3)), (l2, np.ones(3))], np.zeros(3), *args[1:])
    np.testing.assert_allclose(both - unlit, 0.05, rtol=1e-12)
    dark = radiance(n, t, b, v, [(l1, np.zeros(3)), (l2, np.zeros(3))], *args)
    np.testing.assert_allclose(dark, 0.05, rtol=1e-12)
