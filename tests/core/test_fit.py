"""Analytic NDF fits (ndfshade_core.analysis.fit) and `ndfshade fit`."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from ndfshade_core.analysis.fit import Fit, analytic_ndf, fit_ndf, fitted_bitmap
from ndfshade_core.cli import main
from ndfshade_core.errors import InputError
from ndfshade_core.imageio import encode_png16
from ndfshade_core.ndf.normalize import normalize_ndf
from ndfshade_core.ndf.presets import beckmann


def same_axes(fit: Fit, ax: float, ay: float, rotation_deg: float) -> None:
    """αx ≥ αy is reported with the rotation of the αx axis (mod 180°)."""
    if ay > ax:
        ax, ay, rotation_deg = ay, ax, rotation_deg + 90.0
    assert fit.alpha_x == pytest.approx(ax, rel=0.02) and fit.alpha_y == pytest.approx(ay, rel=0.02)
    turn = (fit.rotation_deg - rotation_deg) % 180.0
    assert min(turn, 180.0 - turn) < 1.0


@pytest.mark.parametrize("model", ["ggx", "beckmann"])
@pytest.mark.parametrize("ax, ay, rotation_deg", [(0.3, 0.1, 0.0), (0.15, 0.4, 30.0), (0.25, 0.25, 0.0)])
def test_an_analytic_ndf_in_the_bitmap_fits_back_to_its_alpha(model, ax, ay, rotation_deg):
    bitmap = fitted_bitmap(Fit(model, ax, ay, rotation_deg, 0.0), 128, 128)
    fit = fit_ndf(normalize_ndf(bitmap, "luminance").data, model)
    assert fit.relative_l2 < 0.01
    if ax != ay:
        same_axes(fit, ax, ay, rotation_deg)
    else:
        assert fit.alpha_x == pytest.approx(ax, rel=0.02) and fit.alpha_y == pytest.approx(ay, rel=0.02)


def test_the_other_model_fits_worse():
    data = normalize_ndf(beckmann(96, 0.3, 0.12), "luminance").data
    assert fit_ndf(data, "ggx").relative_l2 > 10 * fit_ndf(data, "beckmann").relative_l2


def test_analytic_ndfs_are_normalized():
    x, y = np.meshgrid(np.linspace(-1, 1, 2001), np.linspace(-1, 1, 2001))
    inside = x * x + y * y < 1
    for model in ("ggx", "beckmann"):
        d = np.where(inside, analytic_ndf(model, x, y, 0.3, 0.2, 0.4), 0.0)
        assert d.sum() * (2 / 2000) ** 2 == pytest.approx(1.0, rel=2e-3)


def test_an_empty_ndf_is_refused_with_a_clear_message():
    with pytest.raises(InputError, match="NDF is empty") as error:
        fit_ndf(np.zeros((16, 16, 3)), "ggx")
    assert error.value.field == "ndf.image"


def test_a_single_texel_fits_to_finite_parameters():
    image = np.zeros((64, 64, 3))
    image[20, 40] = 1.0
    fit = fit_ndf(normalize_ndf(image, "luminance").data, "ggx")
    assert all(math.isfinite(v) for v in (fit.alpha_x, fit.alpha_y, fit.rotation_deg, fit.relative_l2))


def write_material(folder, image) -> str:
    (folder / "ndf.png").write_bytes(encode_png16(image))
    path = folder / "material.json"
    path.write_text(json.dumps({"format": "ndfshade.material/1", "ndf": {"image": "ndf.png"}}))
    return str(path)


def test_cli_fit_prints_both_models(tmp_path, capsys):
    path = write_material(tmp_path, beckmann(48, 0.3, 0.15))
    assert main(["fit", path, "--json", "--render-size", "24"]) == 0
    fits = {f["model"]: f for f in json.loads(capsys.readouterr().out)["fits"]}
    assert set(fits) == {"ggx", "beckmann"}
    assert fits["beckmann"]["alpha_x"] == pytest.approx(0.3, rel=0.02)
    assert fits["beckmann"]["render_psnr_db"] > fits["ggx"]["render_psnr_db"]


def test_cli_fit_refuses_an_empty_ndf_in_one_line(tmp_path, capsys):
    path = write_material(tmp_path, np.zeros((16, 16, 3)))
    assert main(["fit", path]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "NDF is empty" in err and err.startswith("ndfshade fit: error:")
