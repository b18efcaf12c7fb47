"""NDF projection, pixel-centre convention, normalization modes and analytic presets."""

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.ndf import disk_mask, normalize_ndf, pixel_centres, presets, sample_bilinear
from ndfshade_core.ndf.normalize import LUMINANCE_WEIGHTS, MAX_PEAK
from ndfshade_core.ndf.projection import half_vector_from_xy, texture_coords
from ndfshade_core.ndf.weights import disk_weights

from .oracle import bilinear

SHAPES = [(7, 7), (8, 8), (5, 9), (64, 33), (1, 1), (2, 2)]


def disk_integral(data: np.ndarray) -> np.ndarray:
    """Per channel, Σ w·p: the exact disk integral of the bilinear interpolant (weights.py)."""
    h, w = data.shape[:2]
    return np.einsum("ij,ijc->c", disk_weights(h, w), data * disk_mask(h, w)[..., None])


def hemisphere_integral(data: np.ndarray, steps: int = 1536) -> float:
    """∫ p(h) (n·h) dω of the luminance of the *sampled* NDF over the hemisphere.

    Independent of weights.py and of the projection's dω = dx dy / (n·h): a midpoint rule in
    (θ, φ) with dω = sin θ dθ dφ, p read through the oracle's own bilinear filter (clamp to
    edge) with the texels outside the disk zeroed, as the renderers see them.
    """
    h, w = data.shape[:2]
    texels = (data * disk_mask(h, w)[..., None]) @ LUMINANCE_WEIGHTS
    theta = (np.arange(steps) + 0.5) * (np.pi / 2) / steps
    phi = (np.arange(4 * steps) + 0.5) * (2 * np.pi) / (4 * steps)
    total = 0.0
    for row in np.array_split(np.arange(steps), 8):
        t, p = np.meshgrid(theta[row], phi, indexing="ij")
        x, y = (np.sin(t) * np.cos(p)).ravel(), (np.sin(t) * np.sin(p)).ravel()
        value = bilinear(texels[..., None], x, y)[:, 0]
        total += float((value * (np.cos(t) * np.sin(t)).ravel()).sum())
    return total * (np.pi / 2 / steps) * (2 * np.pi / (4 * steps))


def rim_only(size: int) -> np.ndarray:
    """Only the outermost ring of disk texels painted: all its mass sits where the
    interpolant blends with the zeroed outside."""
    x, y = pixel_centres(size, size)
    r = np.sqrt(x * x + y * y)
    return np.repeat(((r <= 1.0) & (r > 1.0 - 2.0 / size)).astype(float)[..., None], 3, axis=2)


@pytest.mark.parametrize("size", [32, 128, 256])
@pytest.mark.parametrize(
    "make", [presets.velvet, rim_only, lambda size: presets.beckmann(size, 0.3)], ids=["velvet", "rim-only", "beckmann"]
)
def test_the_sampled_ndf_integrates_to_one_over_the_hemisphere(make, size):
    result = normalize_ndf(make(size), "luminance")
    assert hemisphere_integral(result.data) == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("shape", SHAPES)
def test_luminance_mode_integrates_to_one(shape):
    raw = np.random.default_rng(1).random(shape + (3,)) * np.array([1.0, 0.5, 0.2])
    result = normalize_ndf(raw, "luminance")
    luminance = disk_integral(result.data) @ np.array([0.2126, 0.7152, 0.0722])
    assert luminance == pytest.approx(1.0, abs=1e-9)
    # one scale for all channels keeps the tint
    assert result.scale[0] == result.scale[1] == result.scale[2]
    inside = disk_mask(*shape)
    np.testing.assert_allclose(result.data[inside], raw[inside] * result.scale[0], rtol=1e-12)


@pytest.mark.parametrize("shape", SHAPES)
def test_per_channel_mode_integrates_each_channel_to_one(shape):
    raw = np.random.default_rng(2).random(shape + (3,)) + 0.1
    np.testing.assert_allclose(disk_integral(normalize_ndf(raw, "per-channel").data), 1.0, atol=1e-9)


@pytest.mark.parametrize("shape", SHAPES)
def test_none_mode_keeps_raw_values_and_reports_integral(shape):
    raw = np.random.default_rng(3).random(shape + (3,))
    result = normalize_ndf(raw, "none")
    inside = disk_mask(*shape)
    np.testing.assert_array_equal(result.data[inside], raw[inside])
    expected = disk_integral(raw * inside[..., None]) @ np.array([0.2126, 0.7152, 0.0722])
    assert result.integral[0] == pytest.approx(expected, rel=1e-12)
    assert result.scale == (1.0, 1.0, 1.0)


def test_texels_outside_the_disk_are_zero():
    result = normalize_ndf(np.ones((16, 16, 3)))
    assert np.all(result.data[~disk_mask(16, 16)] == 0)
    assert np.all(result.data[disk_mask(16, 16)] > 0)


def test_pixel_centre_convention_on_2x2():
    x, y = pixel_centres(2, 2)
    np.testing.assert_array_equal(x, [[-0.5, 0.5], [-0.5, 0.5]])
    np.testing.assert_array_equal(y, [[0.5, 0.5], [-0.5, -0.5]])  # row 0 is the top
    image = np.arange(12, dtype=float).reshape(2, 2, 3)
    for i in range(2):
        for j in range(2):
            np.testing.assert_allclose(sample_bilinear(image, x[i, j], y[i, j]), image[i, j])
    # halfway between the two top texels is their mean
    np.testing.assert_allclose(sample_bilinear(image, 0.0, 0.5), (image[0, 0] + image[0, 1]) / 2)


def test_projection_round_trip():
    rng = np.random.default_rng(4)
    h = rng.normal(size=(1000, 3))
    h[:, 2] = np.abs(h[:, 2])
    h /= np.linalg.norm(h, axis=1, keepdims=True)
    u, v = (h[:, 0] + 1) / 2, (h[:, 1] + 1) / 2  # seed Fig. 1
    back = half_vector_from_xy(2 * u - 1, 2 * v - 1)
    np.testing.assert_allclose(back, h, atol=1e-12)
    s, t = texture_coords(h[:, 0], h[:, 1])
    np.testing.assert_allclose(s, u)
    np.testing.assert_allclose(t, 1 - v)  # the image's first row (top, y=+1) is uploaded at t = 0


@pytest.mark.parametrize(
    "make",
    [
        lambda: presets.beckmann(256, 0.3),
        lambda: presets.beckmann(256, 0.15),
        lambda: presets.beckmann(256, 0.2, 0.45),
        lambda: presets.ggx(256, 0.2),
        lambda: presets.ggx(256, 0.15, 0.3),
        lambda: presets.cosine_power(256, 40),
    ],
)
def test_analytic_presets_integrate_to_one_before_normalization(make):
    data = make()
    assert disk_integral(data)[0] == pytest.approx(1.0, abs=1e-3)


def test_beckmann_peak_matches_formula():
    assert presets.beckmann(255, 0.1)[127, 127, 0] == pytest.approx(1 / (np.pi * 0.01), rel=1e-9)


@pytest.mark.parametrize("name", ["velvet", "star", "silk", "brushed_metal"])
def test_seed_material_generators_normalize(name):
    data = presets.PRESETS[name](128)
    assert np.all(np.isfinite(data)) and np.all(data >= 0)
    assert disk_integral(normalize_ndf(data).data) @ np.array([0.2126, 0.7152, 0.0722]) == pytest.approx(1, abs=1e-9)


def test_star_has_a_green_halo():
    data = presets.star(128)
    halo = data[64, 64 + 40]  # off the star's core, inside the halo
    assert halo[1] > 3 * halo[0] and halo[1] > 3 * halo[2]


def test_single_texel_normalizes_above_half_float_max():
    raw = np.zeros((512, 512, 3))
    raw[256, 256] = 1.0
    result = normalize_ndf(raw)
    assert result.peak == pytest.approx(65536.0, rel=1e-12)
    assert result.peak > 65504


def test_outermost_ring_only_is_valid():
    result = normalize_ndf(rim_only(64))
    assert disk_integral(result.data)[0] == pytest.approx(1.0, abs=1e-9)


def test_a_huge_none_mode_peak_is_refused_before_gl_overflows_float32():
    raw = np.zeros((8, 8, 3))
    raw[4, 4] = 1e300
    with pytest.raises(InputError) as error:
        normalize_ndf(raw, "none")
    assert error.value.field == "ndf.image" and "above 1e+18" in str(error.value)
    raw[4, 4] = MAX_PEAK
    assert normalize_ndf(raw, "none").peak == MAX_PEAK
    assert normalize_ndf(raw * 1e10, "luminance").peak < 1e3  # normalizing modes scale it down


@pytest.mark.parametrize(
    "raw,message",
    [
        (np.zeros((8, 8, 3)), "integral over the unit disk is 0"),
        ((~disk_mask(8, 8)).astype(float), "integral over the unit disk is 0"),  # painted outside only
        (np.full((8, 8, 3), np.nan), "NaN or Inf"),
        (np.full((8, 8, 3), np.inf), "NaN or Inf"),
        (-np.ones((8, 8, 3)), "negative"),
    ],
)
def test_bad_ndfs_give_one_clear_line(raw, message):
    with pytest.raises(InputError) as error:
        normalize_ndf(raw)
    assert message in str(error.value) and "\n" not in str(error.value)
    assert error.value.field == "ndf.image"


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_texels_outside_the_disk_are_caught_too(bad):
    raw = np.ones((8, 8, 3))
    raw[0, 0, 2] = bad  # a corner texel, outside the disk
    with pytest.raises(InputError, match="NaN or Inf"):
        normalize_ndf(raw)


def test_per_channel_with_an_empty_channel_is_an_error():
    raw = np.zeros((8, 8, 3))
    raw[..., 0] = 1
    with pytest.raises(InputError, match="channel G, B"):
        normalize_ndf(raw, "per-channel")


def test_unknown_mode():
    with pytest.raises(InputError) as error:
        normalize_ndf(np.ones((4, 4)), "log")
    assert error.value.field == "ndf.normalize"
