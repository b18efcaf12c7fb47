"""Area-average resampling of an NDF for analysis (masking tables, fits): a 4096² painting costs what a 512² does.

G1 and the fits are integrals of p over the disk; averaging texels over the area each coarse
texel covers keeps every such integral over whole coarse texels, so a table computed at
ANALYSIS_SIDE² differs from the full-size one only by the rim texels and the lobe's detail
below one coarse texel. Paintings no larger than ANALYSIS_SIDE (the editor paints 256²) are
used as they are.
"""

from __future__ import annotations

import numpy as np

ANALYSIS_SIDE = 512


def for_analysis(ndf: np.ndarray, side: int = ANALYSIS_SIDE) -> np.ndarray:
    """`ndf` (H×W×C) area-averaged so its longer side is at most `side` texels; unchanged if it already is."""
    height, width = ndf.shape[:2]
    if max(height, width) <= side:
        return ndf
    scale = side / max(height, width)
    rows, columns = max(1, round(height * scale)), max(1, round(width * scale))
    if height % rows == 0 and width % columns == 0:  # whole blocks (4096² → 512²): a reshaped mean
        blocks = np.asarray(ndf, dtype=np.float64).reshape(rows, height // rows, columns, width // columns, -1)
        return blocks.mean(axis=(1, 3))
    return _average_axis(_average_axis(np.asarray(ndf, dtype=np.float64), 0, rows), 1, columns)


def _average_axis(values: np.ndarray, axis: int, target: int) -> np.ndarray:
    """Box-average `values` along `axis` into `target` equal cells (fractional texel overlaps counted exactly).

    The running sum, linear inside each texel, gives the sum over any interval in O(n)."""
    values = np.moveaxis(values, axis, 0)
    count = values.shape[0]
    running = np.concatenate([np.zeros((1, *values.shape[1:])), np.cumsum(values, axis=0)])
    edges = np.linspace(0.0, count, target + 1)
    texel = np.minimum(edges.astype(int), count - 1)
    fraction = (edges - texel).reshape(-1, *([1] * (values.ndim - 1)))
    at_edges = running[texel] + fraction * values[texel]
    return np.moveaxis((at_edges[1:] - at_edges[:-1]) * (target / count), 0, axis)
