"""The `prefiltered` environment method (docs/environment.md, "Prefiltered environment") through the
real pyrender/EGL renderer: the white furnace against the directional albedo, the float64 reference
on the builtins (PSNRs printed), and the prefilter broken on purpose."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.errors import InputError
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.metrics import error_stats
from ndfshade_core.ndf.presets import PRESETS
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render import env_prefiltered as prefiltered
from ndfshade_core.render.gl import warm_renderer
from ndfshade_core.scene import Light

from .scenes import furnace_albedo, sphere_scene
from .test_environment_gl import npy_uri

pytestmark = pytest.mark.gl

DARK = (Light(intensity=0.0),)
PREFILTERED = RenderOptions(tier="pixel", env_method="prefiltered")
NDFS = {
    "beckmann 0.2": ("beckmann", (0.2,)),
    "beckmann 0.05": ("beckmann", (0.05,)),
    "anisotropic 0.1 x 0.4": ("ggx", (0.1, 0.4)),
}
# Measured on this machine (32² sphere, 64² NDFs, kd = 0.1, copper f0, no lights); asserted a
# little below. Beckmann 0.2's floors guard the isotropic lobe read along the plane of incidence
# (its level and taps from the table: 33.2 / 45.3 / 41.5 dB without them); the anisotropic lobe
# under the studio's soft boxes is where the split sum fails (docs/environment.md).
FLOORS_DB = {
    ("overcast", "beckmann 0.2"): 52.0,
    ("overcast", "beckmann 0.05"): 49.0,
    ("studio", "beckmann 0.2"): 42.0,
    ("studio", "beckmann 0.05"): 36.0,
    ("sunset", "beckmann 0.2"): 48.5,
    ("sunset", "beckmann 0.05"): 44.5,
    ("studio", "anisotropic 0.1 x 0.4"): 20.0,
    ("overcast", "anisotropic 0.1 x 0.4"): 35.0,
    ("sunset", "anisotropic 0.1 x 0.4"): 35.0,
}


def _material(name: str) -> Material:
    preset, parameters = NDFS[name]
    axis = {"tangent_axis": (1.0, 0.0, 0.0)} if len(parameters) > 1 else {}
    return Material(
        ndf_image=encode_png16(PRESETS[preset](64, *parameters)), kd=(0.1, 0.1, 0.1), f0=(1.0, 0.57, 0.57), **axis
    )


def _builtin_scene(builtin: str):
    return sphere_scene(
        32, subdivisions=4, lights=DARK, environment=EnvironmentSpec(builtin=builtin, background="colour")
    )


@functools.cache
def _reference(builtin: str, name: str) -> np.ndarray:
    """The float64 reference of `_material(name)` on the builtin's scene, rendered once for the module
    (the broken-prefilter tests compare with the same ones as the floors do); read-only."""
    image = render(_builtin_scene(builtin), _material(name), RenderOptions(tier="reference"))
    image.flags.writeable = False
    return image


def test_white_furnace_prefiltered_equals_the_directional_albedo():
    """E = 1, kd = 0, G = F = 1: M = 1 exactly, so each pixel is D(n·v), the albedo of
    analysis/albedo.py (an independent grid quadrature over the disk): within 1 % below 75°."""
    material = Material(
        ndf_image=encode_png16(PRESETS["beckmann"](96, 0.25)),
        ka=(0, 0, 0),
        kd=(0, 0, 0),
        shadowing=False,
        fresnel=False,
    )
    scene = sphere_scene(
        64,
        subdivisions=4,
        lights=DARK,
        environment=EnvironmentSpec(image=npy_uri(np.ones((8, 16, 3), np.float32)), background="colour"),
    )
    coverage, theta, expected = furnace_albedo(scene, material)
    image = render(scene, material, PREFILTERED)
    inside = theta < 75.0
    relative = np.abs(image[coverage, 0][inside] - expected[inside]) / expected[inside]
    print(f"white furnace: mean {relative.mean():.4f}, max {relative.max():.4f}")
    assert relative.max() < 0.01


@pytest.mark.parametrize("builtin", ["studio", "overcast", "sunset"])
def test_prefiltered_against_the_reference_on_the_builtins(builtin):
    """Each NDF's PSNR against the float64 reference (printed beside sampled at N = 64) holds its measured floor."""
    scene = _builtin_scene(builtin)
    for name in NDFS:
        material = _material(name)
        reference = _reference(builtin, name)
        measured = error_stats(render(scene, material, PREFILTERED), reference)["psnr_db"]
        sampled = error_stats(render(scene, material, RenderOptions(tier="pixel", env_samples=64)), reference)[
            "psnr_db"
        ]
        print(f"{builtin}, {name}: prefiltered {measured:.1f} dB, sampled N = 64 {sampled:.1f} dB")
        assert measured >= FLOORS_DB[(builtin, name)]


def _broken_psnr(monkeypatch, builtin: str, name: str, attribute: str, broken) -> tuple[float, float]:
    """(intact, broken) PSNR against the reference with `prefiltered.<attribute>` replaced by broken(original)."""
    scene, material = _builtin_scene(builtin), _material(name)
    reference = _reference(builtin, name)
    warm_renderer().env_prefiltered.clear()
    intact = error_stats(render(scene, material, PREFILTERED), reference)["psnr_db"]
    monkeypatch.setattr(prefiltered, attribute, broken(getattr(prefiltered, attribute)))
    warm_renderer().env_prefiltered.clear()
    broken_db = error_stats(render(scene, material, PREFILTERED), reference)["psnr_db"]
    monkeypatch.undo()
    warm_renderer().env_prefiltered.clear()
    print(f"{builtin}, {name}: intact {intact:.1f} dB, broken {broken_db:.1f} dB")
    return intact, broken_db


def test_a_wrong_lobe_width_fails(monkeypatch):
    """Samples of a lobe 1.5 × wider (M and D both built from them) lose several dB on the overcast."""

    def wider(draw):
        def draw_wider(tables, count):
            samples = draw(tables, count).copy()
            samples[:, :2] *= 1.5
            samples[np.sum(samples[:, :2] ** 2, axis=1) >= 1.0, 2] = 0.0
            return samples

        return draw_wider

    intact, broken = _broken_psnr(monkeypatch, "overcast", "beckmann 0.2", "draw_samples", wider)
    assert intact >= FLOORS_DB[("overcast", "beckmann 0.2")] and broken < intact - 3.0


def test_a_swapped_anisotropy_axis_fails(monkeypatch):
    """M's stretched lobe laid out along b instead of t (the tangent turned by 90° about R) loses
    dB on the studio, whose soft boxes run both ways (measured 21.0 -> 16.1; the sunset's
    horizontal bands hardly tell the axes apart: 34.1 -> 33.1)."""
    intact, broken = _broken_psnr(
        monkeypatch,
        "studio",
        "anisotropic 0.1 x 0.4",
        "axis_tangents",
        lambda tangents: lambda n, axis: np.cross(n, tangents(n, axis)),
    )
    assert intact >= FLOORS_DB[("studio", "anisotropic 0.1 x 0.4")] and broken < intact - 3.0


def test_env_method_is_validated_and_named():
    with pytest.raises(InputError) as caught:
        RenderOptions(env_method="mixed")
    assert caught.value.field == "env_method"


def test_sampled_stays_the_default_and_prefiltered_ignores_the_sample_count():
    scene, material = _builtin_scene("overcast"), _material("beckmann 0.2")
    assert RenderOptions().env_method == "sampled"
    few = render(scene, material, RenderOptions(env_method="prefiltered", env_samples=4))
    many = render(scene, material, RenderOptions(env_method="prefiltered", env_samples=256))
    assert np.array_equal(few, many)
    assert not np.array_equal(few, render(scene, material, RenderOptions(env_samples=4)))
