"""The display pass (static/shaders/display.glsl on GL): every tone map turns any float image
into 8-bit display values; `linear` is exactly the clip-and-encode transform the measurements
use, and Khronos PBR Neutral keeps colours below its knee and rolls off smoothly above it."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from PIL import Image

from ndfshade_core.cli import main
from ndfshade_core.colour import srgb_to_linear, to_png8
from ndfshade_core.errors import InputError
from ndfshade_core.render.display import TONE_MAPS, display_pass_sources
from ndfshade_core.render.gl_display import display_pixels
from ndfshade_core.render.thumbnails import render_thumbnail

from .scenes import anisotropic_material

pytestmark = pytest.mark.gl
GREY_RAMP = np.concatenate([np.linspace(0.0, 1.0, 256), np.geomspace(1.0, 1e4, 256)[1:]]).astype(np.float32)


def grey(values: np.ndarray) -> np.ndarray:
    return np.repeat(values[None, :, None], 3, axis=2)


def test_linear_is_the_clip_and_encode_transform_of_the_measurements(gl_context):
    rng = np.random.default_rng(7)
    image = rng.exponential(0.6, size=(23, 41, 4)).astype(np.float32)
    for exposure in (0.0, -1.5, 2.0):
        assert np.array_equal(display_pixels(image, exposure, "linear"), to_png8(image[..., :3], exposure))


def test_rows_stay_in_order_and_alpha_is_ignored(gl_context):
    image = np.zeros((3, 2, 4), dtype=np.float32)
    image[0, :, 0] = 1.0  # top row red
    image[2, 1, 2] = 1.0  # bottom right blue
    image[..., 3] = np.arange(6).reshape(3, 2)
    out = display_pixels(image, 0.0, "linear")
    assert out[0, :, 0].tolist() == [255, 255] and out[1:, :, 0].max() == 0
    assert out[2, 1].tolist() == [0, 0, 255]


def test_neutral_keeps_colours_below_its_knee_and_never_clips_above_it(gl_context):
    shown = display_pixels(grey(GREY_RAMP), 0.0, "neutral")[0, :, 0].astype(int)
    assert np.all(np.diff(shown) >= 0), "monotone"
    decoded = srgb_to_linear(shown / 255.0)
    below = (GREY_RAMP >= 0.08) & (GREY_RAMP < 0.76)
    # identity but for the toe's 0.04 offset, within 8-bit quantization
    assert np.allclose(decoded[below], GREY_RAMP[below] - 0.04, atol=0.004)
    linear = display_pixels(grey(GREY_RAMP), 0.0, "linear")[0, :, 0].astype(int)
    assert np.sum(linear == 255) > 250  # the plain transform clips everything above 1
    above = (GREY_RAMP > 0.76) & (GREY_RAMP < 8.0)
    steps = np.diff(shown[above])
    assert np.all((steps >= 0) & (steps <= 1)), "a smooth shoulder: every code value in turn, no jumps"
    assert shown[GREY_RAMP >= 1.0][0] <= 241 and shown[above].max() < 255, "1.0 is not white; 8.0 is not yet"
    # hue is kept where the shoulder compresses: a saturated orange stays orange, not white
    orange = display_pixels(np.array([[[6.0, 2.0, 0.3]]], dtype=np.float32), 0.0, "neutral")[0, 0]
    assert orange[0] > orange[1] > orange[2] and orange[0] < 255


@pytest.mark.parametrize("tone_map", TONE_MAPS)
def test_every_operator_is_monotone_and_bounded(gl_context, tone_map):
    shown = display_pixels(grey(GREY_RAMP), 0.0, tone_map)[0, :, 0].astype(int)
    assert shown[0] == 0 and np.all(np.diff(shown) >= 0) and shown[-1] >= 250, shown[::32]
    # exposure is applied before the tone map: +1 stop of x equals x doubled
    doubled = display_pixels(grey(GREY_RAMP[:256] * 2), 0.0, tone_map)
    assert np.array_equal(display_pixels(grey(GREY_RAMP[:256]), 1.0, tone_map), doubled)


def test_an_unknown_tone_map_names_the_field():
    with pytest.raises(InputError) as caught:
        display_pass_sources("filmic")
    assert caught.value.field == "tone_map"


def test_thumbnails_and_cli_use_the_tone_map(tmp_path, repo_root, capsys):
    neutral = np.asarray(Image.open(io.BytesIO(render_thumbnail(anisotropic_material(), size=40))))
    clipped = np.asarray(Image.open(io.BytesIO(render_thumbnail(anisotropic_material(), size=40, tone_map="linear"))))
    assert neutral.shape == clipped.shape == (40, 40, 3) and not np.array_equal(neutral, clipped)
    scene = json.loads((repo_root / "examples" / "ggx" / "scene.json").read_text())
    scene.update(width=24, height=20, mesh={"builtin": "sphere", "subdivisions": 3})
    scene_path = tmp_path / "scene.json"
    scene_path.write_text(json.dumps(scene))
    material = str(repo_root / "examples" / "ggx" / "material.json")
    outputs = {}
    for tone_map in ("neutral", "agx"):
        out = tmp_path / f"{tone_map}.png"
        assert (
            main(
                [
                    "render",
                    "--scene",
                    str(scene_path),
                    "--material",
                    material,
                    "--tone-map",
                    tone_map,
                    "--out",
                    str(out),
                    "--raw",
                    str(tmp_path / "raw.npy"),
                ]
            )
            == 0
        )
        outputs[tone_map] = np.asarray(Image.open(out))
    raw = np.load(tmp_path / "raw.npy")
    assert np.array_equal(outputs["agx"], display_pixels(raw, scene.get("exposure", 0.0), "agx"))
    assert np.array_equal(outputs["neutral"], display_pixels(raw, scene.get("exposure", 0.0), "neutral"))
    with pytest.raises(SystemExit):
        main(["render", "--scene", str(scene_path), "--material", material, "--tone-map", "filmic", "--out", "x.png"])
    assert "--tone-map" in capsys.readouterr().err
