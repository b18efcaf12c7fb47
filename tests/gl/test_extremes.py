"""Numerical extremes (the guards of ndfshade_core/shading.py and ndf/normalize.py): unclamped
float read-back, delta NDFs, Li = 1e6, grazing, and raw float NDFs near float32's range."""

from __future__ import annotations

import io

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material, parse_material
from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.ndf.normalize import MAX_PEAK
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Camera, Light, MeshSpec, Scene

from .scenes import anisotropic_material, common_coverage, sphere_scene

pytestmark = pytest.mark.gl

GL_OPTIONS = [
    RenderOptions(tier="ndf"),
    RenderOptions(tier="vertex"),
    RenderOptions(tier="vertex", vertex_ndf_coords=True),
    RenderOptions(tier="pixel"),
    RenderOptions(tier="pixel", shadowing=False, fresnel=False),
]


def single_texel_material() -> Material:
    """One lit texel of a 512² NDF: normalizes to 65536, above the half-float maximum."""
    ndf = np.zeros((512, 512, 3))
    ndf[255, 256] = 1.0
    material = Material(ndf_image=encode_png16(ndf), kd=(0.1, 0.1, 0.1))
    assert material.normalized_ndf().peak > 65504
    return material


def test_float_read_back_keeps_values_far_above_one():
    scene = sphere_scene(lights=(Light(vector=(0.0, 0.0, 1.0), intensity=1000.0),))
    mesh = build_mesh(scene.mesh)
    material = anisotropic_material()
    image = render(scene, material, RenderOptions(tier="pixel"), mesh)
    reference = render(scene, material, RenderOptions(tier="reference"), mesh)
    both = common_coverage(image, reference)
    assert image[..., :3].max() > 1000.0
    assert np.allclose(image[both, :3], reference[both, :3], rtol=1e-4, atol=1e-3)


@pytest.mark.parametrize("options", GL_OPTIONS, ids=lambda o: f"{o.tier}-{o.vertex_ndf_coords}-{o.fresnel}")
def test_delta_ndf_and_huge_light_stay_finite_and_non_negative(options):
    scene = sphere_scene(
        lights=(
            Light(vector=(0.3, 0.2, 1.0), intensity=1e6),
            Light(type="point", vector=(0.0, 0.0, -3.0), intensity=1e6),
        )
    )
    image = render(scene, single_texel_material(), options)
    assert np.all(np.isfinite(image)) and np.all(image >= 0.0)


@pytest.mark.parametrize("options", GL_OPTIONS, ids=lambda o: f"{o.tier}-{o.vertex_ndf_coords}-{o.fresnel}")
def test_the_delta_peak_is_not_lost(options):
    # A plane facing the camera, lit from the camera: the centre pixel has h = n exactly, so
    # its lookup lands on the lit texel (bilinear weight 1/4 at the texel corner (0, 0)).
    scene = Scene(
        mesh=MeshSpec(builtin="plane", parameters=()),
        lights=(Light(vector=(0.0, 0.0, 1.0), intensity=1e6),),
        width=65,
        height=65,
    )
    material = single_texel_material()
    image = render(scene, material, options)
    assert np.all(np.isfinite(image)) and np.all(image >= 0.0)
    assert image[32, 32, :3].min() > 1e7
    if options.tier == "pixel":
        reference = render(
            scene, material, RenderOptions(tier="reference", shadowing=options.shadowing, fresnel=options.fresnel)
        )
        assert np.allclose(image[32, 32, :3], reference[32, 32, :3], rtol=1e-3)


@pytest.mark.parametrize("options", GL_OPTIONS, ids=lambda o: f"{o.tier}-{o.vertex_ndf_coords}-{o.fresnel}")
def test_grazing_light_and_view_give_no_nan_along_the_silhouette(options):
    # Light perpendicular to the view, skimming the silhouette; the camera close and wide.
    scene = sphere_scene(
        size=96,
        lights=(Light(vector=(1.0, 0.0, 1e-4), intensity=1e6), Light(vector=(-1.0, 1e-3, 0.0), intensity=3.0)),
        camera=Camera(eye=(0.0, 0.0, 1.6), yfov_deg=100.0),
    )
    image = render(scene, anisotropic_material(), options)
    covered = image[..., 3] > 0
    assert covered.any() and not covered.all()
    assert np.all(np.isfinite(image)) and np.all(image >= 0.0)


def npy_bytes(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def float_none_material(peak: float) -> Material:
    """A raw float32 .npy NDF used as is (normalize: none): one texel at `peak` on a dim lobe."""
    ndf = np.full((64, 64, 3), 1e-3, dtype=np.float32)
    ndf[31, 32] = peak
    return Material(ndf_image=npy_bytes(ndf), ndf_normalize="none", ks=(1e6, 1e6, 1e6), kd=(0.1, 0.1, 0.1))


def test_a_none_mode_float_ndf_beyond_the_peak_bound_is_refused_naming_the_field(tmp_path):
    # 3e38 fits float32 as a texel but, as the GL peak uniform times ks·S, would overflow to
    # Inf and then NaN (Inf · 0 outside the lobe)
    material = float_none_material(3e38)
    with pytest.raises(InputError) as error:
        material.normalized_ndf()
    assert error.value.field == "ndf.image" and "normalize: none" in str(error.value)
    (tmp_path / "peak.npy").write_bytes(material.ndf_image)
    document = {"format": "ndfshade.material/1", "ndf": {"image": "peak.npy", "normalize": "none"}}
    with pytest.raises(InputError) as error:
        parse_material(document, base_dir=tmp_path)
    assert error.value.field == "ndf.image"


@pytest.mark.parametrize("options", GL_OPTIONS, ids=lambda o: f"{o.tier}-{o.vertex_ndf_coords}-{o.fresnel}")
def test_the_largest_allowed_none_mode_peak_stays_finite_with_huge_ks_and_light(options):
    material = float_none_material(float(np.float32(MAX_PEAK)))
    assert material.normalized_ndf().peak <= MAX_PEAK
    scene = Scene(
        mesh=MeshSpec(builtin="plane", parameters=()),
        lights=(Light(vector=(0.0, 0.0, 1.0), intensity=1e6), Light(vector=(0.3, 0.0, 1.0), intensity=1e6)),
        width=65,
        height=65,
    )
    image = render(scene, material, options)
    assert np.all(np.isfinite(image)) and np.all(image >= 0.0)
    assert image[32, 32, :3].min() > 1e20  # the huge texel is seen, not flushed
