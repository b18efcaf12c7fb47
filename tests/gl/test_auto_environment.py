"""The auto tier under an environment (`auto.choose_tier`, README.md "The auto tier"): the sample
count's self-convergence estimate tracks the error measured against the float64 reference, the
choice is the smallest N meeting the budget, and scenes without a sampled environment get no N."""

from __future__ import annotations

from dataclasses import replace

import pytest

from ndfshade_core.auto import ENV_SAMPLE_CHOICES, choose_tier
from ndfshade_core.colour import display_values
from ndfshade_core.environment.lighting import resolve_environment
from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.metrics import psnr
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Light

from .scenes import anisotropic_material, isotropic_material, sphere_scene

pytestmark = pytest.mark.gl

DARK = (Light(intensity=0.0),)


def test_sample_count_estimate_tracks_the_reference():
    # 16 px: below the self-convergence side, so estimate and measurement see the same pixels
    scene = sphere_scene(16, subdivisions=3, lights=DARK, environment=EnvironmentSpec(builtin="overcast"))
    material = anisotropic_material()
    mesh, environment = scene.mesh.build(), resolve_environment(scene.environment)
    choice = choose_tier(scene, material, 40.0, mesh, environment=environment)
    assert choice.env_samples in ENV_SAMPLE_CHOICES and f"N = {choice.env_samples}" in choice.reason
    assert choice.to_json()["env_samples"] == choice.env_samples
    display = lambda image: display_values(image[..., :3], scene.exposure)  # noqa: E731
    reference = display(render(scene, material, RenderOptions(tier="reference"), mesh, environment))
    measured = {}
    for key, estimate in choice.env_db.items():
        tier, n = key.split("@")
        image = render(scene, material, RenderOptions(tier=tier, env_samples=int(n)), mesh, environment)
        measured[key] = psnr(display(image), reference)
        assert abs(estimate - measured[key]) < 3.0, (key, estimate, measured[key])
    assert measured[f"{choice.tier}@{choice.env_samples}"] >= 40.0 - 1.0
    # every smaller N was tried first and estimated below the budget
    smaller = [n for n in ENV_SAMPLE_CHOICES if n < choice.env_samples]
    assert all(choice.env_db[f"pixel@{n}"] < 40.0 for n in smaller)


def test_no_sample_count_without_a_sampled_environment():
    scene = sphere_scene(32, subdivisions=3)
    plain = choose_tier(scene, isotropic_material(), 40.0)
    assert plain.env_samples is None and plain.to_json()["env_samples"] is None and "env_db" not in plain.to_json()
    # ks = 0: the environment lights the diffuse term through its irradiance map, with no samples to choose
    lit = replace(scene, environment=EnvironmentSpec(builtin="sunset"))
    diffuse_only = choose_tier(lit, isotropic_material(ks=(0.0, 0.0, 0.0)), 40.0)
    assert diffuse_only.env_samples is None and diffuse_only.tier == "ndf"


def test_the_largest_sample_count_is_estimated_against_a_larger_one():
    """N = 256 fixed: its sampling error is measured against N = 1024 (`ENV_REFERENCE_SAMPLES`), so the
    estimate tracks the float64 reference; against itself it would read as no error at all."""
    scene = sphere_scene(16, subdivisions=3, lights=DARK, environment=EnvironmentSpec(builtin="studio"))
    material = anisotropic_material()
    mesh, environment = scene.mesh.build(), resolve_environment(scene.environment)
    choice = choose_tier(scene, material, 200.0, mesh, environment=environment, env_samples=256)
    display = lambda image: display_values(image[..., :3], scene.exposure)  # noqa: E731
    reference = display(render(scene, material, RenderOptions(tier="reference"), mesh, environment))
    measured = psnr(display(render(scene, material, RenderOptions(tier="pixel", env_samples=256), mesh, environment)),
                    reference)
    assert abs(choice.env_db["pixel@256"] - measured) < 6.0, (choice.env_db, measured)
