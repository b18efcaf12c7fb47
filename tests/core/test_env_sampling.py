"""The NDF importance sampler draws (x, y) with density lum(p(x, y)) / M, p the bilinear
interpolant the renderers read (`ndf.sample_bilinear`, evaluated independently here)."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.environment.sampling import build_tables, draw_samples, hammersley, sample_linear
from ndfshade_core.ndf import LUMINANCE_WEIGHTS, normalize_ndf, sample_bilinear
from ndfshade_core.ndf.presets import PRESETS
from ndfshade_core.ndf.projection import pixel_centres


def _skewed(size: int = 48) -> np.ndarray:
    x, y = pixel_centres(size, size)
    return normalize_ndf(PRESETS["ggx"](size, 0.35, 0.12) * (1.0 + 0.5 * x + 0.35 * y)[..., None]).data


def test_density_is_the_bilinear_interpolant_over_its_integral() -> None:
    data = _skewed()
    tables = build_tables(data)
    samples = draw_samples(tables, 512)
    inside = samples[:, 2] > 0
    lum = sample_bilinear(data, samples[:, 0], samples[:, 1]) @ LUMINANCE_WEIGHTS
    np.testing.assert_allclose(samples[inside, 2], lum[inside] / tables.total, rtol=1e-12)
    assert np.all(samples[~inside, 0] ** 2 + samples[~inside, 1] ** 2 >= 1.0)
    # the normalized NDF integrates to 1 over the disk, the square adds only rim leakage
    assert 1.0 <= tables.total < 1.01


def test_the_estimator_recovers_disk_integrals() -> None:
    """Σ g(x, y) lum / density / N → ∫_disk g lum dx dy, here against a fine midpoint sum."""
    data = _skewed()
    samples = draw_samples(build_tables(data), 4096)
    inside = samples[:, 2] > 0
    lum = sample_bilinear(data, samples[:, 0], samples[:, 1]) @ LUMINANCE_WEIGHTS
    estimate = np.sum(np.where(inside, (1.0 + samples[:, 0]) * lum / np.where(inside, samples[:, 2], 1.0), 0.0)) / 4096
    fine = 1024
    x, y = pixel_centres(fine, fine)
    disk = x * x + y * y <= 1.0
    p = sample_bilinear(data, x[disk], y[disk]) @ LUMINANCE_WEIGHTS
    exact = np.sum((1.0 + x[disk]) * p) * (2.0 / fine) ** 2
    assert estimate == pytest.approx(exact, rel=2e-3)


def test_samples_fill_cells_in_proportion_to_their_mass() -> None:
    data = normalize_ndf(PRESETS["beckmann"](16, 0.5)).data
    tables = build_tables(data)
    count = 8192
    samples = draw_samples(tables, count)
    column = np.searchsorted(tables.x_edges, samples[:, 0], side="right") - 1
    row = np.searchsorted(tables.u_edges, -samples[:, 1], side="right") - 1
    hits = np.zeros(tables.column_cdf.shape)
    np.add.at(hits, (row, column), 1.0)
    mass = np.diff(np.concatenate([np.zeros((len(hits), 1)), tables.column_cdf], axis=1), axis=1) / tables.total
    assert np.abs(hits / count - mass).max() < 2e-3


def test_sample_linear_inverts_the_linear_cdf() -> None:
    xi = np.linspace(0.0, 1.0, 11)
    for a, b in ((1.0, 3.0), (2.0, 0.0), (0.0, 5.0), (1.0, 1.0)):
        t = sample_linear(xi, np.full_like(xi, a), np.full_like(xi, b))
        cdf = (a * t + (b - a) * t * t / 2.0) / ((a + b) / 2.0)
        np.testing.assert_allclose(cdf, xi, atol=1e-12)


def test_hammersley_is_stratified_in_both_coordinates() -> None:
    points = hammersley(64)
    for axis in (0, 1):
        assert sorted(np.floor(points[:, axis] * 64).astype(int)) == list(range(64))


def test_an_empty_ndf_is_refused() -> None:
    with pytest.raises(ValueError, match="nothing to sample"):
        build_tables(np.zeros((4, 4, 3)))
