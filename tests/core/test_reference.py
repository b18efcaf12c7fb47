"""The reference tier against an independent evaluation, and its geometric behaviour."""

import itertools

import numpy as np
import pytest

from ndfshade_core.colour import display_values
from ndfshade_core.metrics import psnr
from ndfshade_core.ndf import presets
from ndfshade_core.ndf.projection import pixel_centres
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Light, MeshSpec, Scene

from .helpers import material_from_ndf, sphere_scene
from .oracle import render_sphere, srgb

REFERENCE = RenderOptions(tier="reference")


def skewed(ndf: np.ndarray) -> np.ndarray:
    """`ndf` times (1 + 0.5x + 0.35y): mirror-symmetric in neither axis, so a flipped row or
    column, or b = t × n, changes the image."""
    x, y = pixel_centres(*ndf.shape[:2])
    return ndf * (1.0 + 0.5 * x + 0.35 * y)[..., None]


METAL, MIXED = (1.0, 0.57, 0.57), (0.95, 0.6, 0.04)  # MIXED: Fresnel's shape shows in blue
FRONT, BACK = (1.0, 1.0, 1.0), (-1.0, 0.3, -0.6)  # BACK: h·v ≈ 0.3, where Schlick's exponent matters


@pytest.mark.parametrize(
    "size,ndf,f0,light",
    [
        (256, presets.beckmann(256, 0.2, 0.2), METAL, FRONT),
        (128, presets.beckmann(256, 0.15, 0.45), METAL, FRONT),
        (128, skewed(presets.beckmann(256, 0.15, 0.45)), MIXED, FRONT),
        (128, skewed(presets.beckmann(256, 0.3, 0.5)), MIXED, BACK),
    ],
    ids=["round", "anisotropic", "asymmetric", "asymmetric-back-light"],
)
def test_matches_an_independent_evaluation(size, ndf, f0, light):
    material = material_from_ndf(ndf, ka=(0.01, 0.01, 0.01), kd=(0.3, 0.2, 0.1), f0=f0, tangent_axis=(0.0, 1.0, 0.0))
    image = render(sphere_scene(size, 6, direction=light, intensity=2.0), material, REFERENCE)
    expected, hit = render_sphere(
        material.normalized_ndf().data, size, light, 2.0, material.ka, material.kd, material.ks, material.f0
    )
    ours = display_values(image[..., :3])
    assert psnr(ours, srgb(expected)) >= 45.0
    both = hit & (image[..., 3] > 0)
    assert psnr(ours[both], srgb(expected)[both]) >= 70.0  # only tessellation differs
    # linear radiance, unclipped: the highlight cores above 1 count too
    relative = np.abs(image[..., :3][both] - expected[both]) / np.maximum(expected[both], 1e-3 * expected.max())
    assert np.median(relative) <= 1e-3 and np.percentile(relative, 90) <= 1e-2


def test_brightest_specular_pixel_is_where_h_equals_n():
    size, light = 128, np.array([0.6, 0.5, 1.0])
    material = material_from_ndf(presets.beckmann(256, 0.04), kd=(0, 0, 0), fresnel=False, shadowing=False)
    scene = sphere_scene(size, 6, direction=light, intensity=1.0)
    luminance = render(scene, material, REFERENCE)[..., :3].sum(axis=-1)
    row, col = np.unravel_index(np.argmax(luminance), luminance.shape)
    # the point whose normal bisects l and v: iterate n = normalize(l̂ + v̂(n)) on the unit sphere
    eye, l = np.array(scene.camera.eye), light / np.linalg.norm(light)
    n = l.copy()
    for _ in range(50):
        v = (eye - n) / np.linalg.norm(eye - n)
        n = (l + v) / np.linalg.norm(l + v)
    d = n - eye
    tan_half = np.tan(np.radians(scene.camera.yfov_deg) / 2)
    expected_col = (d[0] / -d[2] / tan_half + 1) / 2 * size - 0.5
    expected_row = (1 - d[1] / -d[2] / tan_half) / 2 * size - 0.5
    assert abs(col - expected_col) <= 2 and abs(row - expected_row) <= 2


def test_mirroring_the_light_mirrors_the_image():
    material = material_from_ndf(presets.beckmann(128, 0.2), kd=(0.2, 0.3, 0.4))
    left = render(sphere_scene(64, 4, direction=(-1, 0.3, 1)), material, REFERENCE)
    right = render(sphere_scene(64, 4, direction=(1, 0.3, 1)), material, REFERENCE)
    np.testing.assert_allclose(left, right[:, ::-1], atol=1e-5)


def highlight_spread(image: np.ndarray) -> tuple[float, float]:
    """Standard deviation of the highlight's luminance along columns and rows."""
    weight = image[..., :3].sum(-1)
    weight = np.where(weight > 0.5 * weight.max(), weight, 0.0)
    rows, cols = np.indices(weight.shape)
    total = weight.sum()
    mr, mc = (weight * rows).sum() / total, (weight * cols).sum() / total
    return (np.sqrt((weight * (cols - mc) ** 2).sum() / total), np.sqrt((weight * (rows - mr) ** 2).sum() / total))


@pytest.mark.parametrize("axis,wide", [((1.0, 0.0, 0.0), "x"), ((0.0, 1.0, 0.0), "y")])
def test_anisotropic_highlight_stretches_along_the_tangent(axis, wide):
    # mx (along t) wide, my (along b) narrow: the highlight spreads along t on screen
    material = material_from_ndf(presets.beckmann(256, 0.35, 0.05), kd=(0, 0, 0), tangent_axis=axis)
    image = render(sphere_scene(96, 5, direction=(0, 0, 1), intensity=1.0), material, REFERENCE)
    spread_x, spread_y = highlight_spread(image)
    assert (spread_x > 2.5 * spread_y) if wide == "x" else (spread_y > 2.5 * spread_x)


def test_row_zero_is_the_top():
    material = material_from_ndf(presets.beckmann(128, 0.2), kd=(0, 0, 0))
    image = render(sphere_scene(64, 4, direction=(0, 1, 0.4)), material, REFERENCE)
    luminance = image[..., :3].sum(-1)
    assert luminance[:32].sum() > 20 * luminance[32:].sum()


def single_texel(size=512):
    raw = np.zeros((size, size, 3))
    raw[size // 2 - 1, size // 2] = 1.0
    return raw


def outer_ring(size=128):
    x, y = pixel_centres(size, size)
    r = np.sqrt(x * x + y * y)
    return np.repeat(((r <= 1) & (r > 1 - 2.0 / size)).astype(float)[..., None], 3, axis=2)


@pytest.mark.parametrize(
    "ndf,direction,intensity,f0,shadowing,fresnel,tier",
    [
        (ndf, d, li, f0, g, f, tier)
        for (ndf, d, li), f0, (g, f), tier in itertools.product(
            [
                (single_texel(), (0.2, 0.1, 1.0), 1e6),
                (outer_ring(), (1.0, 0.0, 1e-4), 1e6),
                (presets.beckmann(64, 0.1), (0.0, 1.0, 1e-9), 1e6),
                (presets.beckmann(64, 0.1), (-1.0, 0.0, -0.1), 1.0),
            ],
            [(0.0, 0.0, 0.0), (1.0, 1.0, 1.0)],
            [(True, True), (False, True), (True, False), (False, False)],
            ["reference"],
        )
    ],
)
def test_extreme_scenes_are_finite_and_non_negative(ndf, direction, intensity, f0, shadowing, fresnel, tier):
    material = material_from_ndf(ndf, f0=f0, shadowing=shadowing, fresnel=fresnel)
    image = render(sphere_scene(48, 3, direction=direction, intensity=intensity), material, RenderOptions(tier=tier))
    assert np.all(np.isfinite(image)) and np.all(image >= 0)


def test_light_at_zero_intensity_leaves_ambient_only():
    material = material_from_ndf(presets.beckmann(64, 0.3), ka=(0.1, 0.2, 0.3))
    image = render(sphere_scene(32, 3, intensity=0.0), material, REFERENCE)
    covered = image[..., 3] > 0
    np.testing.assert_allclose(image[covered, :3], np.broadcast_to([0.1, 0.2, 0.3], (int(covered.sum()), 3)), rtol=1e-6)


def test_background_and_coverage():
    material = material_from_ndf(presets.beckmann(64, 0.3))
    scene = Scene(mesh=MeshSpec(parameters=(("subdivisions", 3),)), width=40, height=30, background=(0.2, 0.4, 0.6))
    image = render(scene, material, REFERENCE)
    assert image.shape == (30, 40, 4) and image.dtype == np.float32
    np.testing.assert_allclose(image[0, 0], [0.2, 0.4, 0.6, 0.0])
    assert image[15, 20, 3] == 1.0


def test_diffuse_texture_is_looked_up_by_uv():
    from ndfshade_core.imageio import encode_png8

    texture = np.zeros((2, 8, 3), dtype=np.uint8)
    texture[:, :4] = (255, 0, 0)  # left half red
    texture[:, 4:] = (0, 255, 0)  # right half green
    material = material_from_ndf(
        presets.beckmann(64, 0.3), kd=(1, 1, 1), ks=(0, 0, 0), diffuse_texture=encode_png8(texture)
    )
    scene = Scene(
        mesh=MeshSpec(builtin="plane", parameters=()),
        lights=(Light(vector=(0, 0, 1), intensity=3.0),),
        width=32,
        height=32,
    )
    image = render(scene, material, REFERENCE)
    left, right = image[16, 10, :3], image[16, 21, :3]  # u ≈ 0.3 and 0.7
    assert left[0] > 10 * left[1] and right[1] > 10 * right[0]
