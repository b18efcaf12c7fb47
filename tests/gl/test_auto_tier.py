"""The auto tier (`auto.choose_tier`): predictions that track the measured error, a choice that
meets the budget on small scenes, and a valid tier with a reason at the extremes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ndfshade_core.auto import FLOAT32_DB, choose_tier, predict_psnr
from ndfshade_core.errors import InputError
from ndfshade_core.material import Material
from ndfshade_core.metrics import error_stats
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Light

from .scenes import TWO_LIGHTS, anisotropic_material, isotropic_material, sphere_scene

pytestmark = pytest.mark.gl

GRAZING = (Light(vector=(1.0, 0.15, 0.08), intensity=3.0),)


def _measured(scene, material, tier) -> float:
    mesh = scene.mesh.build()
    reference = render(scene, material, RenderOptions(tier="reference"), mesh)
    return error_stats(render(scene, material, RenderOptions(tier=tier), mesh), reference)["psnr_db"]


@pytest.mark.parametrize("subdivisions, lights", [(2, GRAZING), (3, TWO_LIGHTS)])
def test_predictions_order_the_tiers_as_measured(subdivisions, lights):
    scene = sphere_scene(64, subdivisions=subdivisions, lights=lights)
    material = isotropic_material()
    predicted = predict_psnr(scene, material, scene.mesh.build())
    measured = {tier: _measured(scene, material, tier) for tier in ("ndf", "vertex")}
    assert predicted["ndf"] < predicted["vertex"] <= predicted["pixel"] <= FLOAT32_DB
    # the ndf tier's model error and a coarse mesh's vertex error are predicted to a few dB
    assert abs(predicted["ndf"] - measured["ndf"]) < 3.0
    if subdivisions == 2:
        assert abs(predicted["vertex"] - measured["vertex"]) < 6.0


@pytest.mark.parametrize("budget", [30.0, 45.0])
def test_auto_meets_the_budget_with_the_cheapest_tier_it_can(budget):
    scene = sphere_scene(64, subdivisions=2, lights=GRAZING)
    material = anisotropic_material()
    choice = choose_tier(scene, material, budget)
    assert choice.tier in ("ndf", "vertex", "pixel") and choice.reason.startswith(choice.tier)
    assert _measured(scene, material, choice.tier) >= budget
    cheaper = {"ndf": [], "vertex": ["ndf"], "pixel": ["ndf", "vertex"]}[choice.tier]
    assert all(_measured(scene, material, tier) < budget + 6.0 for tier in cheaper)


def test_extremes_give_a_valid_tier_and_a_reason():
    scene = sphere_scene(32, subdivisions=2, lights=GRAZING)
    material = isotropic_material()
    assert choose_tier(scene, material, 0.0).tier == "ndf"
    impossible = choose_tier(scene, material, 200.0)
    assert impossible.tier == "pixel" and "no tier meets 200 dB" in impossible.reason
    empty = Material(ndf_image=_empty_png())
    choice = choose_tier(scene, empty, 40.0)
    assert choice.tier == "ndf" and "empty" in choice.reason
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(InputError) as caught:
            choose_tier(scene, material, bad)
        assert caught.value.field == "budget_db"


def _empty_png() -> bytes:
    from ndfshade_core.imageio import encode_png16

    return encode_png16(np.zeros((16, 16, 3)))


def test_the_auto_bench_sets_choices_beside_the_exhaustive_optimum():
    from ndfshade_core.bench.auto import AutoCase, auto_markdown, run_auto_bench

    scene = sphere_scene(32, subdivisions=2, lights=GRAZING)
    result = run_auto_bench([AutoCase("tiny", scene, isotropic_material(), scene.mesh.build())], budgets=(0.0, 200.0))
    easy, impossible = result["rows"]
    assert easy["auto"]["tier"] == "ndf" and easy["met"] and easy["optimum"] is not None
    assert impossible["optimum"] is None and not impossible["met"] and impossible["time_ratio"] is None
    assert result["met_share"] == 0.5 and result["met_share_feasible"] == 1.0
    table = auto_markdown(result)
    assert "| tiny | 200 |" in table and "auto met the budget in 50.0% of 2 cases" in table
