"""Read a target image for `infer`: linear float (.npy, .exr, .hdr) or display-encoded sRGB (PNG, JPEG).

A float image is taken as linear radiance; an H×W×4 `.npy` (what `render --raw` writes) marks with
its alpha (> 0.5) the pixels to use. PNG and JPEG are taken as display values of the scene written
with the linear tone map (`render --tone-map linear`): decoded from sRGB, divided by 2^exposure, and
their clipped pixels (a channel at the top code) left out, since clipping hides the true radiance.
A PNG's alpha is no mask (it is multiplied into the colour, as for every PNG here): use `--mask`.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..colour import srgb_to_linear
from ..environment.load import EXR_MAGIC, HDR_MAGICS, NPY_MAGIC, decode_environment_bytes
from ..errors import InputError

MAX_TARGET_BYTES = 512 * 1024 * 1024
MAX_DECODED_PIXELS = 4096 * 4096
CLIPPED_DISPLAY = 1.0 - 0.5 / 255.0
"""A display value at or above this (the top 8-bit code) is clipped."""


@dataclass(frozen=True)
class Target:
    """Linear radiance H×W×3 and the pixels the image lets the solve use (H×W bool)."""

    radiance: np.ndarray
    usable: np.ndarray
    clipped: int


def load_target(
    path: str | Path, height: int | None, width: int | None, exposure: float = 0.0, field: str = "image"
) -> Target:
    """Read and check the target file against the scene's size (None: any size); errors name `field`."""
    return decode_target(_read(path, field), height, width, exposure, field)


def decode_target(
    data: bytes,
    height: int | None,
    width: int | None,
    exposure: float = 0.0,
    field: str = "image",
    max_pixels: int | None = None,
) -> Target:
    """Decode and check the target's bytes against the scene's size (module docstring); an image above
    `max_pixels` (default MAX_DECODED_PIXELS) is refused from its header."""
    limit = MAX_DECODED_PIXELS if max_pixels is None else max_pixels
    if data.startswith(NPY_MAGIC):
        pixels = _load_npy(data, field)
        display = False
        if pixels.shape[0] * pixels.shape[1] > limit:
            raise InputError(f"is {pixels.shape[1]}×{pixels.shape[0]}, above the limit of {limit} pixels", field)
    else:
        pixels = _decode(data, limit, field)
        display = not data.startswith((*HDR_MAGICS, EXR_MAGIC))  # PNG and JPEG hold display values
    if height is not None and pixels.shape[:2] != (height, width):
        raise InputError(
            f"is {pixels.shape[1]}×{pixels.shape[0]}, the scene renders {width}×{height} (render the "
            "scene at the image's size, or resize the image)",
            field,
        )
    usable = pixels[..., 3] > 0.5 if pixels.shape[2] == 4 else np.ones(pixels.shape[:2], dtype=bool)
    rgb = pixels[..., :3].astype(np.float64)
    clipped = np.zeros(pixels.shape[:2], dtype=bool)
    if display:
        clipped = np.any(rgb >= float(srgb_to_linear(np.array(CLIPPED_DISPLAY))), axis=-1)
        rgb = rgb / 2.0**exposure
    return Target(rgb, usable & ~clipped, int(np.count_nonzero(clipped & usable)))


def load_mask(path: str | Path, height: int, width: int, field: str = "mask") -> np.ndarray:
    """H×W bool of the pixels to use: white (≥ 0.5 in every decoded channel's mean) selects."""
    return decode_mask(_read(path, field), height, width, field)


def decode_mask(data: bytes, height: int, width: int, field: str = "mask") -> np.ndarray:
    """`load_mask` of a mask's bytes."""
    pixels = _load_npy(data, field) if data.startswith(NPY_MAGIC) else _decode(data, MAX_DECODED_PIXELS, field)
    if pixels.shape[:2] != (height, width):
        raise InputError(f"is {pixels.shape[1]}×{pixels.shape[0]}, the scene renders {width}×{height}", field)
    return np.asarray(pixels[..., :3], dtype=np.float64).mean(axis=-1) >= 0.5


def _read(path: str | Path, field: str) -> bytes:
    try:
        path = Path(path)
        if path.stat().st_size > MAX_TARGET_BYTES:
            raise InputError(f"file is larger than the limit of {MAX_TARGET_BYTES} bytes", field)
        return path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read {str(path)!r}: {exc.strerror or exc}", field) from None


def _load_npy(data: bytes, field: str) -> np.ndarray:
    """H×W×C float (C = 1, 3 or 4; H×W becomes C = 1 → 3), finite and non-negative in colour."""
    try:
        pixels = np.load(io.BytesIO(data), allow_pickle=False)
    except Exception as exc:  # numpy raises several types for corrupt headers
        raise InputError(f".npy could not be read: {str(exc)[:160]}", field) from None
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3 or pixels.shape[2] not in (1, 3, 4) or pixels.dtype.kind not in "fiu":
        raise InputError(f".npy must be H×W×3 or H×W×4 numbers, got shape {pixels.shape} {pixels.dtype}", field)
    if pixels.shape[2] == 1:
        pixels = np.repeat(pixels, 3, axis=2)
    pixels = pixels.astype(np.float64)
    if not np.all(np.isfinite(pixels)):
        raise InputError("contains NaN or Inf values", field)
    pixels[..., :3] = np.maximum(pixels[..., :3], 0.0)
    return pixels


def _decode(data: bytes, max_pixels: int, field: str) -> np.ndarray:
    """EXR, HDR (linear) or PNG/JPEG (sRGB decoded to linear) through the environment decoders."""
    try:
        return decode_environment_bytes(data, max_pixels=max_pixels).astype(np.float64)
    except InputError as exc:
        raise InputError(exc.message.replace("environment image", "image"), field) from None
