"""Least-squares fit of anisotropic GGX and Beckmann NDFs (αx, αy, rotation) to a painted NDF.

The target is the normalized NDF's Rec. 709 luminance at the texel centres inside the disk,
where an analytic D normalized as ∫ D (n·h) dω = 1 is compared directly (docs/model.md,
"Normalization": that is the disk integral of p). The residual is D − p in those samples;
the error reported is the relative L2 ‖D − p‖ / ‖p‖. scipy.optimize.least_squares (trust
region reflective) over log α and the rotation, started from the slope covariance of p.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from ..colour import display_values
from ..errors import InputError
from ..imageio import encode_png16
from ..material import Material
from ..metrics import psnr
from ..ndf.projection import disk_mask, pixel_centres
from ..ndf.resample import for_analysis
from ..options import RenderOptions
from ..render import render
from ..render.reference import Checkpoint
from ..scene import Scene

MODELS = ("ggx", "beckmann")
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
ALPHA_BOUNDS = (1e-3, 10.0)


def analytic_ndf(model: str, x: np.ndarray, y: np.ndarray, ax: float, ay: float, rotation: float = 0.0) -> np.ndarray:
    """D at disk coordinates (x, y) = (h·t, h·b); αx along the tangent turned by `rotation` (radians)."""
    c, s = np.cos(rotation), np.sin(rotation)
    u, w = c * x + s * y, -s * x + c * y
    z2 = np.maximum(1.0 - x * x - y * y, 1e-12)
    e = (u * u / (ax * ax) + w * w / (ay * ay)) / z2
    if model == "ggx":
        return 1.0 / (np.pi * ax * ay * z2 * z2 * (1.0 + e) ** 2)
    if model == "beckmann":
        return np.exp(-np.minimum(e, 700.0)) / (np.pi * ax * ay * z2 * z2)
    raise InputError(f"unknown model {model!r} (use one of {', '.join(MODELS)})", "model")


@dataclass(frozen=True)
class Fit:
    """One fitted model: roughness along its axes, the axes' rotation from t, the error."""

    model: str
    alpha_x: float
    alpha_y: float
    rotation_deg: float
    relative_l2: float

    def to_json(self) -> dict:
        return {
            "model": self.model,
            "alpha_x": self.alpha_x,
            "alpha_y": self.alpha_y,
            "rotation_deg": self.rotation_deg,
            "relative_l2": self.relative_l2,
        }


def _samples(ndf: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    height, width = ndf.shape[:2]
    x, y = pixel_centres(height, width)
    inside = disk_mask(height, width) & (x * x + y * y < 1.0)
    p = np.asarray(ndf, dtype=np.float64)[..., :3] @ LUMINANCE
    return x[inside], y[inside], p[inside]


def _start(x: np.ndarray, y: np.ndarray, p: np.ndarray) -> np.ndarray:
    """log αx, log αy, rotation from the covariance of the slopes (x/z, y/z) under p dx dy."""
    z = np.sqrt(np.maximum(1.0 - x * x - y * y, 1e-12))
    sx, sy = x / z, y / z
    w = p / p.sum()
    cov = np.array([[w @ (sx * sx), w @ (sx * sy)], [w @ (sx * sy), w @ (sy * sy)]])
    values, vectors = np.linalg.eigh(cov)
    alphas = np.clip(np.sqrt(2.0 * np.maximum(values[::-1], 1e-8)), *ALPHA_BOUNDS)
    major = vectors[:, 1]
    return np.array([np.log(alphas[0]), np.log(alphas[1]), np.arctan2(major[1], major[0])])


def fit_ndf(ndf: np.ndarray, model: str, checkpoint: Checkpoint | None = None) -> Fit:
    """Fit `model` ("ggx" or "beckmann") to a normalized H×W×3 NDF; refuses an empty one. `checkpoint`
    is called before each evaluation of the residual (it raises to stop the fit)."""
    if model not in MODELS:
        raise InputError(f"unknown model {model!r} (use one of {', '.join(MODELS)})", "model")
    x, y, p = _samples(ndf)
    norm = float(np.sqrt(np.sum(p * p)))
    if not np.isfinite(norm) or norm == 0.0:
        raise InputError("NDF is empty: nothing to fit (paint inside the circle)", "ndf.image")

    def residual(q: np.ndarray) -> np.ndarray:
        if checkpoint is not None:
            checkpoint()
        return (analytic_ndf(model, x, y, np.exp(q[0]), np.exp(q[1]), q[2]) - p) / norm

    low, high = np.log(ALPHA_BOUNDS)
    result = least_squares(
        residual,
        _start(x, y, p),
        bounds=([low, low, -np.pi], [high, high, np.pi]),
        x_scale=[0.3, 0.3, 0.3],
        method="trf",
    )
    ax, ay, rotation = float(np.exp(result.x[0])), float(np.exp(result.x[1])), float(result.x[2])
    if ay > ax:  # report αx ≥ αy with the rotation of the αx axis, in (−90°, 90°]
        ax, ay, rotation = ay, ax, rotation + np.pi / 2
    rotation_deg = float((np.degrees(rotation) + 90.0) % 180.0 - 90.0)
    if rotation_deg == -90.0:
        rotation_deg = 90.0
    return Fit(model, ax, ay, rotation_deg, float(np.sqrt(np.sum(residual(result.x) ** 2))))


def fit_material(material: Material, models: Iterable[str] = MODELS, checkpoint: Checkpoint | None = None) -> list[Fit]:
    """Fits of each model to a material's normalized NDF (`ndf.resample.for_analysis` of it); `checkpoint`: fit_ndf."""
    ndf = for_analysis(material.normalized_ndf().data)
    return [fit_ndf(ndf, model, checkpoint) for model in models]


def fitted_bitmap(fit: Fit, height: int, width: int) -> np.ndarray:
    """The fitted D sampled at the texel centres of an H×W NDF (0 outside the disk), grey RGB."""
    x, y = pixel_centres(height, width)
    inside = disk_mask(height, width) & (x * x + y * y < 1.0)
    d = np.where(inside, analytic_ndf(fit.model, x, y, fit.alpha_x, fit.alpha_y, np.radians(fit.rotation_deg)), 0.0)
    return np.repeat(d[..., None], 3, axis=2)


def render_psnr(material: Material, fit: Fit, size: int = 96, checkpoint: Checkpoint | None = None) -> float:
    """PSNR (dB, display values) of a reference render of the fitted NDF against the painted
    one: the material's own terms and tint-free luminance, on the default sphere and lights (both
    NDFs at `ndf.resample.for_analysis`' size); the renders call `checkpoint` (`render`)."""
    ndf = for_analysis(material.normalized_ndf().data)
    grey = np.repeat((ndf @ LUMINANCE)[..., None], 3, axis=2)
    scene = Scene(width=size, height=size)
    images = [
        render(
            scene,
            replace(material, ndf_image=encode_png16(image / image.max()), ndf_normalize="luminance"),
            RenderOptions(tier="reference"),
            checkpoint=checkpoint,
        )
        for image in (grey, fitted_bitmap(fit, *ndf.shape[:2]))
    ]
    return psnr(display_values(images[0][..., :3]), display_values(images[1][..., :3]))
