"""`infer --merl`: analytic GGX and Beckmann BRDFs written in the MERL layout (`merl_writer`) come back
with their roughness within 5% and their kd and ks (docs/model.md, "Paint by example")."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ndfshade_core.cli import main
from ndfshade_core.infer.measured import infer_from_merl
from ndfshade_core.infer.merl import load_merl
from ndfshade_core.material import MATERIAL_FORMAT, Material, load_material

from .merl_writer import write_merl

KD, KS, F0 = (0.2, 0.1, 0.05), (1.0, 0.8, 0.6), 0.04
UNSHADOWED = Material(ndf_image=b"", specular_convention="microfacet", shadowing=False, f0=(F0,) * 3)
"""The writer's BRDF has G = 1: the fit uses the same terms, microfacet convention, Schlick F with f0."""


@pytest.mark.parametrize("model, alpha", [("ggx", 0.15), ("ggx", 0.3), ("beckmann", 0.2), ("beckmann", 0.4)])
def test_roughness_kd_and_ks_come_back(tmp_path, model: str, alpha: float) -> None:
    path = tmp_path / "brdf.binary"
    write_merl(path, model, alpha, KD, KS, F0)
    result = infer_from_merl(load_merl(path), UNSHADOWED, size=64)
    fit = {f.model: f for f in result.fits}[model]
    assert np.sqrt(fit.alpha_x * fit.alpha_y) == pytest.approx(alpha, rel=0.05)
    assert fit.relative_l2 < 0.05
    assert result.material.kd == pytest.approx(KD, rel=0.01)
    assert result.material.ks == pytest.approx(KS, rel=0.02)


def test_cli_writes_the_fitted_material(tmp_path, capsys) -> None:
    write_merl(tmp_path / "brdf.binary", "ggx", 0.25, KD, KS, F0)
    (tmp_path / "m.json").write_text(
        json.dumps(
            {
                "format": MATERIAL_FORMAT,
                "ndf": {"image": "ndf.png"},
                "shadowing": False,
                "f0": [F0] * 3,
                "specular_convention": "microfacet",
            }
        )
    )
    from ndfshade_core.imageio import encode_png16
    from ndfshade_core.ndf import presets

    (tmp_path / "ndf.png").write_bytes(encode_png16(presets.ggx(16)))
    out = tmp_path / "out.json"
    argv = ["infer", "--merl", str(tmp_path / "brdf.binary"), "--material", str(tmp_path / "m.json")]
    assert main(argv + ["--size", "64", "--out", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ggx alpha"] == pytest.approx(0.25, rel=0.05)
    recovered = load_material(out)
    assert recovered.specular_convention == "microfacet" and recovered.ks == pytest.approx(KS, rel=0.02)


def test_refuses_a_file_that_is_not_merl(tmp_path, capsys) -> None:
    (tmp_path / "short.binary").write_bytes(np.array([90, 90, 180], "<i4").tobytes() + b"\0" * 64)
    assert main(["infer", "--merl", str(tmp_path / "short.binary"), "--out", str(tmp_path / "o.json")]) == 2
    assert "merl: is 76 bytes; a MERL isotropic BRDF" in capsys.readouterr().err
