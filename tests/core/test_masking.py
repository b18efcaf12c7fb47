"""Masking derived from the painted NDF against the closed-form Smith G1 of Beckmann, and for an
off-centre NDF against a brute-force quadrature of Smith's 1/(1 + Λ)."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.analysis.fit import Fit, fitted_bitmap
from ndfshade_core.ndf.masking import (
    derived_g1,
    g1_table,
    g1_table_by_azimuth,
    smith_beckmann_g1,
    smith_beckmann_g1_anisotropic,
)
from ndfshade_core.ndf.normalize import normalize_ndf
from ndfshade_core.ndf.presets import beckmann
from ndfshade_core.ndf.projection import pixel_centres
from ndfshade_core.ndf.sampling import sample_bilinear
from ndfshade_core.shading import MASKING_ANGLES_DEG, MASKING_AZIMUTHS, ndf_masking

from .test_albedo import single_texel
from .test_ndf_normalize import rim_only

ANGLES = np.arange(0.0, 81.0, 5.0)


@pytest.mark.parametrize("alpha, size", [(0.2, 128), (0.3, 256), (0.5, 128)])
def test_derived_g1_of_beckmann_matches_smith_within_one_percent_to_80_degrees(alpha, size):
    ndf = normalize_ndf(beckmann(size, alpha), "luminance").data
    derived = derived_g1(ndf, ANGLES)
    np.testing.assert_allclose(derived, np.repeat(smith_beckmann_g1(ANGLES, alpha)[:, None], 3, axis=1), rtol=0.01)
    assert derived[-1, 0] < derived[0, 0] - 0.03  # the test would see masking vanish


@pytest.mark.parametrize("make", [lambda: single_texel(256), lambda: rim_only(64)], ids=["single-texel", "rim-only"])
def test_derived_g1_is_finite_and_positive_at_extremes(make):
    g = derived_g1(normalize_ndf(make(), "luminance").data, [0.0, 45.0, 89.0, 89.99, 90.0])
    assert np.all(np.isfinite(g)) and np.all(g[:-1] > 0) and np.all(g[-1] < 1e-12)


def test_the_table_by_azimuth_of_a_rotated_anisotropic_beckmann_ndf_is_smiths_closed_form():
    """αx 0.4, αy 0.15, axes turned 30° from t, painted into a 128² bitmap: at the table's nodes and
    between them (bilinear in θ and φ), G1 within 1 % of the anisotropic Smith G1 up to 80°."""
    ax, ay, rotation = 0.4, 0.15, 30.0
    ndf = normalize_ndf(fitted_bitmap(Fit("beckmann", ax, ay, rotation, 0.0), 128, 128), "luminance").data
    table = g1_table_by_azimuth(ndf)
    assert table.shape == (91, MASKING_AZIMUTHS)
    azimuths = 360.0 * np.arange(MASKING_AZIMUTHS) / MASKING_AZIMUTHS
    nodes = smith_beckmann_g1_anisotropic(MASKING_ANGLES_DEG[:81, None], azimuths[None], ax, ay, rotation)
    node_error = np.max(np.abs(table[:81] / nodes - 1))
    theta, phi = np.meshgrid(np.linspace(0.0, 80.0, 33), [5.0, 30.0, 75.0, 123.0, 200.0, 300.0, 355.0])
    between = ndf_masking(tuple(map(tuple, table)), np.cos(np.radians(theta)), phi)
    between_error = np.max(np.abs(between / smith_beckmann_g1_anisotropic(theta, phi, ax, ay, rotation) - 1))
    theta_only = np.max(np.abs(g1_table(ndf)[:81, None] / nodes - 1))
    print(
        f"\nanisotropic Beckmann, θ ≤ 80°: table nodes {node_error:.1e}, between nodes {between_error:.1e}, "
        f"the table by θ only {theta_only:.1e} (max relative error against Smith)"
    )
    assert node_error < 0.01 and between_error < 0.01
    assert theta_only > 0.05, "the closed form must tell the azimuths apart"


def test_the_table_by_azimuth_is_read_bilinearly_and_wraps_at_360_degrees():
    table = (np.arange(91 * 4, dtype=np.float64).reshape(91, 4) / (91 * 4)) ** 1.5  # 4 columns: 0°, 90°, 180°, 270°
    rows = tuple(map(tuple, table))
    cosine = np.cos(np.radians([10.0, 10.0, 10.5, 10.0, 10.0]))
    got = ndf_masking(rows, cosine, np.array([90.0, 315.0, 0.0, 359.999999, 45.0]))
    half = (table[10] + table[11]) / 2
    expected = [
        table[10, 1],
        (table[10, 3] + table[10, 0]) / 2,
        half[0],
        table[10, 0],
        (table[10, 0] + table[10, 1]) / 2,
    ]
    np.testing.assert_allclose(got[[0, 1, 2, 4]], np.array(expected)[[0, 1, 2, 4]], rtol=1e-12)
    assert abs(got[3] - table[10, 0]) < 1e-4 * abs(table[10, 3] - table[10, 0])


def test_a_table_is_read_clamped_to_zero_and_one():
    """A G1 table from elsewhere (an old server's, with values above 1) keeps G ≤ 1: each value is
    clamped as read, before interpolation (model.glsl and brdf.js read it the same way)."""
    by_theta = tuple(np.where(np.arange(91) % 2 == 0, 3.0, -1.0))  # 3, -1, 3, … read as 1, 0, 1, …
    cosine = np.cos(np.radians([10.0, 10.25, 11.0]))
    np.testing.assert_allclose(ndf_masking(by_theta, cosine), [1.0, 0.75, 0.0], atol=1e-12)
    by_azimuth = tuple(tuple(row) for row in np.full((91, 4), 6e21))
    np.testing.assert_array_equal(ndf_masking(by_azimuth, cosine, np.array([0.0, 100.0, 300.0])), 1.0)


def off_centre_lobe(size: int = 128, tilt_deg: float = 30.0, sigma: float = 0.05) -> np.ndarray:
    """A Gaussian lobe on the NDF disk around the h tilted `tilt_deg` from n towards t (x = sin tilt):
    an NDF whose mean microfacet normal is not n (the review's of issue 28)."""
    x, y = pixel_centres(size, size)
    lobe = np.exp(-((x - np.sin(np.radians(tilt_deg))) ** 2 + y**2) / (2.0 * sigma**2))
    return np.repeat(lobe[..., None], 3, axis=2)


def brute_force_g1(ndf: np.ndarray, theta_deg: np.ndarray, phi_deg: np.ndarray, steps: int = 400) -> np.ndarray:
    """Smith's G1 = 1/(1 + Λ), Λ = ∫ max(0, −k·h) p dω / ((k·n) ∫ (n·h) p dω), of channel 0 at the
    directions (θ, φ) (degrees, broadcast), by the midpoint rule over the hemisphere in spherical
    coordinates of h (dω = sin θh dθh dφh): neither the disk grid nor the bins of `ndf.masking`."""
    step = (np.pi / 2) / steps
    th, ph = np.meshgrid((np.arange(steps) + 0.5) * step, (np.arange(4 * steps) + 0.5) * step, indexing="ij")
    h = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], axis=-1).reshape(-1, 3)
    p = sample_bilinear(ndf, h[:, 0], h[:, 1])[:, 0] * (np.sin(th) * step * step).ravel()
    keep = p > 1e-12 * p.max()  # the lobe's tail below that changes nothing here
    h, p = h[keep], p[keep]
    theta, phi = np.broadcast_arrays(np.radians(theta_deg), np.radians(phi_deg))
    k = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], axis=-1).reshape(-1, 3)
    away = np.maximum(-(h @ k.T), 0.0).T @ p
    return (1.0 / (1.0 + away / (k[:, 2] * (p @ h[:, 2])))).reshape(theta.shape)


def test_g1_of_an_off_centre_ndf_is_at_most_one_and_smiths_by_brute_force():
    """The review's lobe 30° towards t (σ 0.05, 128²): the old form (k·n)/∫ max(0, k·h) p dω put 1 520
    of 3 276 table entries above 1 (G1(30°, φ 180°) = 1.51, 3.27 at 50°, 6.0e21 at 89°); Smith's G1 there
    is 1 to 1e-9 at 30° (the lobe's facets face k up to θ = 60°), 0.9999 at 50°, 0.030 at 89°."""
    ndf = normalize_ndf(off_centre_lobe(), "luminance").data
    table = g1_table_by_azimuth(ndf)
    assert np.all(table >= 0.0) and np.all(table <= 1.0)
    columns = np.array([0, 9, 18, 21, 27])  # φ = 0°, 90°, 180°, 210°, 270°
    theta = MASKING_ANGLES_DEG[:90]
    expected = brute_force_g1(ndf, theta[:, None], 10.0 * columns[None])
    errors = np.max(np.abs(table[:90, columns] - expected), axis=0)
    print(
        "\noff-centre lobe, table vs brute-force Smith G1, max |error| by φ: "
        + ", ".join(f"{10 * c}° {e:.1e}" for c, e in zip(columns, errors))
    )
    assert np.max(errors) < 2e-3
    away = expected[:, 2]  # φ = 180°: k on the far side of n from the lobe
    assert abs(away[30] - 1.0) < 1e-9 and away[50] > 0.999 and away[89] < 0.05, "no facet faces away from k below 60°"
    assert np.max(np.abs(derived_g1(ndf, theta, 180.0) - away[:, None])) < 2e-3


def test_g1_is_a_property_of_the_ndfs_shape_not_its_scale():
    """Λ is divided by the NDF's projected mass ∫ (n·h) p dω: an unnormalized NDF (`"normalize": "none"`)
    masks as its normalized self."""
    raw = off_centre_lobe(96)
    theta = np.array([0.0, 40.0, 70.0, 85.0, 89.0])
    normalized = normalize_ndf(raw, "luminance").data
    np.testing.assert_allclose(derived_g1(7.0 * raw, theta, 180.0), derived_g1(normalized, theta, 180.0), rtol=1e-12)
    np.testing.assert_allclose(g1_table_by_azimuth(0.01 * raw), g1_table_by_azimuth(normalized), rtol=1e-9, atol=1e-15)
