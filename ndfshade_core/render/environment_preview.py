"""Small previews of environments: the equirectangular radiance box-filtered down to PREVIEW_WIDTH ×
PREVIEW_WIDTH/2 and shown through the display pass (the editor's default tone map), as an 8-bit PNG;
the editor's environment strip shows them."""

from __future__ import annotations

import numpy as np

from ..imageio import encode_png8
from .display import DEFAULT_TONE_MAP

PREVIEW_WIDTH = 128
PREVIEW_VERSION = 1  # the preview's look (server cache keys)


def shrink_equirect(radiance: np.ndarray, width: int = PREVIEW_WIDTH) -> np.ndarray:
    """The mean radiance over each of width × width/2 blocks of an H×W×3 panorama (row 0 at +Y, kept);
    a panorama smaller than that is kept as it is."""
    height = max(1, width // 2)
    rows, columns = radiance.shape[:2]
    if rows <= height or columns <= width:
        return np.asarray(radiance, dtype=np.float32)
    row_edges = np.linspace(0, rows, height + 1).astype(int)
    column_edges = np.linspace(0, columns, width + 1).astype(int)
    # block sums by reduceat (uneven blocks too: a 1000-wide panorama into 128), in float64
    total = np.add.reduceat(np.asarray(radiance, dtype=np.float64), row_edges[:-1], axis=0)
    total = np.add.reduceat(total, column_edges[:-1], axis=1)
    area = np.outer(np.diff(row_edges), np.diff(column_edges))[:, :, None]
    return (total / area).astype(np.float32)


def environment_preview(radiance: np.ndarray, width: int = PREVIEW_WIDTH, tone_map: str = DEFAULT_TONE_MAP) -> bytes:
    """PNG bytes of the panorama `radiance` shrunk to `width` wide, tone-mapped by the display pass."""
    from .gl_display import display_pixels  # loads OpenGL: only when a preview is drawn

    return encode_png8(display_pixels(shrink_equirect(radiance, width), 0.0, tone_map))
