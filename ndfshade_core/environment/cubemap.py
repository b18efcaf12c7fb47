"""Environment layouts: OpenEXR cube maps to the equirectangular mapping; cube crosses and strips refused.

An OpenEXR cube map (`envmap` attribute = cube) stacks six square faces of side s top to bottom,
+X, −X, +Y, −Y, +Z, −Z, each oriented as OpenEXR's ImfEnvmap says. It becomes the 4s × 2s
equirectangular image that OpenEXR's lat-long mapping gives it (longitude 0, its +Z, at the middle
column; +Y up), sampled bilinearly within each face: a cube map and its lat-long conversion by
OpenEXR's tools load alike. Other cube layouts (3:4 and 4:3 crosses, 6:1 and 1:6 strips) state no
face orientation: they are refused, naming the layout. Any other image that is not 2:1 is read as
an equirectangular panorama, with a warning (`layout_warnings`).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

FIELD = "environment.image"
POS_X, NEG_X, POS_Y, NEG_Y, POS_Z, NEG_Z = range(6)
CROSS_EMPTY_BLOCKS = {
    (4, 3): [(0, 0), (0, 2), (0, 3), (2, 0), (2, 2), (2, 3)],  # horizontal: (row, column) of 3 × 4 blocks
    (3, 4): [(0, 0), (0, 2), (2, 0), (2, 2), (3, 0), (3, 2)],  # vertical: 4 × 3 blocks
}


def cube_to_equirect(cube: np.ndarray) -> np.ndarray:
    """(2s, 4s, C) equirectangular radiance from an OpenEXR cube map (6s, s, C)."""
    size = cube.shape[1]
    if cube.shape[0] != 6 * size:
        raise InputError(
            f"OpenEXR cube map is {cube.shape[1]}×{cube.shape[0]}: a cube map must be six square faces "
            "stacked vertically (width × 6·width)",
            FIELD,
        )
    height, width = 2 * size, 4 * size
    latitude = np.pi * (0.5 - (np.arange(height) + 0.5) / height)[:, None]
    longitude = 2.0 * np.pi * (0.5 - (np.arange(width) + 0.5) / width)[None, :]
    x = np.sin(longitude) * np.cos(latitude)
    y = np.broadcast_to(np.sin(latitude), x.shape)
    z = np.cos(longitude) * np.cos(latitude)
    face, across, down = _face_positions(x, y, z, size)
    return _bilinear(cube, face, across, down, size)


def _face_positions(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, size: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per direction: its face and the (column, row) within that face's block, in pixel-centre units.

    OpenEXR's faceAndPixelPosition (position in face, 0 … s − 1) then pixelPosition (in the image)."""
    ax, ay, az = np.abs(x), np.abs(y), np.abs(z)
    on_x = (ax >= ay) & (ax >= az)
    on_y = ~on_x & (ay >= az)
    major = np.where(on_x, ax, np.where(on_y, ay, az))
    first = np.where(on_x, y, x) / major  # OpenEXR's positionInFace.x, in [-1, 1]
    second = np.where(on_x | on_y, z, y) / major  # positionInFace.y
    px, py = (first + 1) / 2 * (size - 1), (second + 1) / 2 * (size - 1)
    face = np.where(
        on_x,
        np.where(x > 0, POS_X, NEG_X),
        np.where(on_y, np.where(y > 0, POS_Y, NEG_Y), np.where(z > 0, POS_Z, NEG_Z)),
    )
    last = size - 1
    across = np.select(
        [face == POS_X, face == NEG_X, face == POS_Z],
        [py, last - py, last - px],
        px,  # +Y, −Y, −Z
    )
    down = np.select([(face == POS_X) | (face == NEG_X), face == NEG_Y], [last - px, py], last - py)
    return face, across, down


def _bilinear(cube: np.ndarray, face: np.ndarray, across: np.ndarray, down: np.ndarray, size: int) -> np.ndarray:
    """Bilinear samples of each face's block at (across, down), never reaching into a neighbour face."""
    x0 = np.clip(np.floor(across).astype(np.int64), 0, size - 1)
    y0 = np.clip(np.floor(down).astype(np.int64), 0, size - 1)
    x1, y1 = np.minimum(x0 + 1, size - 1), np.minimum(y0 + 1, size - 1)
    tx, ty = (across - x0)[..., None], (down - y0)[..., None]
    base = face * size
    top = cube[base + y0, x0] * (1 - tx) + cube[base + y0, x1] * tx
    bottom = cube[base + y1, x0] * (1 - tx) + cube[base + y1, x1] * tx
    return top * (1 - ty) + bottom * ty


def check_layout(pixels: np.ndarray, format_name: str) -> None:
    """Refuse images laid out as cube strips or crosses (no orientation stated): they are not panoramas."""
    height, width = pixels.shape[:2]
    for across, down in ((6, 1), (1, 6)):
        if width * down == height * across:
            kind = "horizontal" if across == 6 else "vertical"
            raise InputError(
                f"{format_name.upper()} image is {width}×{height}, a {kind} cube-map strip ({across}:{down}); "
                "only equirectangular panoramas (2:1) and OpenEXR cube maps (envmap attribute) are read: "
                "convert it to equirectangular",
                FIELD,
            )
    for (across, down), empty in CROSS_EMPTY_BLOCKS.items():
        if width * down == height * across and width % across == 0:
            side = width // across
            if all(not pixels[r * side : (r + 1) * side, c * side : (c + 1) * side].any() for r, c in empty):
                kind = "horizontal" if across == 4 else "vertical"
                raise InputError(
                    f"{format_name.upper()} image is {width}×{height}, a {kind} cube-map cross "
                    f"({across}:{down}, its corners empty); only equirectangular panoramas (2:1) and OpenEXR "
                    "cube maps (envmap attribute) are read: convert it to equirectangular",
                    FIELD,
                )


def layout_warnings(width: int, height: int) -> list[str]:
    """What to tell the uploader about an environment that is read as a panorama but is not 2:1."""
    if abs(width - 2 * height) <= max(1, width // 100):
        return []
    return [
        f"the image is {width}×{height}, not 2:1: it is read as an equirectangular panorama "
        "(360° across, 180° down), so it will look stretched"
    ]
