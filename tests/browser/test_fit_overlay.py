"""The analysis panel's analytic fit: the server's GGX/Beckmann fit of the painting, its
parameters and errors listed, and its lobe drawn over the painting's."""

from __future__ import annotations

import numpy as np
import pytest

from .test_analysis_panel import plots

pytestmark = pytest.mark.browser

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
FIT_INK = "[...document.getElementById('lobe-plot').getContext('2d').getImageData(0, 0, 320, 180).data]"


def fitted(editor, model: str) -> dict:
    """Choose `model` and wait until the lobe drawn carries its fit for the current NDF."""
    editor.page.select_option("#fit-model", model)
    editor.page.wait_for_function(
        """() => document.getElementById('fit-readout').dataset.state !== 'fitting'
        && window.ndfshade.analysis().lobe?.fit""",
        timeout=60000,
    )
    editor.idle()
    return editor.call("() => window.ndfshade.analysis()")


def magenta_pixels(editor) -> int:
    """Pixels of the lobe plot in the fit's colour (#b3b)."""
    data = np.array(editor.call(f"() => {FIT_INK}"), dtype=int).reshape(-1, 4)
    return int(
        np.sum(
            (np.abs(data[:, 0] - 0xBB) < 30)
            & (data[:, 1] < 0x60)
            & (np.abs(data[:, 2] - 0xBB) < 30)
            & (data[:, 3] > 128)
        )
    )


def curves(lobe: dict) -> tuple[np.ndarray, np.ndarray]:
    painted = np.array([lobe["incidence"], lobe["perpendicular"]]) @ LUMINANCE
    fit = np.array([lobe["fit"]["incidence"], lobe["fit"]["perpendicular"]]) @ LUMINANCE
    return painted, fit


def test_an_analytic_lobe_is_fitted_back_and_its_overlay_lies_on_the_painting(editor):
    # the preset's long axis is b (αy = 0.45 > αx = 0.15): the fit reports it as αx at 90°
    editor.call("() => window.ndfshade.loadPreset('ggx', {ax: 0.15, ay: 0.45})")
    editor.idle()
    assert magenta_pixels(editor) == 0
    result = fitted(editor, "ggx")
    ggx = next(f for f in result["fits"]["fits"] if f["model"] == "ggx")
    assert (
        abs(ggx["alpha_x"] - 0.45) < 0.01
        and abs(ggx["alpha_y"] - 0.15) < 0.01
        and abs(abs(ggx["rotation_deg"]) - 90) < 1
    ), ggx
    painted, fit = curves(result["lobe"])
    assert np.max(np.abs(fit - painted)) < 0.02 * painted.max(), "the fit's lobe is not the painting's"
    readout = editor.page.text_content("#fit-readout")
    assert readout.startswith("GGX: αx 0.45") and "Beckmann: αx" in readout and "render " in readout, readout
    assert magenta_pixels(editor) > 50
    assert not editor.errors


def test_a_painting_no_lobe_fits_shows_its_error_and_off_removes_the_overlay(editor):
    editor.call("() => window.ndfshade.loadPreset('velvet')")
    editor.idle()
    result = fitted(editor, "beckmann")
    beckmann = next(f for f in result["fits"]["fits"] if f["model"] == "beckmann")
    assert beckmann["relative_l2"] > 0.3, beckmann
    painted, fit = curves(result["lobe"])
    assert np.max(np.abs(fit - painted)) > 0.1 * painted.max()
    assert editor.page.text_content("#fit-readout").startswith("Beckmann: αx ")
    before = plots(editor)["lobe-plot"]["url"]
    editor.page.select_option("#fit-model", "")
    editor.page.wait_for_function("() => !window.ndfshade.analysis().lobe.fit", timeout=20000)
    editor.idle()
    assert magenta_pixels(editor) == 0 and plots(editor)["lobe-plot"]["url"] != before
    assert editor.page.text_content("#fit-readout") == ""
