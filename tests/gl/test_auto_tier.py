"""The auto tier (`auto.choose_tier`): predictions that track the measured error (close-ups whose
triangles leave the screen included), a choice that meets the budget on small scenes, confirmation
by rendering near the budget (with or without an environment of intensity 0) and where nothing can
be predicted, and a valid tier with a reason at the extremes."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.errors import InputError
from ndfshade_core.material import Material
from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.metrics import error_stats
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.auto import CONFIRM_DB, FLOAT32_DB, choose_tier, predict_psnr
from ndfshade_core.scene import Camera, Light, MeshSpec, Scene

from .scenes import TWO_LIGHTS, anisotropic_material, isotropic_material, sphere_scene

pytestmark = pytest.mark.gl

GRAZING = (Light(vector=(1.0, 0.15, 0.08), intensity=3.0),)
BACK = (
    Light(vector=(0.2, 0.3, -1.0), intensity=3.0),
    Light(vector=(-1.0, 0.1, 0.05), color=(0.8, 0.9, 1.0), intensity=2.0),
)
KEY = (Light(vector=(1.0, 1.0, 1.0), intensity=2.0),)
# every triangle has a corner off screen: the 2-triangle plane from 1.17 away, a 320-triangle sphere from 0.3
CLOSE_UPS = {
    "plane": Scene(mesh=MeshSpec("plane", ()), camera=Camera(eye=(0.0, -0.6, 1.0)), lights=KEY, width=64, height=64),
    "coarse sphere": replace(sphere_scene(64, subdivisions=2, lights=KEY), camera=Camera(eye=(0.0, 0.0, 1.3))),
}


def _measured(scene, material, tier) -> float:
    mesh = build_mesh(scene.mesh)
    reference = render(scene, material, RenderOptions(tier="reference"), mesh)
    return error_stats(render(scene, material, RenderOptions(tier=tier), mesh), reference)["psnr_db"]


@pytest.mark.parametrize("name", CLOSE_UPS)
def test_close_ups_are_predicted_from_the_triangles_clipped_to_the_screen(name):
    scene, material = CLOSE_UPS[name], isotropic_material()
    predicted = predict_psnr(scene, material, build_mesh(scene.mesh))
    measured = {tier: _measured(scene, material, tier) for tier in ("ndf", "vertex", "pixel")}
    # before clipping: nothing on screen to sample, so 130 dB for every tier (measured ndf 7.1 / 10.4 dB)
    for tier in ("ndf", "vertex"):
        assert abs(predicted[tier] - measured[tier]) < 1.5, (tier, predicted, measured)
    choice = choose_tier(scene, material, 40.0)
    assert measured[choice.tier] >= 40.0 and measured["ndf"] < 40.0 and choice.tier != "ndf"


def test_a_view_with_nothing_to_sample_is_measured_not_predicted():
    # the camera looks away from the sphere: no triangle is covered, so no PSNR is predicted
    scene = replace(
        sphere_scene(32, subdivisions=2, lights=KEY), camera=Camera(eye=(0.0, 0.0, 4.0), target=(0.0, 0.0, 8.0))
    )
    choice = choose_tier(scene, isotropic_material(), 40.0)
    assert choice.predicted_db == {}
    assert choice.tier == "ndf" and math.isinf(choice.measured_db["ndf"]) and "not predicted" in choice.reason


# (scene, material, budget, the tier confirmation gives): vertex is predicted within CONFIRM_DB of the budget
# in both; its 64 px render (the whole image here) accepts it in the first (predicted 50.2, measured 50.8 dB
# ≥ 48) and refuses it in the second (predicted 39.7, measured 37.7 dB < 38.5)
NEAR_THE_BUDGET = {
    "accepted": (sphere_scene(64, subdivisions=2), anisotropic_material(), 48.0, "vertex"),
    "refused": (sphere_scene(64, subdivisions=3, lights=BACK), anisotropic_material(), 38.5, "pixel"),
}


@pytest.mark.parametrize(
    "environment", [None, EnvironmentSpec(builtin="overcast", intensity=0.0)], ids=["none", "intensity 0"]
)
@pytest.mark.parametrize("case", NEAR_THE_BUDGET)
def test_a_prediction_near_the_budget_is_confirmed_by_rendering(case, environment):
    scene, material, budget, expected = NEAR_THE_BUDGET[case]
    predicted = predict_psnr(scene, material, build_mesh(scene.mesh))["vertex"]
    assert budget <= predicted < budget + CONFIRM_DB
    # an environment of intensity 0 adds nothing (GL compiles it out), so it must not switch confirmation off
    choice = choose_tier(replace(scene, environment=environment), material, budget)
    assert choice.measured_db["vertex"] == pytest.approx(_measured(scene, material, "vertex"), abs=1e-6)
    assert choice.tier == expected and _measured(scene, material, choice.tier) >= budget


@pytest.mark.parametrize("subdivisions, lights", [(2, GRAZING), (3, TWO_LIGHTS)])
def test_predictions_order_the_tiers_as_measured(subdivisions, lights):
    scene = sphere_scene(64, subdivisions=subdivisions, lights=lights)
    material = isotropic_material()
    predicted = predict_psnr(scene, material, build_mesh(scene.mesh))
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
    result = run_auto_bench(
        [AutoCase("tiny", scene, isotropic_material(), build_mesh(scene.mesh))], budgets=(0.0, 200.0)
    )
    easy, impossible = result["rows"]
    assert easy["auto"]["tier"] == "ndf" and easy["met"] and easy["optimum"] is not None
    assert impossible["optimum"] is None and not impossible["met"] and impossible["time_ratio"] is None
    assert result["met_share"] == 0.5 and result["met_share_feasible"] == 1.0
    table = auto_markdown(result)
    assert "| tiny | 200 |" in table and "auto met the budget in 50.0% of 2 cases" in table
