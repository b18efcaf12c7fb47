"""`"shadowing": "ndf"`: G = G1(l) G1(v) from the painted NDF's own G1 table, in the float64
reference (shading.py) and the GL tiers (model.glsl, the table as a uniform array, or for an
anisotropic NDF by azimuth as an R32F texture); the default V-groove images and content ids unchanged."""

from __future__ import annotations

import io
from dataclasses import fields, replace

import numpy as np
import pytest

from ndfshade_core import shading
from ndfshade_core.analysis.fit import Fit, fitted_bitmap
from ndfshade_core.colour import display_values
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material, parse_material
from ndfshade_core.metrics import psnr
from ndfshade_core.ndf.masking import g1_table, smith_beckmann_g1
from ndfshade_core.ndf.normalize import normalize_ndf
from ndfshade_core.ndf.presets import PRESETS, beckmann
from ndfshade_core.ndf.projection import pixel_centres
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.shaders import variant_for
from ndfshade_core.scene import Light, Scene
from ndfshade_core.shading import MASKING_ANGLES_DEG

from .scenes import common_coverage, sphere_scene

pytestmark = pytest.mark.gl

# GL against the reference with the table by azimuth, per tier. Measured: pixel 94.2 dB, vertex 62.6 dB
# (axis tangents) and 63.6 dB (UV tangents); a shader reading only the φ = 0 column gave 52.8 / 52.6 dB,
# the vertex tier's G1 from the axis frame where the material asks for UV tangents 57.8 dB.
AZIMUTH_AGREEMENT_DB = {"pixel": 80.0, "vertex": 60.0}
GRAZING = (Light(vector=(1.0, 0.1, 0.15), intensity=3.0), Light(vector=(-0.3, 0.5, 1.0), intensity=1.0))


def material(preset: str = "beckmann", **fields) -> Material:
    return Material(ndf_image=encode_png16(PRESETS[preset](128)), kd=(0.05, 0.05, 0.05), f0=(0.9, 0.6, 0.3), **fields)


def test_the_table_of_a_painted_beckmann_ndf_is_smiths_closed_form():
    for alpha in (0.2, 0.3, 0.5):
        table = g1_table(normalize_ndf(beckmann(256, alpha), "luminance").data)
        expected = smith_beckmann_g1(MASKING_ANGLES_DEG[:81], alpha)
        error = np.max(np.abs(table[:81] / expected - 1))
        print(f"\nBeckmann α = {alpha}: derived G1 table vs Smith, θ ≤ 80°: max relative error {error:.2e}")
        assert error < 0.01
        assert table[90] < 1e-12 and abs(table[0] - 1) < 1e-3


def test_shadowing_parses_as_a_mode_and_keeps_the_content_ids_of_booleans():
    base = material().to_json()
    for value, mode in (
        (True, (True, "vgroove")),
        ("vgroove", (True, "vgroove")),
        ("ndf", (True, "ndf")),
        (False, (False, "vgroove")),
        ("none", (False, "vgroove")),
    ):
        parsed = parse_material({**base, "shadowing": value})
        assert (parsed.shadowing, parsed.masking) == mode
    assert parse_material({**base, "shadowing": "vgroove"}).content_id() == parse_material(base).content_id()
    ndf = parse_material({**base, "shadowing": "ndf"})
    assert ndf.to_json()["shadowing"] == "ndf" and ndf.content_id() != parse_material(base).content_id()
    from ndfshade_core.errors import InputError

    with pytest.raises(InputError) as refused:
        parse_material({**base, "shadowing": "smith"})
    assert refused.value.field == "shadowing"


@pytest.mark.parametrize("tier", ["pixel", "vertex"])
def test_gl_tiers_follow_the_reference_with_ndf_masking(tier):
    scene = sphere_scene(96, subdivisions=5, lights=GRAZING)
    masked = replace(material("ggx"), masking="ndf")
    assert variant_for(scene, masked, RenderOptions(tier=tier)).define_block().count("SHADOWING_NDF") == 1
    reference = render(scene, masked, RenderOptions(tier="reference"))
    image = render(scene, masked, RenderOptions(tier=tier))
    both = common_coverage(image, reference)
    agreement = psnr(display_values(image[both][..., :3]), display_values(reference[both][..., :3]))
    vgroove = render(scene, material("ggx"), RenderOptions(tier="reference"))
    difference = psnr(display_values(vgroove[both][..., :3]), display_values(reference[both][..., :3]))
    print(
        f"\n{tier} vs reference with shadowing ndf: {agreement:.1f} dB; "
        f"ndf vs V-groove masking (reference): {difference:.1f} dB"
    )
    assert agreement >= 60.0
    assert difference < agreement - 15.0, "the masking must change the image"


def test_the_default_vgroove_image_is_unchanged():
    scene = sphere_scene(48, lights=GRAZING)
    plain = material()
    for tier in ("pixel", "reference"):
        explicit = render(scene, replace(plain, masking="vgroove"), RenderOptions(tier=tier))
        np.testing.assert_array_equal(render(scene, plain, RenderOptions(tier=tier)), explicit)
    assert "SHADOWING_NDF" not in variant_for(scene, plain, RenderOptions()).define_block()


class ThetaOnlyMasking(RenderOptions):
    """The renders' options with the anisotropic NDF's G1 table replaced by the isotropic one
    (by θ only, the mean over azimuths, `g1_table`): what G was before the table by azimuth."""

    def terms(self, material: Material):
        return replace(super().terms(material), masking=tuple(g1_table(material.normalized_ndf().data)))


def anisotropic_masked(**fields) -> Material:
    """A rough rotated anisotropic Beckmann lobe (αx 0.7, αy 0.15, axes at 30° from t) with NDF masking."""
    bitmap = fitted_bitmap(Fit("beckmann", 0.7, 0.15, 30.0, 0.0), 96, 96)
    return Material(ndf_image=encode_png16(bitmap), kd=(0.05, 0.05, 0.05), f0=(0.9, 0.6, 0.3), masking="ndf", **fields)


@pytest.mark.parametrize("tier, tangents", [("pixel", "axis"), ("vertex", "axis"), ("vertex", "uv")])
def test_gl_tiers_follow_the_reference_with_masking_by_azimuth(tier, tangents):
    """The vertex tier's G1 reads the azimuth in its per-vertex frame: from the axis, or the mesh's UV tangents."""
    scene = sphere_scene(64, subdivisions=5, lights=GRAZING)
    masked = anisotropic_masked(tangent_source=tangents)
    assert shading.masking_by_azimuth(masked.masking_table())
    block = variant_for(scene, masked, RenderOptions(tier=tier)).define_block()
    assert "#define SHADOWING_NDF 1\n#define MASKING_BY_AZIMUTH 1\n" in block
    reference = render(scene, masked, RenderOptions(tier="reference"))
    image = render(scene, masked, RenderOptions(tier=tier))
    both = common_coverage(image, reference)
    agreement = psnr(display_values(image[both][..., :3]), display_values(reference[both][..., :3]))
    theta_only = render(scene, masked, ThetaOnlyMasking(tier="reference"))
    difference = psnr(display_values(theta_only[both][..., :3]), display_values(reference[both][..., :3]))
    print(
        f"\n{tier} ({tangents} tangents) vs reference, G1 table by azimuth: {agreement:.1f} dB; "
        "the table by θ only vs by azimuth "
        f"(reference): {difference:.1f} dB"
    )
    assert agreement >= AZIMUTH_AGREEMENT_DB[tier]
    assert difference < AZIMUTH_AGREEMENT_DB[tier] - 10.0, "dropping the azimuth must fail the bound"


def off_centre_material(tilt_deg: float = 30.0, **fields) -> Material:
    """The review's NDF of issue 28: a Gaussian lobe (σ 0.05, 128²) around the h tilted `tilt_deg` from n
    towards t, whose mean normal is not n; float32 .npy (as 16-bit PNG its tail quantizes to 0 and the old
    G1 table peaked at 1e10, not 6e21), NDF masking, tangent axis (0, 0, −1)."""
    x, y = pixel_centres(128, 128)
    lobe = np.exp(-((x - np.sin(np.radians(tilt_deg))) ** 2 + y**2) / (2.0 * 0.05**2))
    buffer = io.BytesIO()
    np.save(buffer, np.repeat(lobe[..., None], 3, axis=2).astype(np.float32))
    return Material(ndf_image=buffer.getvalue(), masking="ndf", tangent_axis=(0.0, 0.0, -1.0), **fields)


def bad_pixels(image: np.ndarray) -> int:
    """Pixels with a NaN, Inf or negative channel."""
    rgb = image[..., :3]
    return int(np.sum(~np.all(np.isfinite(rgb) & (rgb >= 0.0), axis=-1)))


@pytest.mark.parametrize("tier", ["pixel", "vertex"])
def test_an_off_centre_ndf_with_huge_grazing_light_gives_no_nan(tier):
    """The review's scene (256² sphere, light (0, 0.03, 1) at 1e6) and a second light (0.06, 0, 1):
    before Smith's G1, G1(l) G1(v) Li overflowed float32 on the silhouette (G1 up to 6e21) and
    Inf × p(h) = 0 gave NaN: 6 pixels in the pixel tier, 2 in the vertex tier (llvmpipe)."""
    scene = Scene(lights=(Light(vector=(0.0, 0.03, 1.0), intensity=1e6), Light(vector=(0.06, 0.0, 1.0), intensity=1e6)))
    material = off_centre_material()
    assert shading.masking_by_azimuth(material.masking_table())
    image = render(scene, material, RenderOptions(tier=tier))
    assert (image[..., 3] > 0).sum() > 10000
    assert bad_pixels(image) == 0


FOREIGN_G1 = 1e20  # G1(l) G1(v) = 1e40 is Inf in float32


class ForeignTable(Material):
    """A material whose G1 table holds FOREIGN_G1 everywhere (in the shape of its own table): a table
    made elsewhere, as three.js's options.masking takes an /api/masking answer of any server."""

    def masking_table(self):
        own = super().masking_table()
        if shading.masking_by_azimuth(own):
            return tuple(tuple(FOREIGN_G1 for _ in row) for row in own)
        return (FOREIGN_G1,) * len(own)


@pytest.mark.parametrize("table", ["by-theta", "by-azimuth"])
@pytest.mark.parametrize("tier", ["pixel", "vertex", "reference"])
def test_a_g1_table_above_one_reads_as_one(tier, table):
    """The table's values are clamped to [0, 1] as read (shading.ndf_masking, model.glsl ndfMasking and
    ndfMaskingByAzimuth): a table of 1e20 renders as G = 1, the image without shadowing; unclamped, G was
    Inf in float32 and every lit pixel Inf or NaN. (The NDF by azimuth, tilted 25°, is this test's own:
    the renderer caches that table's texture by NDF.)"""
    base = material(masking="ndf") if table == "by-theta" else off_centre_material(25.0)
    foreign = ForeignTable(**{f.name: getattr(base, f.name) for f in fields(Material)})
    assert shading.masking_by_azimuth(foreign.masking_table()) == (table == "by-azimuth")
    scene = sphere_scene(64, lights=GRAZING)
    image = render(scene, foreign, RenderOptions(tier=tier))
    unshadowed = render(scene, base, RenderOptions(tier=tier, shadowing=False))
    assert bad_pixels(image) == 0
    np.testing.assert_allclose(image, unshadowed, rtol=1e-5, atol=1e-6 * unshadowed.max())
