"""Loading NDF bitmaps: PNG bit depths and channel layouts, alpha, sRGB, .npy, TIFF, limits."""

import io

import numpy as np
import png
import pytest
import tifffile

from ndfshade_core.colour import srgb_to_linear
from ndfshade_core.errors import InputError
from ndfshade_core.ndf import decode_ndf_bytes, load_ndf


def png_bytes(array: np.ndarray, bitdepth: int, mode: str) -> bytes:
    buffer = io.BytesIO()
    height, width = array.shape[:2]
    planes = {"L": 1, "LA": 2, "RGB": 3, "RGBA": 4}[mode]
    writer = png.Writer(width, height, greyscale=mode in ("L", "LA"), alpha=mode in ("LA", "RGBA"), bitdepth=bitdepth)
    rows = array.reshape(height, width * planes).astype(np.uint8 if bitdepth <= 8 else np.uint16)
    writer.write(buffer, rows)
    return buffer.getvalue()


@pytest.mark.parametrize("bitdepth", [8, 16])
@pytest.mark.parametrize("mode", ["L", "RGB"])
def test_png_values_are_exact(bitdepth, mode):
    top = 2**bitdepth - 1
    planes = 1 if mode == "L" else 3
    values = np.random.default_rng(0).integers(0, top + 1, size=(5, 7, planes)).astype(np.uint16)
    decoded = decode_ndf_bytes(png_bytes(values, bitdepth, mode))
    expected = np.repeat(values, 3 // planes, axis=2) / top
    np.testing.assert_allclose(decoded, expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("mode", ["LA", "RGBA"])
def test_alpha_multiplies_colour(mode):
    planes = 2 if mode == "LA" else 4
    values = np.full((3, 3, planes), 200, dtype=np.uint16)
    values[..., -1] = 0
    values[1, 1, -1] = 255
    decoded = decode_ndf_bytes(png_bytes(values, 8, mode))
    assert decoded[0, 0].tolist() == [0, 0, 0]
    np.testing.assert_allclose(decoded[1, 1], 200 / 255)


def test_srgb_encoding_decodes_to_linear():
    values = np.array([[[0, 128, 255]]], dtype=np.uint16)
    decoded = decode_ndf_bytes(png_bytes(values, 8, "RGB"), encoding="srgb")
    np.testing.assert_allclose(decoded[0, 0], srgb_to_linear(values[0, 0] / 255))
    assert decoded[0, 0, 1] == pytest.approx(0.2158605, abs=1e-6)


def test_npy_float_with_values_above_one(tmp_path):
    array = np.random.default_rng(1).random((6, 4)).astype(np.float32) * 1000
    path = tmp_path / "ndf.npy"
    np.save(path, array)
    np.testing.assert_allclose(load_ndf(path)[..., 1], array, rtol=1e-7)


def test_tiff_float():
    array = np.random.default_rng(2).random((6, 5, 3)).astype(np.float32) * 7
    buffer = io.BytesIO()
    tifffile.imwrite(buffer, array, photometric="rgb")
    np.testing.assert_allclose(decode_ndf_bytes(buffer.getvalue()), array, rtol=1e-7)


def test_pixel_limit_checked_from_the_header():
    data = png_bytes(np.zeros((11, 11, 1), dtype=np.uint16), 8, "L")
    with pytest.raises(InputError, match="above the limit of 100"):
        decode_ndf_bytes(data, max_pixels=100)
    decode_ndf_bytes(data, max_pixels=121)


def test_npy_limit_and_nan():
    buffer = io.BytesIO()
    np.save(buffer, np.zeros((20, 20)))
    with pytest.raises(InputError, match="above the limit"):
        decode_ndf_bytes(buffer.getvalue(), max_pixels=399)
    buffer = io.BytesIO()
    np.save(buffer, np.array([[1.0, np.nan]]))
    with pytest.raises(InputError, match="NaN or Inf"):
        decode_ndf_bytes(buffer.getvalue())


@pytest.mark.parametrize(
    "data,message",
    [
        (b"GIF89a....", "unsupported NDF image format"),
        (b"", "unsupported NDF image format"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "PNG could not be decoded"),
    ],
)
def test_bad_files(data, message):
    with pytest.raises(InputError, match=message):
        decode_ndf_bytes(data)


def test_truncated_png():
    data = png_bytes(np.ones((32, 32, 3), dtype=np.uint16), 8, "RGB")
    with pytest.raises(InputError, match="PNG could not be decoded"):
        decode_ndf_bytes(data[: len(data) // 2])


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read NDF image"):
        load_ndf(tmp_path / "absent.png")
