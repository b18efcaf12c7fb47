"""Write images: 8-bit display PNGs (Pillow), exact 16-bit linear PNGs (pypng) and float OpenEXR;
read JPEG diffuse textures (Pillow), their size checked from the header before any pixel is decoded."""

from __future__ import annotations

import io
import tempfile
from pathlib import Path

import numpy as np
import png
from PIL import Image
from PIL.PngImagePlugin import PngInfo

from .errors import InputError

JPEG_MAGIC = b"\xff\xd8\xff"


def decode_jpeg(data: bytes, max_pixels: int, field: str) -> np.ndarray:
    """H×W×3 float64 code values in [0, 1] of a JPEG (greyscale and CMYK become RGB; EXIF
    orientation is ignored, as glTF does for textures)."""
    try:
        with Image.open(io.BytesIO(data), formats=["JPEG"]) as image:
            width, height = image.size
            if width * height > max_pixels:
                raise InputError(
                    f"JPEG image is {width}×{height} = {width * height} pixels, above the limit of {max_pixels}", field
                )
            rgb = np.asarray(image.convert("RGB"))
    except InputError:
        raise
    except Image.DecompressionBombError:
        raise InputError(f"JPEG image is far above the limit of {max_pixels} pixels", field) from None
    except Exception:  # Pillow raises several types for corrupt or truncated files; its text is not for users
        raise InputError(
            "JPEG could not be decoded: the file is damaged or truncated (its markers or compressed data end "
            "early or are corrupt)",
            field,
        ) from None
    return rgb.astype(np.float64) / 255.0


def encode_png8(rgb8: np.ndarray, text: dict[str, str] | None = None) -> bytes:
    """PNG bytes of an H×W×3 (or ×4) uint8 image, with `text` as iTXt chunks (UTF-8)."""
    buffer = io.BytesIO()
    info = PngInfo()
    for key, value in (text or {}).items():
        info.add_itxt(key, value)
    Image.fromarray(np.ascontiguousarray(rgb8)).save(buffer, format="PNG", pnginfo=info)
    return buffer.getvalue()


def encode_png16(values: np.ndarray) -> bytes:
    """16-bit RGB PNG of linear values; values above 1 are scaled down by the peak."""
    values = np.asarray(values, dtype=np.float64)
    if values.ndim == 2:
        values = np.repeat(values[:, :, None], 3, axis=2)
    peak = float(values.max()) if values.size else 0.0
    if peak > 1.0:
        values = values / peak
    quantized = np.round(np.clip(values, 0.0, 1.0) * 65535.0).astype(np.uint16)
    height, width = quantized.shape[:2]
    buffer = io.BytesIO()
    png.Writer(width, height, greyscale=False, bitdepth=16).write(buffer, quantized.reshape(height, -1))
    return buffer.getvalue()


def encode_exr(image: np.ndarray) -> bytes:
    """OpenEXR bytes (float32, ZIP) of an H×W×3 or H×W×4 linear image: channels R, G, B (and A)."""
    import OpenEXR

    pixels = np.asarray(image, dtype=np.float32)
    channels = {name: np.ascontiguousarray(pixels[..., index]) for index, name in enumerate("RGBA"[: pixels.shape[2]])}
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with tempfile.TemporaryDirectory(prefix="ndfshade-exr-") as folder:  # the bindings write to a path only
        path = Path(folder) / "image.exr"
        OpenEXR.File(header, channels).write(str(path))
        return path.read_bytes()


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write a file via a temporary sibling and rename, so readers never see half a file."""
    path = Path(path)
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_bytes(data)
    temporary.replace(path)
