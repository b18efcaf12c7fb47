"""NDF images: loading, the orthographic hemisphere projection, normalization, presets.

The painted NDF p(h) lives in a square-ish bitmap; `projection.py` fixes how a pixel maps to
a half vector, `normalize.py` how the bitmap is scaled so that ∫ p(h)(n·h) dω = 1.
"""

from . import presets
from .io import decode_ndf_bytes, load_ndf
from .normalize import LUMINANCE_WEIGHTS, NORMALIZE_MODES, NormalizedNDF, normalize_ndf
from .projection import disk_mask, half_vector_from_xy, pixel_centres
from .sampling import sample_bilinear

__all__ = [
    "load_ndf",
    "decode_ndf_bytes",
    "NormalizedNDF",
    "normalize_ndf",
    "LUMINANCE_WEIGHTS",
    "NORMALIZE_MODES",
    "disk_mask",
    "pixel_centres",
    "half_vector_from_xy",
    "sample_bilinear",
    "presets",
]
