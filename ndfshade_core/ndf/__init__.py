"""NDF images: loading, the orthographic hemisphere projection, normalization, presets.

The painted NDF p(h) lives in a square-ish bitmap; DESIGN §2 fixes how a pixel maps to a
half vector and how the bitmap is normalized so that ∫ p(h)(n·h) dω = 1.
"""

from .io import load_ndf, decode_ndf_bytes
from .normalize import NormalizedNDF, normalize_ndf, LUMINANCE_WEIGHTS, NORMALIZE_MODES
from .projection import disk_mask, pixel_centres, texel_area, half_vector_from_xy
from .sampling import sample_bilinear
from . import presets

__all__ = [
    "load_ndf", "decode_ndf_bytes", "NormalizedNDF", "normalize_ndf", "LUMINANCE_WEIGHTS",
    "NORMALIZE_MODES", "disk_mask", "pixel_centres", "texel_area", "half_vector_from_xy",
    "sample_bilinear", "presets",
]
