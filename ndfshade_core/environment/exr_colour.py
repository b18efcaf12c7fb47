"""OpenEXR colour: a file's chromaticities to linear Rec. 709, and luminance/chroma (Y, RY, BY) to RGB.

The `chromaticities` attribute gives the primaries and white point (CIE xy) of the file's RGB.
Pixels go to Rec. 709 primaries through XYZ, each RGB→XYZ matrix built as OpenEXR builds it
(RGB (1, 1, 1) ↦ the white point at Y = 1) and without chromatic adaptation, as OpenEXR's own
conversions do: so a file with XYZ "primaries" (1, 0), (0, 1), (0, 0) and white (⅓, ⅓) holds
CIE XYZ, and a Rec. 709 white stays white only where the white points agree.

Luminance/chroma files (OpenEXR's YC mode) store Y and RY = (R − Y)/Y, BY = (B − Y)/Y, usually
at half resolution: R = (RY + 1)·Y, B = (BY + 1)·Y, G = (Y − w_R·R − w_B·B)/w_G, with w the
luminance weights of the file's primaries (OpenEXR's ImfRgbaYca). Chroma is upsampled by repeating
each sample over the pixels it covers.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

REC709 = (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290)
"""Rec. 709 / sRGB primaries and D65 white (x, y pairs: red, green, blue, white): OpenEXR's default."""
FIELD = "environment.image"


def rgb_to_xyz(chromaticities: tuple[float, ...]) -> np.ndarray:
    """The 3×3 matrix taking RGB of these primaries to XYZ (column vectors), white (1, 1, 1) ↦ Y = 1."""
    xy = np.asarray(chromaticities, np.float64).reshape(4, 2)
    primaries = np.stack([xy[:3, 0], xy[:3, 1], 1.0 - xy[:3, 0] - xy[:3, 1]])  # columns: xyz of R, G, B
    white_x, white_y = xy[3]
    if not np.all(np.isfinite(xy)) or abs(white_y) < 1e-9 or abs(np.linalg.det(primaries)) < 1e-9:
        shown = ", ".join(f"{v:.4g}" for v in xy.reshape(-1))
        raise InputError(
            f"OpenEXR chromaticities ({shown}) do not define a colour space: its primaries or white are degenerate",
            FIELD,
        )
    white = np.array([white_x / white_y, 1.0, (1.0 - white_x - white_y) / white_y])
    return primaries * np.linalg.solve(primaries, white)[None, :]


def to_rec709(rgb: np.ndarray, chromaticities: tuple[float, ...] | None) -> np.ndarray:
    """(H, W, 3) RGB of the file's primaries as linear Rec. 709 (unchanged without or with Rec. 709 ones;
    a luminance-only (H, W) plane stays grey)."""
    if chromaticities is None or rgb.ndim != 3 or np.allclose(chromaticities, REC709, atol=1e-4):
        return rgb
    matrix = np.linalg.solve(rgb_to_xyz(REC709), rgb_to_xyz(chromaticities))
    return np.einsum("ij,hwj->hwi", matrix, rgb.astype(np.float64))


def luminance_chroma_to_rgb(
    luminance: np.ndarray, ry: np.ndarray, by: np.ndarray, chromaticities: tuple[float, ...] | None
) -> np.ndarray:
    """(H, W, 3) RGB (of the file's primaries) from full-resolution Y and possibly subsampled RY, BY."""
    height, width = luminance.shape
    weights = rgb_to_xyz(chromaticities or REC709)[1]
    y = luminance.astype(np.float64)
    red = (_upsampled(ry, height, width) + 1.0) * y
    blue = (_upsampled(by, height, width) + 1.0) * y
    green = (y - weights[0] * red - weights[2] * blue) / weights[1]
    return np.stack([red, green, blue], axis=-1)


def _upsampled(plane: np.ndarray, height: int, width: int) -> np.ndarray:
    """A chroma plane repeated up to height × width (each sample over the pixels it stands for)."""
    rows, columns = -(-height // plane.shape[0]), -(-width // plane.shape[1])
    return np.repeat(np.repeat(plane.astype(np.float64), rows, axis=0), columns, axis=1)[:height, :width]
