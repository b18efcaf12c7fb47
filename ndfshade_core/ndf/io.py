"""Read NDF bitmaps (PNG 1–16 bit, .npy, TIFF) into raw linear float64 H×W×3 arrays.

Formats are sniffed from their magic bytes, never from a file name. Alpha, where present,
*multiplies* the colour (premultiplied): a transparent texel holds no microfacets, which is
what an eraser in the paint panel means. `encoding="srgb"` decodes colour from sRGB first.
Image size is checked against `max_pixels` from the header, before any pixel is decoded.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import png

from ..colour import srgb_to_linear
from ..errors import InputError

DEFAULT_MAX_PIXELS = 4096 * 4096
ENCODINGS = ("linear", "srgb")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
NPY_MAGIC = b"\x93NUMPY"
TIFF_MAGICS = (b"II*\x00", b"MM\x00*")


def load_ndf(
    path: str | Path, encoding: str = "linear", max_pixels: int = DEFAULT_MAX_PIXELS, field: str = "ndf.image"
) -> np.ndarray:
    """Load an NDF image file as raw linear float64 H×W×3."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read NDF image {str(path)!r}: {exc.strerror or exc}", field) from None
    return decode_ndf_bytes(data, encoding=encoding, max_pixels=max_pixels, field=field)


def decode_ndf_bytes(
    data: bytes, encoding: str = "linear", max_pixels: int = DEFAULT_MAX_PIXELS, field: str = "ndf.image"
) -> np.ndarray:
    """Decode PNG, .npy or TIFF bytes into raw linear float64 H×W×3 (alpha multiplied in)."""
    if encoding not in ENCODINGS:
        raise InputError(f"unknown encoding {encoding!r} (use linear or srgb)", "ndf.encoding")
    if data.startswith(PNG_MAGIC):
        pixels, has_alpha = _decode_png(data, max_pixels, field)
    elif data.startswith(NPY_MAGIC):
        pixels, has_alpha = _decode_npy(data, max_pixels, field)
    elif data.startswith(TIFF_MAGICS):
        pixels, has_alpha = _decode_tiff(data, max_pixels, field)
    else:
        raise InputError("unsupported NDF image format (use PNG, .npy or TIFF)", field)
    if not np.all(np.isfinite(pixels)):
        raise InputError("NDF image contains NaN or Inf values", field)
    colour = pixels[..., :-1] if has_alpha else pixels
    if colour.shape[-1] == 1:
        colour = np.repeat(colour, 3, axis=-1)
    if encoding == "srgb":
        colour = srgb_to_linear(colour)
    if has_alpha:
        colour = colour * pixels[..., -1:]
    return np.ascontiguousarray(colour, dtype=np.float64)


def _check_size(height: int, width: int, max_pixels: int, field: str) -> None:
    if height < 1 or width < 1:
        raise InputError(f"NDF image is empty ({width}×{height})", field)
    if height * width > max_pixels:
        raise InputError(
            f"NDF image is {width}×{height} = {width * height} pixels, above the limit of {max_pixels}", field
        )


def _decode_png(data: bytes, max_pixels: int, field: str) -> tuple[np.ndarray, bool]:
    try:
        reader = png.Reader(bytes=data)
        reader.preamble()
        _check_size(reader.height, reader.width, max_pixels, field)
        width, height, rows, info = reader.asDirect()
        dtype = np.uint16 if info["bitdepth"] > 8 else np.uint8
        flat = np.vstack([np.asarray(row, dtype=dtype) for row in rows])
    except InputError:
        raise
    except Exception:  # pypng raises several types for corrupt or truncated files; its text is not for users
        raise InputError(
            "PNG could not be decoded: the file is damaged or truncated (a chunk is cut short or fails its "
            "checksum, or the compressed pixels do not decompress)",
            field,
        ) from None
    planes = info["planes"]
    pixels = flat.reshape(height, width, planes).astype(np.float64) / float(2 ** info["bitdepth"] - 1)
    return pixels, bool(info["alpha"])


def _decode_npy(data: bytes, max_pixels: int, field: str) -> tuple[np.ndarray, bool]:
    try:
        stream = io.BytesIO(data)
        major, _ = np.lib.format.read_magic(stream)
        read_header = np.lib.format.read_array_header_1_0 if major == 1 else np.lib.format.read_array_header_2_0
        shape, _, dtype = read_header(stream)  # header only: no pixel is read yet
    except Exception as exc:
        raise InputError(f".npy header could not be read: {exc}", field) from None
    if len(shape) not in (2, 3) or (len(shape) == 3 and shape[2] not in (1, 3, 4)):
        raise InputError(f".npy NDF must be H×W or H×W×{{1,3,4}}, got shape {shape}", field)
    if dtype.kind not in "fiu":
        raise InputError(f".npy NDF must hold numbers, got dtype {dtype}", field)
    _check_size(shape[0], shape[1], max_pixels, field)
    try:
        array = np.load(io.BytesIO(data), allow_pickle=False)
    except Exception as exc:
        raise InputError(f".npy could not be read: {exc}", field) from None
    if array.ndim == 2:
        array = array[:, :, None]
    values = array.astype(np.float64)
    if dtype.kind in "iu":
        values = values / float(np.iinfo(dtype).max)
    return values, array.shape[2] == 4


def _decode_tiff(data: bytes, max_pixels: int, field: str) -> tuple[np.ndarray, bool]:
    import tifffile

    try:
        with tifffile.TiffFile(io.BytesIO(data)) as tiff:
            page = tiff.pages[0]
            shape = page.shape
            if len(shape) not in (2, 3) or (len(shape) == 3 and shape[2] not in (1, 3, 4)):
                raise InputError(f"TIFF NDF must be H×W or H×W×{{1,3,4}}, got shape {shape}", field)
            _check_size(shape[0], shape[1], max_pixels, field)
            array = page.asarray()
    except InputError:
        raise
    except Exception as exc:
        raise InputError(f"TIFF could not be decoded: {exc}", field) from None
    if array.ndim == 2:
        array = array[:, :, None]
    values = array.astype(np.float64)
    if array.dtype.kind in "iu":
        values = values / float(np.iinfo(array.dtype).max)
    return values, array.shape[2] == 4
