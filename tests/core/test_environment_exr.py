"""OpenEXR files that loaded wrong: luminance/chroma, chromaticities, cube maps; cube layouts refused.

Each file is written here with the OpenEXR binding and compared with radiance computed in the test
from the file's own definition (IEC 61966-2-1's RGB↔XYZ matrix, OpenEXR's YC formulas and its
ImfEnvmap face directions), not with the loader's code.
"""

from __future__ import annotations

import io

import numpy as np
import OpenEXR
import pytest

from ndfshade_core.environment.cubemap import layout_warnings
from ndfshade_core.environment.load import decode_environment_bytes
from ndfshade_core.errors import InputError

SRGB_TO_XYZ = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
XYZ_PRIMARIES = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1 / 3, 1 / 3)
RNG = np.random.default_rng(23)


def exr(channels: dict[str, tuple[np.ndarray, int]], **attributes) -> bytes:
    """An OpenEXR file of named planes, each (pixels, sampling); its size is the first plane's."""
    first = next(iter(channels.values()))[0]
    height, width = first.shape[:2]
    header = {
        "compression": OpenEXR.ZIP_COMPRESSION,
        "type": OpenEXR.scanlineimage,
        "dataWindow": ((0, 0), (width - 1, height - 1)),
        "displayWindow": ((0, 0), (width - 1, height - 1)),
        **attributes,
    }
    planes = {}
    for name, (pixels, sampling) in channels.items():
        channel = OpenEXR.Channel(name, sampling, sampling)
        channel.pixels = np.ascontiguousarray(pixels)
        planes[name] = channel
    name = next(iter(planes))
    buffer = io.BytesIO()
    with OpenEXR.File(header, {name: planes[name]}) as image:
        image.channels().update(planes)  # the constructor insists on equal shapes; subsampled planes join after
        image.write(buffer)
    return buffer.getvalue()


def relative_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.abs(a - b) / np.maximum(np.abs(b), 1e-3)))


def colourful(height: int, width: int) -> np.ndarray:
    """Linear Rec. 709 RGB whose chroma is constant over 2 × 2 blocks (what half-resolution chroma holds)."""
    hue = np.repeat(np.repeat(RNG.uniform(0.2, 1.0, (height // 2, width // 2, 3)), 2, 0), 2, 1)
    brightness = RNG.uniform(0.5, 4.0, (height, width, 1))
    return hue * brightness


@pytest.mark.parametrize("sampling", [2, 1], ids=["half-resolution-chroma", "full-resolution-chroma"])
def test_luminance_chroma_files_are_coloured(sampling: int) -> None:
    rgb = colourful(16, 32)
    weights = SRGB_TO_XYZ[1]
    luminance = rgb @ weights
    ry, by = rgb[..., 0] / luminance - 1, rgb[..., 2] / luminance - 1  # OpenEXR: (R − Y)/Y, (B − Y)/Y
    data = exr(
        {
            "Y": (luminance.astype(np.float32), 1),
            "RY": (ry[::sampling, ::sampling].astype(np.float32), sampling),
            "BY": (by[::sampling, ::sampling].astype(np.float32), sampling),
        }
    )
    decoded = decode_environment_bytes(data)
    grey = np.repeat(luminance[..., None], 3, axis=2)
    assert relative_error(grey, rgb) > 0.2  # what reading Y alone gave
    assert relative_error(decoded, rgb) < 1e-3


def test_xyz_chromaticities_become_rec709() -> None:
    rgb = RNG.uniform(0.05, 3.0, (8, 16, 3))
    xyz = rgb @ SRGB_TO_XYZ.T
    decoded = decode_environment_bytes(exr({"RGB": (xyz.astype(np.float32), 1)}, chromaticities=XYZ_PRIMARIES))
    assert relative_error(decoded, rgb) < 2e-3  # the IEC matrix has 4 digits
    assert relative_error(xyz, rgb) > 0.1  # what ignoring the attribute gave


PROPHOTO = (0.7347, 0.2653, 0.1596, 0.8404, 0.0366, 0.0001, 0.3457, 0.3585)
PROPHOTO_TO_XYZ = np.array([[0.7977, 0.1352, 0.0313], [0.2880, 0.7119, 0.0001], [0.0, 0.0, 0.8249]])  # published, D50


def test_prophoto_chromaticities_become_rec709() -> None:
    """A ProPhoto-primaries file (as OpenEXR's Carrots.exr): through XYZ into Rec. 709, no adaptation."""
    prophoto = RNG.uniform(0.2, 1.0, (8, 16, 3))
    expected = np.maximum(prophoto @ (np.linalg.inv(SRGB_TO_XYZ) @ PROPHOTO_TO_XYZ).T, 0.0)
    decoded = decode_environment_bytes(exr({"RGB": (prophoto.astype(np.float32), 1)}, chromaticities=PROPHOTO))
    assert np.abs(decoded - expected).max() < 3e-3  # the published matrix has 4 digits
    assert np.abs(prophoto - expected).max() > 0.1  # what ignoring the attribute gave


def test_rec709_chromaticities_change_nothing() -> None:
    rgb = RNG.uniform(0.05, 3.0, (8, 16, 3)).astype(np.float32)
    rec709 = (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290)
    assert np.array_equal(decode_environment_bytes(exr({"RGB": (rgb, 1)}, chromaticities=rec709)), rgb)


def test_degenerate_chromaticities_are_refused_in_words() -> None:
    data = exr({"RGB": (np.ones((4, 8, 3), np.float32), 1)}, chromaticities=(0.3, 0.3) * 4)
    with pytest.raises(InputError, match="do not define a colour space"):
        decode_environment_bytes(data)


def exr_cube_direction(face: int, px: float, py: float, size: int) -> np.ndarray:
    """ImfEnvmap CubeMap::direction: the direction of position (px, py) in a face."""
    a, b = px / (size - 1) * 2 - 1, py / (size - 1) * 2 - 1
    return np.array([[1, a, b], [-1, a, b], [a, 1, b], [a, -1, b], [a, b, 1], [a, b, -1]][face], float)


def exr_cube_pixel(face: int, px: int, py: int, size: int) -> tuple[int, int]:
    """ImfEnvmap CubeMap::pixelPosition: (x, y) in the 6-face image of position (px, py) in a face."""
    top, last = face * size, size - 1
    return [
        (py, top + last - px),
        (last - py, top + last - px),
        (px, top + last - py),
        (px, top + py),
        (last - px, top + last - py),
        (px, top + last - py),
    ][face]


def sky(direction: np.ndarray) -> np.ndarray:
    """A smooth, direction-telling radiance: each channel follows one axis."""
    unit = direction / np.linalg.norm(direction, axis=-1, keepdims=True)
    return 1.5 + unit


def test_cube_maps_become_equirectangular_as_openexr_maps_them() -> None:
    size = 32
    cube = np.zeros((6 * size, size, 3), np.float32)
    for face in range(6):
        for px in range(size):
            for py in range(size):
                x, y = exr_cube_pixel(face, px, py, size)
                cube[y, x] = sky(exr_cube_direction(face, px, py, size))
    decoded = decode_environment_bytes(exr({"RGB": (cube, 1)}, envmap=OpenEXR.ENVMAP_CUBE))
    assert decoded.shape == (2 * size, 4 * size, 3)
    height, width = decoded.shape[:2]
    latitude = np.pi * (0.5 - (np.arange(height) + 0.5) / height)[:, None]  # LatLongMap::direction
    longitude = -2 * np.pi * ((np.arange(width) + 0.5) / width - 0.5)[None, :]
    directions = np.stack(
        np.broadcast_arrays(
            np.sin(longitude) * np.cos(latitude), np.sin(latitude), np.cos(longitude) * np.cos(latitude)
        ),
        axis=-1,
    )
    expected = sky(directions)
    assert np.abs(decoded - expected).max() < 0.03


@pytest.mark.parametrize(
    ("shape", "empty", "message"),
    [
        ((96, 16), [], "vertical cube-map strip"),
        ((16, 96), [], "horizontal cube-map strip"),
        ((48, 64), [(0, 0), (0, 2), (0, 3), (2, 0), (2, 2), (2, 3)], "horizontal cube-map cross"),
        ((64, 48), [(0, 0), (0, 2), (2, 0), (2, 2), (3, 0), (3, 2)], "vertical cube-map cross"),
    ],
)
def test_cube_layouts_without_orientation_are_refused_naming_them(shape, empty, message) -> None:
    pixels = np.ones((*shape, 3), np.float32)
    for row, column in empty:
        pixels[row * 16 : (row + 1) * 16, column * 16 : (column + 1) * 16] = 0
    with pytest.raises(InputError, match=message):
        decode_environment_bytes(exr({"RGB": (pixels, 1)}))


def test_other_aspects_load_with_a_warning() -> None:
    pixels = np.ones((48, 64, 3), np.float32)  # 4:3 but its corners hold light: a photo, not a cross
    assert decode_environment_bytes(exr({"RGB": (pixels, 1)})).shape == (48, 64, 3)
    assert "not 2:1" in layout_warnings(64, 48)[0]
    assert layout_warnings(2048, 1024) == [] and layout_warnings(2049, 1024) == []
