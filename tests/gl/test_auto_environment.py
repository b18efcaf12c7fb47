"""The auto tier under an environment (`auto.choose_tier`, docs/tiers.md "The auto tier"): the sample
count's self-convergence estimate tracks the error measured against the float64 reference, the
choice is the smallest N meeting the budget, the lights' part near the budget is rendered, an
estimate just above the budget is measured against the reference, and scenes without a sampled
environment get no N."""

from __future__ import annotations

from dataclasses import replace

import pytest

from ndfshade_core.colour import display_values
from ndfshade_core.environment.lighting import resolve_environment
from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.metrics import psnr
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.auto import ENV_SAMPLE_CHOICES, PREFILTERED, TIGHT_DB, choose_tier
from ndfshade_core.scene import Camera, Light, MeshSpec, Scene

from .scenes import anisotropic_material, isotropic_material, sphere_scene

pytestmark = pytest.mark.gl

DARK = (Light(intensity=0.0),)


def test_sample_count_estimate_tracks_the_reference():
    # 16 px: below the self-convergence side, so estimate and measurement see the same pixels
    scene = sphere_scene(16, subdivisions=3, lights=DARK, environment=EnvironmentSpec(builtin="overcast"))
    material = anisotropic_material()
    mesh, environment = build_mesh(scene.mesh), resolve_environment(scene.environment)
    choice = choose_tier(scene, material, 40.0, mesh, environment=environment)
    assert choice.env_samples in ENV_SAMPLE_CHOICES and f"N = {choice.env_samples}" in choice.reason
    assert choice.to_json()["env_samples"] == choice.env_samples
    display = lambda image: display_values(image[..., :3], scene.exposure)  # noqa: E731
    reference = display(render(scene, material, RenderOptions(tier="reference"), mesh, environment))
    measured = {}
    for key, estimate in choice.env_db.items():
        tier, n = key.split("@")
        options = (
            RenderOptions(tier=tier, env_method=n) if n == PREFILTERED else RenderOptions(tier=tier, env_samples=int(n))
        )
        image = render(scene, material, options, mesh, environment)
        measured[key] = psnr(display(image), reference)
        assert abs(estimate - measured[key]) < 3.0, (key, estimate, measured[key])
    assert measured[f"{choice.tier}@{choice.env_samples}"] >= 40.0 - 1.0
    # prefiltered and every smaller N were tried first and estimated below the budget
    smaller = [n for n in ENV_SAMPLE_CHOICES if n < choice.env_samples]
    assert all(choice.env_db[f"pixel@{n}"] < 40.0 for n in [PREFILTERED, *smaller])


def glint_material():
    """A sharp anisotropic GGX glint (0.3 × 0.04): under the sunset's bright sky, what the split sum misses."""
    from ndfshade_core.imageio import encode_png16
    from ndfshade_core.ndf.presets import PRESETS

    return replace(anisotropic_material(), ndf_image=encode_png16(PRESETS["ggx"](96, 0.3, 0.04)))


@pytest.mark.parametrize(
    "builtin, lobe, method", [("overcast", "round", "prefiltered"), ("sunset", "glint", "sampled")]
)
def test_auto_chooses_prefiltered_where_it_meets_the_budget_and_samples_where_it_does_not(builtin, lobe, method):
    material = isotropic_material() if lobe == "round" else glint_material()
    scene = sphere_scene(16, subdivisions=3, lights=DARK, environment=EnvironmentSpec(builtin=builtin))
    mesh, environment = build_mesh(scene.mesh), resolve_environment(scene.environment)
    choice = choose_tier(scene, material, 40.0, mesh, environment=environment)
    display = lambda image: display_values(image[..., :3], scene.exposure)  # noqa: E731
    reference = display(render(scene, material, RenderOptions(tier="reference"), mesh, environment))
    prefiltered = psnr(
        display(render(scene, material, RenderOptions(tier="pixel", env_method=PREFILTERED), mesh, environment)),
        reference,
    )
    estimate = choice.env_db[f"pixel@{PREFILTERED}"] if "pixel@prefiltered" in choice.env_db else None
    print(
        f"\n{builtin}: auto → {choice.tier}, {choice.env_method}, N = {choice.env_samples}; prefiltered "
        f"estimated {estimate}, measured {prefiltered:.1f} dB; {choice.reason}"
    )
    assert choice.env_method == method, choice.reason
    assert choice.to_json()["env_method"] == method
    if method == "prefiltered":
        assert choice.env_samples is None and "prefiltered" in choice.reason
        assert prefiltered >= 40.0 - 1.0  # what auto accepted holds against the reference
        options = choice.applied(RenderOptions())
        assert options.env_method == PREFILTERED and options.tier == choice.tier
    else:
        assert choice.env_samples in ENV_SAMPLE_CHOICES and prefiltered < 40.0  # rejected, and rightly
        assert choice.env_db[f"pixel@{PREFILTERED}"] < 40.0


def test_no_sample_count_without_a_sampled_environment():
    scene = sphere_scene(32, subdivisions=3)
    plain = choose_tier(scene, isotropic_material(), 40.0)
    assert plain.env_samples is None and plain.to_json()["env_samples"] is None and "env_db" not in plain.to_json()
    # ks = 0: the environment lights the diffuse term through its irradiance map, with no samples to choose
    lit = replace(scene, environment=EnvironmentSpec(builtin="sunset"))
    diffuse_only = choose_tier(lit, isotropic_material(ks=(0.0, 0.0, 0.0)), 40.0)
    assert diffuse_only.env_samples is None and diffuse_only.tier == "ndf"


def _whole_psnr(scene, material, choice) -> float:
    """The chosen tier, method and N against the float64 reference, the whole image (lights and environment)."""
    mesh, environment = build_mesh(scene.mesh), resolve_environment(scene.environment)
    display = lambda image: display_values(image[..., :3], scene.exposure)  # noqa: E731
    reference = display(render(scene, material, RenderOptions(tier="reference"), mesh, environment))
    options = choice.applied(RenderOptions())
    return psnr(display(render(scene, material, options, mesh, environment)), reference)


def test_the_lights_part_is_confirmed_under_an_environment():
    # the 2-triangle plane seen close up (every corner off screen), a key light and the overcast sky, 16 px
    scene = Scene(
        mesh=MeshSpec("plane", ()),
        camera=Camera(eye=(0.0, -0.6, 1.0)),
        lights=(Light(vector=(1.0, 1.0, 1.0), intensity=2.0),),
        width=16,
        height=16,
        environment=EnvironmentSpec(builtin="overcast"),
    )
    material = isotropic_material()
    choice = choose_tier(scene, material, 40.0)
    # vertex's lights' part is predicted 34.4 dB, within CONFIRM_DB of 40, so it is rendered (without the sky)
    lights_only = replace(scene, environment=None)
    mesh = build_mesh(scene.mesh)
    reference = render(lights_only, material, RenderOptions(tier="reference"), mesh)
    vertex = psnr(
        *(
            display_values(image[..., :3], scene.exposure)
            for image in (render(lights_only, material, RenderOptions(tier="vertex"), mesh), reference)
        )
    )
    assert choice.measured_db["vertex"] == pytest.approx(vertex, abs=1e-6) and vertex < 40.0
    # before: predicted 130 dB (no triangle wholly on screen), so vertex at N = 4, measured 37.0 dB
    assert choice.tier == "pixel" and _whole_psnr(scene, material, choice) >= 40.0


def test_a_tight_estimate_is_measured_against_the_reference():
    # 16 px (= REFERENCE_SIDE): the reference measurement sees the whole image. Self-convergence
    # estimates pixel at N = 64 at 63.3 dB, within TIGHT_DB of 63; the reference measures 62.6
    scene = sphere_scene(16, subdivisions=3, lights=DARK, environment=EnvironmentSpec(builtin="overcast"))
    material = isotropic_material()
    budget = 63.0
    choice = choose_tier(scene, material, budget)
    tight = {key for key, db in choice.env_db.items() if budget <= db < budget + TIGHT_DB}
    assert tight and tight <= set(choice.measured_db)
    # before: pixel at N = 64 on the estimate alone, 62.6 dB; now N = 256 (estimated 73.5, measured 71.5)
    assert _whole_psnr(scene, material, choice) >= budget and "no tier" not in choice.reason, choice.reason


def test_the_largest_sample_count_is_estimated_against_a_larger_one():
    """N = 256 fixed: its sampling error is measured against N = 1024 (`ENV_REFERENCE_SAMPLES`), so the
    estimate tracks the float64 reference; against itself it would read as no error at all."""
    scene = sphere_scene(16, subdivisions=3, lights=DARK, environment=EnvironmentSpec(builtin="studio"))
    material = anisotropic_material()
    mesh, environment = build_mesh(scene.mesh), resolve_environment(scene.environment)
    choice = choose_tier(scene, material, 120.0, mesh, environment=environment, env_samples=256)
    display = lambda image: display_values(image[..., :3], scene.exposure)  # noqa: E731
    reference = display(render(scene, material, RenderOptions(tier="reference"), mesh, environment))
    measured = psnr(
        display(render(scene, material, RenderOptions(tier="pixel", env_samples=256), mesh, environment)), reference
    )
    estimated = choice.env_db.get("pixel@256")  # absent when read as error-free (no estimate is finite)
    assert estimated is not None and abs(estimated - measured) < 6.0, (choice.env_db, measured)
