"""JPEG diffuse textures: accepted as data URIs and paths, kept as they came, decoded under the pixel limit."""

from __future__ import annotations

import base64
import io
import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from ndfshade_core.errors import InputError
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material, load_material, parse_material
from ndfshade_core.ndf import presets
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Light, MeshSpec, Scene


def jpeg(pixels: np.ndarray, **options) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="JPEG", quality=95, **options)
    return buffer.getvalue()


def halves(height: int = 16, width: int = 32) -> np.ndarray:
    """Left half red, right half green (8-bit sRGB)."""
    pixels = np.zeros((height, width, 3), np.uint8)
    pixels[:, : width // 2] = (255, 0, 0)
    pixels[:, width // 2 :] = (0, 255, 0)
    return pixels


def uri(data: bytes, media: str = "image/jpeg") -> str:
    return f"data:{media};base64," + base64.b64encode(data).decode()


def document(**fields) -> dict:
    return {**Material(ndf_image=encode_png16(presets.beckmann(16, 0.3))).to_json(), **fields}


def test_jpeg_data_uri_is_kept_and_decoded_to_linear() -> None:
    data = jpeg(halves())
    material = parse_material(document(diffuse_texture=uri(data), kd=[1, 1, 1]))
    assert material.diffuse_texture == data
    assert material.to_json()["diffuse_texture"] == uri(data)  # stored as it came
    assert parse_material(material.to_json()).content_id() == material.content_id()
    linear = material.diffuse_texture_linear()
    assert linear.shape == (16, 32, 3)
    np.testing.assert_allclose(linear[8, 4], [1, 0, 0], atol=0.02)  # sRGB decoded: 255 → 1
    np.testing.assert_allclose(linear[8, 28], [0, 1, 0], atol=0.02)


def test_jpeg_texture_is_looked_up_by_uv() -> None:
    material = parse_material(document(diffuse_texture=uri(jpeg(halves(2, 8))), kd=[1, 1, 1], ks=[0, 0, 0]))
    scene = Scene(
        mesh=MeshSpec(builtin="plane", parameters=()),
        lights=(Light(vector=(0, 0, 1), intensity=3.0),),
        width=32,
        height=32,
    )
    image = render(scene, material, RenderOptions(tier="reference"))
    left, right = image[16, 10, :3], image[16, 21, :3]
    assert left[0] > 10 * left[1] and right[1] > 10 * right[0]


def test_greyscale_and_cmyk_jpegs_become_rgb() -> None:
    grey = parse_material(document(diffuse_texture=uri(jpeg(np.full((8, 8), 128, np.uint8)))))
    assert grey.diffuse_texture_linear().shape == (8, 8, 3)
    buffer = io.BytesIO()
    Image.new("CMYK", (8, 8), (0, 255, 255, 0)).save(buffer, format="JPEG")
    cmyk = parse_material(document(diffuse_texture=uri(buffer.getvalue()))).diffuse_texture_linear()
    assert cmyk[4, 4, 0] > 0.8 and cmyk[4, 4, 1:].max() < 0.1  # red stays red


def test_pixel_limit_is_checked_from_the_header() -> None:
    with pytest.raises(InputError, match="JPEG image is 100×60 = 6000 pixels, above the limit of 5000") as caught:
        parse_material(document(diffuse_texture=uri(jpeg(np.zeros((60, 100, 3), np.uint8)))), max_pixels=5000)
    assert caught.value.field == "diffuse_texture"


@pytest.mark.parametrize(
    "value, message",
    [
        (uri(jpeg(halves()))[:-200], "JPEG could not be decoded"),  # truncated
        (uri(b"\xff\xd8\xff" + b"\0" * 64), "JPEG could not be decoded"),  # garbage
        (uri(encode_png16(np.ones((4, 4)))), "does not hold a JPEG image"),  # PNG posing as JPEG
        (uri(jpeg(halves()), "image/jpg"), "only data:image/png;base64, or data:image/jpeg;base64, URIs"),
    ],
)
def test_broken_jpegs_are_refused_naming_the_field(value: str, message: str) -> None:
    with pytest.raises(InputError, match=message) as caught:
        parse_material(document(diffuse_texture=value))
    assert caught.value.field == "diffuse_texture"


def test_ndf_images_stay_png_only() -> None:
    with pytest.raises(InputError) as caught:
        parse_material(document(ndf={"image": uri(jpeg(halves()))}))
    assert caught.value.field == "ndf.image"


def test_jpg_path_in_a_material_file(tmp_path) -> None:
    (tmp_path / "wood.jpg").write_bytes(jpeg(halves()))
    (tmp_path / "m.json").write_text(json.dumps(document(diffuse_texture="wood.jpg")))
    material = load_material(tmp_path / "m.json")
    assert material.to_json()["diffuse_texture"].startswith("data:image/jpeg;base64,")
    assert material.diffuse_texture_linear().shape == (16, 32, 3)


def test_cli_renders_a_material_with_a_jpg_texture(tmp_path) -> None:
    (tmp_path / "halves.jpg").write_bytes(jpeg(halves(2, 8)))
    (tmp_path / "m.json").write_text(json.dumps(document(diffuse_texture="halves.jpg", kd=[1, 1, 1], ks=[0, 0, 0])))
    (tmp_path / "s.json").write_text(
        json.dumps(
            {
                "mesh": {"builtin": "plane"},
                "width": 32,
                "height": 32,
                "lights": [{"direction": [0, 0, 1], "intensity": 3.0}],
            }
        )
    )
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "ndfshade_core.cli",
            "render",
            "--scene",
            "s.json",
            "--material",
            "m.json",
            "--tier",
            "reference",
            "--raw",
            "o.npy",
            "--out",
            "o.png",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    image = np.load(tmp_path / "o.npy")
    assert image[16, 10, 0] > 10 * image[16, 10, 1] and image[16, 21, 1] > 10 * image[16, 21, 0]
