"""The reference tier's environment quadrature converges where issue 28 found it did not:
coarse maps (every size the loader takes, down to 1×1) light the diffuse term with the
integral of E, a sharp lobe that sees the sunset's sun matches an independent quadrature,
and an environment that adds nothing costs nothing."""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest

from ndfshade_core.environment.builtin import builtin_radiance
from ndfshade_core.environment.lighting import Environment, sample_equirect
from ndfshade_core.environment.mapping import texel_directions
from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.mesh.frame import axis_tangents, bitangents
from ndfshade_core.ndf import presets, sample_bilinear
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.reference import shade_points
from ndfshade_core.scene import MeshSpec, Scene
from ndfshade_core.shading import normalize, specular_factor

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
    return Scene(
        mesh=MeshSpec(parameters=(("subdivisions", subdivisions),)),
        lights=(),
        width=size,
        height=size,
        environment=environment,
    )


@pytest.mark.parametrize("shape", COARSE_SHAPES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_a_uniform_map_of_any_size_lights_the_diffuse_term_to_kd(shape):
    """E = 1, kd = 1, no specular: every pixel is (kd/π) ∫ E (n·l)⁺ dω = 1, whatever the map's size
    (a 1×1 map read 0 on the visible side: its one texel's power sat at −Z, behind every normal seen)."""
    material = material_from_ndf(presets.beckmann(16, 0.3), ka=(0, 0, 0), kd=(1, 1, 1), ks=(0, 0, 0))
    environment = EnvironmentSpec(image=npy_uri(np.ones(shape + (3,))), background="colour")
    image = render(sphere(12, environment), material, REFERENCE)
    covered = image[..., 3] > 0
    np.testing.assert_allclose(image[covered, :3], 1.0, atol=COARSE_TOLERANCE)


@pytest.mark.parametrize(
    "dark",
    [dict(builtin="studio", intensity=0.0), dict(image=npy_uri(np.zeros((16, 32, 3))))],
    ids=["intensity 0", "all-zero map"],
)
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
    assert np.array_equal(
        render(Scene(mesh=lit.mesh, width=16, height=16, environment=environment), material, REFERENCE), plain
    )


def brute_force_specular(radiance: np.ndarray, ndf: np.ndarray, n, t, b, v, f0, terms, side: int) -> np.ndarray:
    """∫ E(l) S(l,v) p(h) (n·l) dω_l at one point by the midpoint rule on a side × side grid over the
    box of the disk where p > 0 (one texel of margin), E the whole map's bilinear interpolant (no
    split, no blocks): h = x t + y b + z n, l = reflect(v, h), dω_l = 4 (h·v) dx dy / z."""
    lum = ndf.sum(axis=-1)
    rows, cols = np.nonzero(lum > 0)
    height, width = lum.shape
    x0, x1 = -1 + 2 * (cols.min() - 1) / width, -1 + 2 * (cols.max() + 2) / width
    y0, y1 = 1 - 2 * (rows.max() + 2) / height, 1 - 2 * (rows.min() - 1) / height
    x, y = np.meshgrid(x0 + (np.arange(side) + 0.5) * (x1 - x0) / side, y0 + (np.arange(side) + 0.5) * (y1 - y0) / side)
    x, y = x.ravel(), y.ravel()
    z = np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0))
    h = x[:, None] * t + y[:, None] * b + z[:, None] * n
    hv = h @ v
    l = 2.0 * hv[:, None] * h - v
    every = lambda a: np.broadcast_to(a, l.shape)  # noqa: E731
    factor = specular_factor(every(n), l, every(v), sample_equirect(radiance, l), f0, terms, every(t), every(b))
    weight = 4.0 * np.maximum(hv, 0.0) / np.maximum(z, 1e-12) * (x1 - x0) * (y1 - y0) / side**2
    return (factor * sample_bilinear(ndf, x, y) * weight[:, None]).sum(axis=0)


SUN_TOLERANCE = 1e-3
"""Measured: within 3e-4 of the brute force at these points (1.3e-3 at worst among 15 more, in
the lobe's tail); the sun as a point light from its texels' centres was 1.2–3.4 % high."""


def test_a_sharp_lobe_that_sees_the_sun_matches_an_independent_quadrature():
    """Sunset, Beckmann m = 0.02 at 256² (the painted NDF's sharpest scale is its texel): points
    whose mirror direction is on the sun, beside it and in the lobe's flank, two views."""
    sunset = builtin_radiance("sunset")
    lum = sunset.sum(axis=-1)
    sun = texel_directions(*sunset.shape[:2])[np.unravel_index(np.argmax(lum), lum.shape)]
    material = material_from_ndf(presets.beckmann(256, 0.02), ka=(0, 0, 0), kd=(0, 0, 0), f0=(0.9, 0.6, 0.5))
    side = normalize(np.cross(sun, [0.0, 1.0, 0.0]))
    up = np.cross(side, sun)
    points = []
    for view_deg, offset, towards in ((80, 0.0, side), (80, 0.01, up), (80, 0.04, side), (150, 0.005, side)):
        v = normalize(np.cos(np.radians(view_deg)) * sun + np.sin(np.radians(view_deg)) * up)
        points.append((normalize(normalize(sun + offset * towards) + v), v))
    n, v = (np.array(a) for a in zip(*points))
    t = axis_tangents(n, np.array([1.0, 0.0, 0.0]))
    b = bitangents(n, t)
    ours = shade_points(n, t, b, v, np.zeros(3), material, REFERENCE, [], Environment(sunset))
    ndf, terms, f0 = material.normalized_ndf().data, REFERENCE.terms(material), np.asarray(material.f0)
    for k in range(len(n)):
        coarse, fine = (brute_force_specular(sunset, ndf, n[k], t[k], b[k], v[k], f0, terms, g) for g in (600, 1200))
        assert np.max(np.abs(coarse - fine) / fine) < 1e-4  # the brute force itself has converged
        assert fine[0] > 100  # the sun is in the lobe
        assert np.max(np.abs(ours[k] - fine) / fine) < SUN_TOLERANCE, (k, ours[k], fine)
