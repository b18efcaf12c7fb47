"""Masking derived from the painted NDF against the closed-form Smith G1 of Beckmann."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.analysis.masking import derived_g1, smith_beckmann_g1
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
