"""Masking derived from the painted NDF against the closed-form Smith G1 of Beckmann."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.analysis.fit import Fit, fitted_bitmap
from ndfshade_core.analysis.masking import (derived_g1, g1_table, g1_table_by_azimuth, smith_beckmann_g1,
                                            smith_beckmann_g1_anisotropic)
from ndfshade_core.shading import MASKING_ANGLES_DEG, MASKING_AZIMUTHS, ndf_masking
from ndfshade_core.ndf.normalize import normalize_ndf
from ndfshade_core.ndf.presets import beckmann
from .test_albedo import single_texel
from .test_ndf_normalize import rim_only

ANGLES = np.arange(0.0, 81.0, 5.0)


@pytest.mark.parametrize("alpha, size", [(0.2, 128), (0.3, 256), (0.5, 128)])
def test_derived_g1_of_beckmann_matches_smith_within_one_percent_to_80_degrees(alpha, size):
    ndf = normalize_ndf(beckmann(size, alpha), "luminance").data
    derived = derived_g1(ndf, ANGLES)
    np.testing.assert_allclose(derived, np.repeat(smith_beckmann_g1(ANGLES, alpha)[:, None], 3, axis=1), rtol=0.01)
    assert derived[-1, 0] < derived[0, 0] - 0.03   # the test would see masking vanish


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
    print(f"\nanisotropic Beckmann, θ ≤ 80°: table nodes {node_error:.1e}, between nodes {between_error:.1e}, "
          f"the table by θ only {theta_only:.1e} (max relative error against Smith)")
    assert node_error < 0.01 and between_error < 0.01
    assert theta_only > 0.05, "the closed form must tell the azimuths apart"


def test_the_table_by_azimuth_is_read_bilinearly_and_wraps_at_360_degrees():
    table = np.arange(91 * 4, dtype=np.float64).reshape(91, 4) ** 1.5   # 4 columns: 0°, 90°, 180°, 270°
    rows = tuple(map(tuple, table))
    cosine = np.cos(np.radians([10.0, 10.0, 10.5, 10.0, 10.0]))
    got = ndf_masking(rows, cosine, np.array([90.0, 315.0, 0.0, 359.999999, 45.0]))
    half = (table[10] + table[11]) / 2
    expected = [table[10, 1], (table[10, 3] + table[10, 0]) / 2, half[0], table[10, 0], (table[10, 0] + table[10, 1]) / 2]
    np.testing.assert_allclose(got[[0, 1, 2, 4]], np.array(expected)[[0, 1, 2, 4]], rtol=1e-12)
    assert abs(got[3] - table[10, 0]) < 1e-4 * abs(table[10, 3] - table[10, 0])
