"""Read the MERL isotropic BRDF format (Matusik, Pfister, Brand & McMillan 2003).

Three int32 (little-endian) dimensions 90, 90, 180, then 3 × 90·90·180 float64: all red, then
green, then blue; within a channel the index is (θh, θd, φd) with φd fastest. Stored values times
the published scales 1/1500, 1.15/1500, 1.66/1500 are the BRDF (sr⁻¹). Sample angles (the bins'
lower edges, as the format's lookup floors): θh = (i/90)² · 90° (the format's square-root mapping),
θd = j°, φd = k° (φd in [0°, 180°) by reciprocity). Negative values mark samples never measured.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

DIMENSIONS = (90, 90, 180)
SCALES = (1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0)
FILE_BYTES = 12 + 8 * 3 * 90 * 90 * 180


@dataclass(frozen=True)
class MerlBRDF:
    """The BRDF per channel at every sample, shape (3, 90, 90, 180) in (θh, θd, φd) order."""

    values: np.ndarray


def load_merl(path: str | Path, field: str = "merl") -> MerlBRDF:
    """Read and check a MERL .binary file; errors name `field`."""
    try:
        path = Path(path)
        size = path.stat().st_size
        if size != FILE_BYTES:
            raise InputError(f"is {size} bytes; a MERL isotropic BRDF (90×90×180, 3 channels) is {FILE_BYTES}", field)
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read {str(path)!r}: {exc.strerror or exc}", field) from None
    return decode_merl(data, field)


def decode_merl(data: bytes, field: str = "merl") -> MerlBRDF:
    """Check and decode a MERL file's bytes (module docstring)."""
    if len(data) != FILE_BYTES:
        raise InputError(f"is {len(data)} bytes; a MERL isotropic BRDF (90×90×180, 3 channels) is {FILE_BYTES}", field)
    dimensions = tuple(int(d) for d in np.frombuffer(data, "<i4", 3))
    if dimensions != DIMENSIONS:
        raise InputError(f"has dimensions {dimensions}, not MERL's {DIMENSIONS}", field)
    values = np.frombuffer(data, "<f8", offset=12).reshape(3, *DIMENSIONS) * np.asarray(SCALES)[:, None, None, None]
    if not np.all(np.isfinite(values)):
        raise InputError("contains NaN or Inf values", field)
    return MerlBRDF(values)


def sample_angles() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """θh (90,), θd (90,), φd (180,) in radians at the samples (module docstring)."""
    theta_h = (np.arange(90) / 90.0) ** 2 * (np.pi / 2.0)
    return theta_h, np.radians(np.arange(90.0)), np.radians(np.arange(180.0))


def directions(theta_h: np.ndarray, theta_d: np.ndarray, phi_d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit l and v (..., 3) in the local frame (n = z) of half/difference angles, with φh = 0:
    the difference vector (θd, φd) about h, rotated by θh about the binormal y; v mirrors l about h."""
    d = np.stack(
        np.broadcast_arrays(np.sin(theta_d) * np.cos(phi_d), np.sin(theta_d) * np.sin(phi_d), np.cos(theta_d)), -1
    )
    c, s = np.cos(theta_h)[..., None], np.sin(theta_h)[..., None]
    l = np.concatenate([d[..., :1] * c + d[..., 2:] * s, d[..., 1:2], -d[..., :1] * s + d[..., 2:] * c], axis=-1)
    h = np.concatenate([s, np.zeros_like(s), c], axis=-1) * np.ones_like(l)
    v = 2.0 * np.sum(h * l, axis=-1, keepdims=True) * h - l
    return l, v
