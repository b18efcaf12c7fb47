"""Mitsuba's own χ² test of the `ndfshade` BSDF's sampling (`mitsuba.chi2.ChiSquareTest` with
`BSDFAdapter`): the directions `sample` draws are distributed as `pdf` says, for an isotropic, an
anisotropic and an off-centre painted NDF at three incident angles (p ≥ 0.01 each). ires = 32: the
pdf's cell integrals at 8 points a side were off by 3σ for the anisotropic lobe at 75° (p = 2e-7).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from ndfshade_core.ndf import presets
from ndfshade_core.ndf.projection import pixel_centres
from ndfshade_core.pathtrace.bsdf import PLUGIN, register

SIZE = 64


def off_centre(size: int = SIZE, tilt_deg: float = 30.0, sigma: float = 0.12) -> np.ndarray:
    """A Gaussian lobe about the h tilted `tilt_deg` from n towards t."""
    x, y = pixel_centres(size, size)
    lobe = np.exp(-((x - np.sin(np.radians(tilt_deg))) ** 2 + y**2) / (2.0 * sigma**2))
    return np.repeat(lobe[..., None], 3, axis=2)


NDFS = {
    "isotropic": lambda: presets.beckmann(SIZE, 0.3),
    "anisotropic": lambda: presets.beckmann(SIZE, 0.15, 0.45),
    "off-centre": off_centre,
}


def write_material(folder, ndf: np.ndarray, kd=(0.3, 0.3, 0.3)):
    """A material file with this NDF (16-bit PNG beside it); returns its path."""
    from ndfshade_core.imageio import encode_png16

    (folder / "ndf.png").write_bytes(encode_png16(ndf / ndf.max()))
    material = {"format": "ndfshade.material/1", "kd": list(kd), "ks": [1, 1, 1], "ndf": {"image": "ndf.png"}}
    path = folder / "material.json"
    path.write_text(json.dumps(material))
    return path


@pytest.mark.parametrize("theta_deg", [10.0, 45.0, 75.0])
@pytest.mark.parametrize("name", list(NDFS))
def test_sampling_matches_the_pdf_by_mitsubas_chi2(tmp_path, monkeypatch, name, theta_deg):
    monkeypatch.chdir(tmp_path)  # a failing test writes chi2_data.py into the working directory
    register()
    import mitsuba as mi
    from mitsuba.chi2 import BSDFAdapter, ChiSquareTest, SphericalDomain

    path = write_material(tmp_path, NDFS[name]())
    theta = np.radians(theta_deg)
    wi = [float(np.sin(theta) * np.cos(0.7)), float(np.sin(theta) * np.sin(0.7)), float(np.cos(theta))]
    sample, pdf = BSDFAdapter(PLUGIN, {"type": PLUGIN, "material": str(path)}, wi=wi)
    test = ChiSquareTest(
        domain=SphericalDomain(), sample_func=sample, pdf_func=pdf, sample_dim=3, sample_count=200_000, res=32, ires=32
    )
    passed = test.run()
    print(f"\n{name} at θi = {theta_deg}°: p = {test.p_value:.3g} ({mi.variant()})")
    assert passed, test.messages
