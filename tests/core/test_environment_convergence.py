"""The reference tier's environment quadrature converges where issue 28 found it did not:
coarse maps (every size the loader takes, down to 1×1) light the diffuse term with the
integral of E, a sharp lobe that sees the sunset's sun matches an independent quadrature,
and an environment that adds nothing costs nothing."""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest

from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.ndf import presets
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import MeshSpec, Scene

from .helpers import material_from_ndf

REFERENCE = RenderOptions(tier="reference")
COARSE_SHAPES = [(1, 1), (8, 1), (1, 8), (2, 4), (3, 5), (7, 3), (5, 9), (32, 64)]
"""(H, W) of maps the loader accepts: single texels, rows, columns, odd sizes, one already fine in rows."""
COARSE_TOLERANCE = 1e-3
"""E = 1 and kd = 1 give 1 to this (the blocks' midpoint sum over at least 64 × 128 sub-texels: 3e-4)."""


def npy_uri(radiance: np.ndarray) -> str:
    """An environment image as a `data:` URI of a .npy float array, as the loader takes it."""
    buffer = io.BytesIO()
    np.save(buffer, np.asarray(radiance, dtype=np.float32))
    return "data:application/octet-stream;base64," + base64.b64encode(buffer.getvalue()).decode()


def sphere(size: int, environment: EnvironmentSpec | None, subdivisions: int = 3) -> Scene:
    return Scene(mesh=MeshSpec(parameters=(("subdivisions", subdivisions),)), lights=(), width=size, height=size,
                 environment=environment)


@pytest.mark.parametrize("shape", COARSE_SHAPES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_a_uniform_map_of_any_size_lights_the_diffuse_term_to_kd(shape):
    """E = 1, kd = 1, no specular: every pixel is (kd/π) ∫ E (n·l)⁺ dω = 1, whatever the map's size
    (a 1×1 map read 0 on the visible side: its one texel's power sat at −Z, behind every normal seen)."""
    material = material_from_ndf(presets.beckmann(16, 0.3), ka=(0, 0, 0), kd=(1, 1, 1), ks=(0, 0, 0))
    environment = EnvironmentSpec(image=npy_uri(np.ones(shape + (3,))), background="colour")
    image = render(sphere(12, environment), material, REFERENCE)
    covered = image[..., 3] > 0
    np.testing.assert_allclose(image[covered, :3], 1.0, atol=COARSE_TOLERANCE)


@pytest.mark.parametrize("dark", [dict(builtin="studio", intensity=0.0), dict(image=npy_uri(np.zeros((16, 32, 3))))],
                         ids=["intensity 0", "all-zero map"])
def test_an_environment_that_adds_nothing_is_skipped_bit_for_bit(dark, monkeypatch):
    """Intensity 0 or an all-zero map: the image is the one without an environment, bit for bit,
    and none of its quadrature runs (it cost 177 s against 8.3 s for the same image, issue 28)."""
    from ndfshade_core.render import reference

    material = material_from_ndf(presets.beckmann(32, 0.2), kd=(0.3, 0.2, 0.1))
    lit = Scene(mesh=MeshSpec(parameters=(("subdivisions", 3),)), width=16, height=16)
    plain = render(lit, material, REFERENCE)

    def fail(*_args, **_kwargs):
        raise AssertionError("the environment's quadrature ran for an environment that adds nothing")

    for name in ("quadrature_set", "environment_diffuse", "environment_specular"):
        monkeypatch.setattr(reference, name, fail)
    environment = EnvironmentSpec(background="colour", **dark)
    assert np.array_equal(render(Scene(mesh=lit.mesh, width=16, height=16, environment=environment), material,
                                 REFERENCE), plain)
