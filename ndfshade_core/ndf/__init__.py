"""NDF images: loading, the orthographic hemisphere projection, normalization, presets.

The painted NDF p(h) lives in a square-ish bitmap; `projection.py` fixes how a pixel maps to
a half vector, `normalize.py` how the bitmap is scaled so that ∫ p(h)(n·h) dω = 1.
"""

from .io import load_ndf, decode_ndf_bytes
from .normalize import NormalizedNDF, normalize_ndf, LUMINANCE_WEIGHTS, NORMALIZE_MODES
from .projection import disk_mask, pixel_centres, half_vector_from_xy
from .sampling import sample_bilinear
from . import presets

__all__ = [
    "load_ndf", "decode_ndf_bytes", "NormalizedNDF", "normalize_ndf", "LUMINANCE_WEIGHTS",
    "NORMALIZE_MODES", "disk_mask", "pixel_centres", "half_vector_from_xy",
    "sample_bilinear", "presets",
]
