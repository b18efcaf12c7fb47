"""`infer --image`: the seed's examples rendered in the reference tier on the sphere under two lights,
recovered from the image and re-rendered (docs/model.md, "Paint by example", states these figures)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from ndfshade_core.cli import main
from ndfshade_core.colour import display_values, srgb_to_linear, to_png8
from ndfshade_core.imageio import encode_png8, encode_png16
from ndfshade_core.infer.image import infer_from_image
from ndfshade_core.infer.target import CLIPPED_DISPLAY, Target
from ndfshade_core.material import Material, load_material
from ndfshade_core.metrics import psnr
from ndfshade_core.ndf import presets
from ndfshade_core.ndf.projection import disk_mask
from ndfshade_core.ndf.sampling import bilinear_taps, sample_bilinear
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Camera, Light, MeshSpec, Scene, scene_to_json

SIZE = 32
SCENE = Scene(
    mesh=MeshSpec(parameters=(("subdivisions", 5),)),
    width=64,
    height=64,
    lights=(
        Light(vector=(1.0, 1.0, 1.0), intensity=2.0),
        Light(vector=(-1.0, 0.3, 0.8), color=(0.8, 0.9, 1.0), intensity=1.5),
    ),
)
Y, X = (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)
# The examples' NDFs (ndf.presets) and material fields (examples/make_examples.py), diffuse textures left out
EXAMPLES = {
    "velvet": (presets.velvet(SIZE), dict(kd=(0.6,) * 3, ks=(1.5,) * 3, fresnel=False, tangent_axis=Y)),
    "star": (presets.star(SIZE), dict(kd=(0.6,) * 3, f0=(0.9,) * 3, tangent_axis=Y)),
    "silk": (presets.silk(SIZE), dict(kd=(0.0,) * 3, shadowing=False, fresnel=False, tangent_axis=Y)),
    "brushed-metal": (presets.brushed_metal(SIZE), dict(kd=(0.02,) * 3, f0=(0.91, 0.92, 0.92), tangent_axis=Y)),
    "anisotropic-ggx": (presets.ggx(SIZE, 0.15, 0.35), dict(kd=(0.1,) * 3, f0=(1.0, 0.57, 0.57), tangent_axis=X)),
}
CLEAN_L2 = {"velvet": 0.12, "star": 0.02, "silk": 0.02, "brushed-metal": 0.02, "anisotropic-ggx": 0.02}
"""Measured at the default smoothness: velvet 0.092 (its rim texels, seen only near grazing where G
is small), star 0.0011, silk 0.0057, brushed metal 0.0012, anisotropic GGX 0.0009."""


def _example(name: str) -> tuple[Material, np.ndarray]:
    ndf, fields = EXAMPLES[name]
    material = Material(ndf_image=encode_png16(ndf), **fields)
    return material, render(SCENE, material, RenderOptions(tier="reference"))


def _constrained_l2(material: Material, result) -> float:
    """Relative L2 of the solved texels against the original NDF where the image constrains them."""
    truth = material.normalized_ndf().data
    constrained = np.zeros((SIZE, SIZE), dtype=bool)
    constrained[disk_mask(SIZE, SIZE)] = result.solution.constrained
    return float(np.linalg.norm(result.raw[constrained] - truth[constrained]) / np.linalg.norm(truth[constrained]))


@pytest.mark.parametrize("name", EXAMPLES)
def test_round_trip_reproduces_the_image_and_the_ndf(name: str) -> None:
    material, image = _example(name)
    target = Target(image[..., :3].astype(np.float64), image[..., 3] > 0.5, 0)
    result = infer_from_image(SCENE, material, target, size=SIZE)
    assert result.psnr_db >= 35.0
    assert _constrained_l2(material, result) <= CLEAN_L2[name]
    assert result.disk_fraction > 0.9
    assert result.filled_texels > 0  # the rim the sphere never shows is filled by the prior, and said so
    # the written material is normalized as every NDF, its ks scaled so that ks · p is what was solved
    written = np.asarray(result.material.ks) * result.material.normalized_ndf().data
    assert np.allclose(written, np.asarray(material.ks) * result.raw, atol=1e-4 * written.max())


@pytest.mark.parametrize("name", EXAMPLES)
def test_noise_of_one_percent(name: str) -> None:
    """σ = 1% of the image's peak within the display range (min(peak, 1)); the re-render is compared
    with the noiseless image. Measured: velvet 50.6 dB / L2 0.145, star 49.0 / 0.020, silk 27.6 / 0.008
    (its unshadowed rim amplifies every texel error), brushed metal 35.5 / 0.016, GGX 43.0 / 0.084."""
    material, image = _example(name)
    clean = image[..., :3].astype(np.float64)
    noisy = np.maximum(clean + np.random.default_rng(1).normal(0.0, 0.01 * min(clean.max(), 1.0), clean.shape), 0.0)
    covered = image[..., 3] > 0.5
    result = infer_from_image(SCENE, material, Target(noisy, covered, 0), size=SIZE)
    assert psnr(display_values(result.rerender[covered][:, :3]), display_values(clean[covered])) >= 25.0
    assert _constrained_l2(material, result) <= 0.2


@pytest.mark.parametrize("name", EXAMPLES)
def test_srgb_8_bit_target(name: str) -> None:
    """An 8-bit sRGB PNG written by the test, read as `infer` reads one (clipped pixels left out).
    Measured: velvet 60.1 dB / L2 0.078, star 52.6 / 0.098, silk 33.9 / 0.097, brushed metal 47.5 / 0.008,
    GGX 60.0 / 0.016."""
    material, image = _example(name)
    codes = to_png8(image[..., :3]) / 255.0
    clipped = np.any(codes >= CLIPPED_DISPLAY, axis=-1)
    target = Target(srgb_to_linear(codes), (image[..., 3] > 0.5) & ~clipped, int(clipped.sum()))
    result = infer_from_image(SCENE, material, target, size=SIZE)
    assert result.psnr_db >= 30.0
    assert _constrained_l2(material, result) <= 0.15


def test_bilinear_taps_are_the_lookup() -> None:
    """The system's weights reproduce `sample_bilinear` exactly, at the rim and past it too."""
    image = np.random.default_rng(3).random((7, 9, 3))
    x, y = np.random.default_rng(4).uniform(-1.1, 1.1, (2, 500))
    indices, weights = bilinear_taps(7, 9, x, y)
    assert np.allclose(np.einsum("nk,nkc->nc", weights, image.reshape(-1, 3)[indices]), sample_bilinear(image, x, y))


@pytest.fixture()
def files(tmp_path):
    """The star example's scene, material and raw render (as `render --raw` writes it) on disk."""
    material, image = _example("star")
    (tmp_path / "scene.json").write_text(json.dumps(scene_to_json(SCENE)))
    (tmp_path / "material.json").write_text(json.dumps(material.to_json()))
    np.save(tmp_path / "target.npy", image)
    return tmp_path


def _infer(files, *extra: str) -> int:
    return main(
        ["infer", "--scene", str(files / "scene.json"), "--material", str(files / "material.json"), "--size", "32"]
        + ["--out", str(files / "out.json"), *extra]
    )


def test_cli_writes_a_material_that_re_renders_the_target(files, capsys) -> None:
    assert _infer(files, "--image", str(files / "target.npy"), "--json") == 0
    report = json.loads(capsys.readouterr().out)
    assert report["re-render PSNR (dB, reference tier, used pixels)"] >= 35.0
    assert 0.9 < report["disk fraction constrained"] <= 1.0
    recovered = load_material(files / "out.json")
    again = render(SCENE, recovered, RenderOptions(tier="reference"))
    target = np.load(files / "target.npy")
    assert psnr(display_values(again[..., :3]), display_values(target[..., :3])) >= 35.0


def test_cli_reads_an_srgb_png_and_a_mask(files, capsys) -> None:
    image = np.load(files / "target.npy")
    (files / "target.png").write_bytes(encode_png8(to_png8(image[..., :3])))
    mask = np.zeros((64, 64, 3), dtype=np.uint8)
    mask[:, :40] = 255
    (files / "mask.png").write_bytes(encode_png8(mask))
    assert _infer(files, "--image", str(files / "target.png"), "--mask", str(files / "mask.png"), "--json") == 0
    report = json.loads(capsys.readouterr().out)
    assert report["pixels used"] < int((image[..., 3] > 0.5)[:, :40].sum())  # the mask and the clipped pixels
    assert report["pixels clipped (left out)"] > 0
    assert report["re-render PSNR (dB, reference tier, used pixels)"] >= 30.0


def test_cli_refuses_a_target_of_the_wrong_size(files, capsys) -> None:
    np.save(files / "small.npy", np.zeros((32, 48, 3), dtype=np.float32))
    assert _infer(files, "--image", str(files / "small.npy")) == 2
    assert "image: is 48×32, the scene renders 64×64" in capsys.readouterr().err


def test_cli_refuses_a_mask_that_selects_nothing(files, capsys) -> None:
    (files / "mask.png").write_bytes(encode_png8(np.zeros((64, 64, 3), dtype=np.uint8)))
    assert _infer(files, "--image", str(files / "target.npy"), "--mask", str(files / "mask.png")) == 2
    assert "mask: selects no pixel of the mesh" in capsys.readouterr().err


def test_cli_refuses_an_image_without_highlight(files, capsys) -> None:
    material, _ = _example("star")

    diffuse_only = render(SCENE, replace(material, ks=(0.0, 0.0, 0.0)), RenderOptions(tier="reference"))
    np.save(files / "matte.npy", diffuse_only)
    assert _infer(files, "--image", str(files / "matte.npy")) == 2
    assert "image: has no highlight" in capsys.readouterr().err


def test_masking_derived_from_the_ndf_is_solved_for_too() -> None:
    """With `"shadowing": "ndf"` G depends on p; the repeated solve still reproduces the image
    (measured: 46.0 dB and L2 0.015 for the anisotropic GGX; one round alone, G from the given
    material's NDF, a flat 32² disk here: 26.2 dB and 0.19)."""
    ndf, fields = EXAMPLES["anisotropic-ggx"]
    material = Material(ndf_image=encode_png16(ndf), masking="ndf", **fields)
    image = render(SCENE, material, RenderOptions(tier="reference"))
    start = replace(material, ndf_image=encode_png16(np.ones((SIZE, SIZE, 3))))
    result = infer_from_image(
        SCENE, start, Target(image[..., :3].astype(np.float64), image[..., 3] > 0.5, 0), size=SIZE
    )
    assert result.psnr_db >= 35.0
    assert _constrained_l2(material, result) <= 0.05


def test_cli_reads_openexr(files, capsys) -> None:
    """A float OpenEXR target (what other tools write) is read as linear radiance, all its pixels used."""
    from .test_environment_load import exr_bytes

    image = np.load(files / "target.npy")
    (files / "target.exr").write_bytes(exr_bytes(np.ascontiguousarray(image[..., :3], dtype=np.float32)))
    assert _infer(files, "--image", str(files / "target.exr"), "--json") == 0
    report = json.loads(capsys.readouterr().out)
    assert report["pixels clipped (left out)"] == 0
    assert report["re-render PSNR (dB, reference tier, used pixels)"] >= 35.0


FAR = replace(
    SCENE,
    mesh=MeshSpec(parameters=(("subdivisions", 6),)),
    camera=Camera(eye=(0.0, 0.0, 100.0), yfov_deg=2.0 * math.degrees(math.atan(1.25 / 100.0))),
)
"""The sphere from 100 radii away (nearly orthographic), filling 80% of the 64² image: a 'photo' of it."""


@pytest.mark.parametrize("name, floor_db, l2", [("anisotropic-ggx", 45.0, 0.1), ("star", 38.0, 0.06)])
def test_a_photographed_sphere_needs_only_its_circle(name: str, floor_db: float, l2: float) -> None:
    """Measured: anisotropic GGX 48.3 dB / L2 0.073, star 41.2 / 0.038 (the photo's perspective and the
    mesh's facets are what the orthographic unit sphere of `photo` leaves out)."""
    material, _ = _example(name)
    image = render(FAR, material, RenderOptions(tier="reference"))
    target = Target(image[..., :3].astype(np.float64), np.ones((64, 64), dtype=bool), 0)
    result = infer_from_image(Scene(lights=SCENE.lights), material, target, size=SIZE, sphere=(32.0, 32.0, 25.6))
    assert result.psnr_db >= floor_db
    assert _constrained_l2(material, result) <= l2


def test_cli_takes_a_photo_of_any_size_with_its_circle(files, capsys) -> None:
    material, _ = _example("star")
    photo = render(replace(FAR, width=80, height=64), material, RenderOptions(tier="reference"))
    (files / "photo.png").write_bytes(encode_png8(to_png8(photo[..., :3])))
    assert _infer(files, "--image", str(files / "photo.png"), "--sphere", "40,32,25.6", "--json") == 0
    assert json.loads(capsys.readouterr().out)["re-render PSNR (dB, reference tier, used pixels)"] >= 30.0
    assert _infer(files, "--image", str(files / "photo.png"), "--sphere", "40,32") == 2
    assert "--sphere: must be CX,CY,R" in capsys.readouterr().err


class _Stop(Exception):
    """Raised by a progress callback to stop the solve."""


def test_the_solve_reports_each_step_and_a_raising_callback_stops_it() -> None:
    material, image = _example("star")
    target = Target(image[..., :3].astype(np.float64), image[..., 3] > 0.5, 0)
    heard: list[tuple[float, str]] = []
    infer_from_image(SCENE, material, target, size=SIZE, progress=lambda f, phrase: heard.append((f, phrase)))
    fractions, phrases = [f for f, _ in heard], [p for _, p in heard]
    assert fractions == sorted(fractions) and 0.0 <= fractions[0] and fractions[-1] < 1.0
    assert phrases[0] == "building the linear system" and phrases[-1].startswith("re-rendering")
    assert {"solving channel 1 of 3, active-set round 1", "solving channel 3 of 3, active-set round 1"} <= set(phrases)

    def stop_at_the_second_channel(fraction: float, phrase: str) -> None:
        if phrase.startswith("solving channel 2"):
            raise _Stop

    with pytest.raises(_Stop):
        infer_from_image(SCENE, material, target, size=SIZE, progress=stop_at_the_second_channel)
