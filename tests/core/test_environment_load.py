"""Environment images: every format decodes to the same linear radiance; headers are checked
before decoding; hostile values are refused or clamped as docs/environment.md "Environment lighting" says."""

import base64
import io
import json

import imagecodecs
import numpy as np
import OpenEXR
import pytest

from ndfshade_core.colour import srgb_to_linear
from ndfshade_core.environment.load import decode_environment_bytes, load_radiance, probe_environment
from ndfshade_core.environment.spec import EnvironmentSpec, parse_environment
from ndfshade_core.errors import InputError
from ndfshade_core.imageio import encode_png8
from ndfshade_core.scene import load_scene, parse_scene, scene_to_json

RNG = np.random.default_rng(12)
RADIANCE = (RNG.random((6, 12, 3)) * 50).astype(np.float32)


def exr_bytes(pixels: np.ndarray, tiled: bool = False) -> bytes:
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.tiledimage if tiled else OpenEXR.scanlineimage}
    if tiled:
        tiles = OpenEXR.TileDescription()
        tiles.xSize, tiles.ySize, tiles.mode = 4, 4, OpenEXR.ONE_LEVEL
        header["tiles"] = tiles
    buffer = io.BytesIO()
    with OpenEXR.File(header, {"RGB": pixels}) as exr:
        exr.write(buffer)
    return buffer.getvalue()


def npy_bytes(pixels: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, pixels)
    return buffer.getvalue()


@pytest.mark.parametrize("rle", [False, True])
def test_radiance_hdr_with_and_without_rle(rle):
    wide = np.repeat(RADIANCE, 8, axis=1)  # RLE scanlines need a width of 8..32767
    data = imagecodecs.rgbe_encode(wide, rle=rle)
    decoded = decode_environment_bytes(data)
    assert decoded.shape == wide.shape and decoded.dtype == np.float32
    # RGBE shares one exponent: every channel is within 2^-7 of the pixel's largest one
    assert np.all(np.abs(decoded - wide) <= wide.max(axis=-1, keepdims=True) / 128)


@pytest.mark.parametrize("dtype", [np.float16, np.float32])
@pytest.mark.parametrize("tiled", [False, True])
def test_openexr_half_and_float(dtype, tiled):
    decoded = decode_environment_bytes(exr_bytes(RADIANCE.astype(dtype), tiled))
    assert np.array_equal(decoded, RADIANCE.astype(dtype).astype(np.float32))


def test_npy_png_and_data_uri():
    assert np.array_equal(decode_environment_bytes(npy_bytes(RADIANCE.astype(np.float64))), RADIANCE)
    codes = (RNG.random((4, 8, 3)) * 255).astype(np.uint8)
    decoded = decode_environment_bytes(encode_png8(codes))
    assert np.allclose(decoded, srgb_to_linear(codes / 255.0), atol=1e-6)
    uri = "data:image/x-exr;base64," + base64.b64encode(exr_bytes(RADIANCE)).decode()
    assert np.array_equal(load_radiance(EnvironmentSpec(image=uri)), RADIANCE)


def test_scene_field_path_resolves_against_the_scene_file(tmp_path):
    (tmp_path / "sky.npy").write_bytes(npy_bytes(RADIANCE))
    (tmp_path / "s.json").write_text(json.dumps({"environment": {"image": "sky.npy", "rotation_deg": 30}}))
    scene = load_scene(tmp_path / "s.json")
    assert scene.environment.rotation_deg == 30 and scene.environment.background == "environment"
    assert np.array_equal(load_radiance(scene.environment), RADIANCE)


def test_scene_json_round_trip_and_absent_field():
    assert "environment" not in scene_to_json(parse_scene({}))
    scene = parse_scene({"environment": {"builtin": "studio", "intensity": 2, "background": "blurred"}})
    assert scene_to_json(scene)["environment"] == {
        "image": None,
        "builtin": "studio",
        "intensity": 2.0,
        "rotation_deg": 0.0,
        "background": "blurred",
    }
    assert parse_scene(scene_to_json(scene)) == scene
    assert parse_scene({"environment": None}).environment is None
    assert parse_scene({"environment": {"builtin": "sunset"}, "lights": []}).lights == ()
    with pytest.raises(InputError, match="1 to 4") as error:
        parse_scene({"lights": []})
    assert error.value.field == "lights"


@pytest.mark.parametrize(
    "value,field",
    [
        ({}, "environment"),
        ({"builtin": "studio", "image": "a.hdr"}, "environment"),
        ({"builtin": "beach"}, "environment.builtin"),
        ({"builtin": "studio", "intensity": -1}, "environment.intensity"),
        ({"builtin": "studio", "intensity": float("nan")}, "environment.intensity"),
        ({"builtin": "studio", "rotation_deg": 720}, "environment.rotation_deg"),
        ({"builtin": "studio", "background": "black"}, "environment.background"),
        ({"builtin": "studio", "blur": 1}, "environment.blur"),
        ({"image": 5}, "environment.image"),
        ({"image": "env:123"}, "environment.image"),
        ({"image": "sky.hdr"}, "environment.image"),
        ("studio", "environment"),
    ],
)
def test_bad_environment_fields_are_named(value, field):
    with pytest.raises(InputError) as error:
        parse_scene({"environment": value})  # no base_dir: the server's view, paths refused
    assert error.value.field == field


def test_upload_ids_are_accepted_by_the_parser():
    spec = parse_environment({"image": "env:" + "ab" * 16})
    assert spec.upload_id == "ab" * 16


def hdr_header(resolution: bytes, fmt: bytes = b"32-bit_rle_rgbe") -> bytes:
    return b"#?RADIANCE\nFORMAT=" + fmt + b"\n\n" + resolution + b"\n"


@pytest.mark.parametrize(
    "data,message",
    [
        (hdr_header(b"-Y 100000 +X 200000"), "above the limit"),
        (hdr_header(b"+Y 4 +X 8"), "orientations"),
        (hdr_header(b"-Y 4 +X 8", b"32-bit_rle_xyze"), "not supported"),
        (b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n" + b"X" * 70000, "no end"),
        (hdr_header(b"-Y 4 +X 16") + b"\x02\x02\x00", "could not be decoded"),  # truncated pixels
        (
            b"\x76\x2f\x31\x01\x02\x00\x00\x00dataWindow\0box2i\0\x10\0\0\0"
            + np.array([0, 0, 99999, 99999], "<i4").tobytes()
            + b"\0",
            "above the limit",
        ),
        (b"\x76\x2f\x31\x01\x02\x00\x00\x00dataWindow\0box2i\0\xff\xff\0\0", "past the end"),
        (b"\x76\x2f\x31\x01\x02\x10\x00\x00", "multi-part"),
        (b"GIF89a", "unsupported"),
    ],
)
def test_hostile_headers_are_refused_before_decoding(data, message):
    with pytest.raises(InputError, match=message) as error:
        decode_environment_bytes(data)
    assert error.value.field == "environment.image"


def test_truncated_exr_is_refused():
    data = exr_bytes(RADIANCE)
    assert probe_environment(data).width == 12
    with pytest.raises(InputError, match="could not be decoded"):
        decode_environment_bytes(data[: len(data) - 40])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_pixels_are_refused(bad):
    pixels = RADIANCE.copy()
    pixels[2, 3, 1] = bad
    with pytest.raises(InputError, match="NaN or Inf"):
        decode_environment_bytes(exr_bytes(pixels))


def test_negative_pixels_are_clamped_to_zero():
    pixels = RADIANCE.copy()
    pixels[1, 1] = -3.0
    decoded = decode_environment_bytes(npy_bytes(pixels))
    assert np.all(decoded[1, 1] == 0) and np.array_equal(decoded[0], RADIANCE[0])


def exr_of_channels(channels: dict[str, np.ndarray]) -> bytes:
    buffer = io.BytesIO()
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, channels) as exr:
        exr.write(buffer)
    return buffer.getvalue()


def test_exr_decodes_only_the_channels_it_uses():
    """64 extra float channels (render passes) cost no memory: only R, G and B are decoded."""
    import tracemalloc

    height, width = 128, 256
    extra = {f"aov{i:02d}": np.zeros((height, width), np.float32) for i in range(64)}
    data = exr_of_channels({"RGB": np.full((height, width, 3), 2.5, np.float32), **extra})
    tracemalloc.start()
    try:
        decoded = decode_environment_bytes(data)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert decoded.shape == (height, width, 3) and np.all(decoded == 2.5)
    assert peak < 10 * decoded.nbytes, f"peak {peak} bytes for a {decoded.nbytes}-byte image"  # all 67: ≈ 22×


def test_exr_luminance_only_is_grey():
    plane = np.ascontiguousarray(RADIANCE[..., 1])  # the binding writes a strided view wrongly
    decoded = decode_environment_bytes(exr_of_channels({"Y": plane, "other": np.zeros_like(plane)}))
    assert np.array_equal(decoded, np.repeat(plane[..., None], 3, axis=2))


def exr_claiming(
    channels: int, width: int = 2048, height: int = 1024, pixel_type: int = 2, sampling: tuple[int, int] = (1, 1)
) -> bytes:
    """An OpenEXR header (no pixels) whose channel list names `channels` channels."""
    names = ["R", "G", "B"] + [f"c{i:03d}" for i in range(channels - 3)]
    chlist = (
        b"".join(name.encode() + b"\0" + np.array([pixel_type, 0, *sampling], "<i4").tobytes() for name in names)
        + b"\0"
    )
    window = np.array([0, 0, width - 1, height - 1], "<i4").tobytes()
    return (
        b"\x76\x2f\x31\x01\x02\x00\x00\x00"
        + b"channels\0chlist\0"
        + np.int32(len(chlist)).tobytes()
        + chlist
        + b"dataWindow\0box2i\0\x10\0\0\0"
        + window
        + b"\0"
    )


def test_exr_channel_bomb_is_refused_from_its_header():
    """256 float channels of 2048×1024 is 2 GiB of samples: refused before the decoder is called."""
    info = probe_environment(exr_claiming(256))
    assert len(info.channels) == 256 and info.sample_bytes() == 256 * 4 * 2048 * 1024
    with pytest.raises(InputError, match="bytes of samples to decode, above the limit") as error:
        decode_environment_bytes(exr_claiming(256), max_sample_bytes=256 * 2**20)
    assert error.value.field == "environment.image"
    assert probe_environment(exr_claiming(4, pixel_type=1), max_sample_bytes=256 * 2**20).width == 2048


def test_exr_subsampled_channel_is_refused():
    data = exr_claiming(3, width=8, height=4, sampling=(2, 2))
    with pytest.raises(InputError, match="subsampled"):
        decode_environment_bytes(data)


def test_decode_amplification_is_bounded_per_byte_of_file():
    """An 8 kB black PNG may not claim 4096×2048 pixels; small images pass whatever their size."""
    bomb = encode_png8(np.zeros((2048, 4096), np.uint8))
    assert len(bomb) < 16 * 1024
    with pytest.raises(InputError, match="pixels per byte of file") as error:
        probe_environment(bomb, pixels_per_byte=64)
    assert error.value.field == "environment.image"
    assert probe_environment(bomb).width == 4096  # no bound unless asked (local files, the CLI)
    small = encode_png8(np.zeros((256, 512), np.uint8))
    assert decode_environment_bytes(small, pixels_per_byte=64).shape == (256, 512, 3)
