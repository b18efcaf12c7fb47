"""`infer --merl`: the model's NDF, kd and ks from a measured isotropic BRDF (docs/model.md, "Paint by example").

The model's BRDF is f = kd/π + ks · G F / (c (n·l)(n·v)) · p(h) = kd/π + q(θh) · g(l, v), with g the
model's S per unit Li (`shading.s_factor`) and q = ks p. That is the distribution-based relation of
Ashikhmin & Premože 2007 (p read off the BRDF once the other factors are divided out), taken as a
least squares over all samples with θd ≤ MAX_THETA_D and n·l, n·v ≥ cos MAX_THETA rather than on
the retro-reflection alone: per channel, kd and the 90 values q(θh_i) ≥ 0 minimize the residual
relative to f + the median of f (so the lobe's tail counts, not its peak alone), a tiny difference
prior filling θh bins with no sample. One grey p comes from the channels' luminance; each channel's
ks is its q's best scale of that grey shape, times the NDF's normalization.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sparse

from ..analysis.fit import Fit, fit_ndf
from ..errors import InputError
from ..imageio import encode_png16
from ..material import MAX_COEFFICIENT, Material
from ..ndf.normalize import LUMINANCE_WEIGHTS
from ..ndf.projection import disk_mask, pixel_centres
from ..options import RenderOptions
from ..shading import s_factor
from .merl import MerlBRDF, directions, sample_angles
from .solve import nonnegative_solve

MAX_THETA_D = np.radians(60.0)
MAX_THETA = np.radians(80.0)
PRIOR_WEIGHT = 1e-3
DEFAULT_MATERIAL = Material(ndf_image=b"", name="measured", specular_convention="microfacet")


@dataclass(frozen=True)
class MerlInference:
    """The fitted material, the analytic fits of its NDF, the profile q(θh) per channel (3, 90),
    the number of samples used and the relative residual of the weighted fit."""

    material: Material
    fits: list[Fit]
    profile: np.ndarray
    samples: int
    relative_residual: float


def infer_from_merl(merl: MerlBRDF, material: Material | None = None, size: int = 128) -> MerlInference:
    """Fit kd, ks and p (module docstring); `material` gives f0, the switches and the convention."""
    base = DEFAULT_MATERIAL if material is None else material
    if base.shadowing and base.masking == "ndf":
        raise InputError("--merl fits with V-groove shadowing or none, not the NDF's own masking", "shadowing")
    theta_h, theta_d, phi_d = sample_angles()
    th, td, pd = np.meshgrid(theta_h, theta_d[theta_d <= MAX_THETA_D], phi_d, indexing="ij")
    l, v = directions(th, td, pd)
    nl, nv = l[..., 2], v[..., 2]
    nh, hv = np.cos(th), np.cos(td)
    terms = RenderOptions(tier="reference").terms(replace(base, masking="vgroove"))
    g = s_factor(nl, nv, nh, hv, np.ones(3), np.asarray(base.f0, dtype=np.float64), terms)
    measured = np.moveaxis(merl.values[:, :, : td.shape[1], :], 0, -1)
    valid = (nl >= np.cos(MAX_THETA)) & (nv >= np.cos(MAX_THETA)) & np.all(measured >= 0, axis=-1)
    if not np.any(valid):
        raise InputError("has no measured sample in the fitted range", "merl")
    bins = np.broadcast_to(np.arange(len(theta_h))[:, None, None], th.shape)[valid]
    kd, profile, residual, total = np.zeros(3), np.zeros((3, len(theta_h))), 0.0, 0.0
    for c in range(3):
        f = measured[..., c][valid]
        weight = 1.0 / (f + float(np.median(f)) + 1e-12)
        kd[c], profile[c], r, t = _fit_channel(f, g[..., c][valid], bins, weight, len(theta_h))
        residual, total = residual + r, total + t
    grey = LUMINANCE_WEIGHTS @ profile
    if not np.any(grey > 0):
        raise InputError("has no specular lobe the model can fit", "merl")
    shares = profile @ grey / float(grey @ grey)
    bitmap = _bitmap(theta_h, grey, size)
    candidate = replace(base, ndf_image=encode_png16(bitmap), name=base.name, ndf_normalize="luminance")
    data = candidate.normalized_ndf().data
    scale = float(bitmap.sum() / data.sum())
    fitted = replace(
        candidate,
        kd=tuple(float(min(k, MAX_COEFFICIENT)) for k in kd),  # type: ignore[arg-type]
        ks=tuple(float(min(s * scale, MAX_COEFFICIENT)) for s in shares),  # type: ignore[arg-type]
    )
    fits = [fit_ndf(data, model) for model in ("ggx", "beckmann")]
    return MerlInference(fitted, fits, profile, int(np.count_nonzero(valid)), float(np.sqrt(residual / total)))


def _fit_channel(
    f: np.ndarray, g: np.ndarray, bins: np.ndarray, weight: np.ndarray, count: int
) -> tuple[float, np.ndarray, float, float]:
    """kd ≥ 0 and q ≥ 0 per θh bin minimizing Σ (w (kd/π + q g − f))² (+ the small prior); returns
    kd, q, the weighted residual's and the weighted data's squared norms."""
    rows = np.arange(len(f))
    matrix = sparse.csr_matrix(
        (
            np.concatenate([weight / np.pi, weight * g]),
            (np.concatenate([rows, rows]), np.concatenate([0 * rows, 1 + bins])),
        ),
        shape=(len(f), count + 1),
    )
    rhs = weight * f
    normal = (matrix.T @ matrix).tocsc()
    differences = sparse.diags([np.ones(count - 1), -np.ones(count - 1)], [1, 2], shape=(count - 1, count + 1))
    scale = float(np.sqrt(normal.diagonal()[1:].mean()))
    x = nonnegative_solve(
        (normal + (PRIOR_WEIGHT * scale) ** 2 * (differences.T @ differences)).tocsc(), matrix.T @ rhs
    )
    return float(x[0]), x[1:], float(np.sum((matrix @ x - rhs) ** 2)), float(np.sum(rhs**2))


def _bitmap(theta_h: np.ndarray, grey: np.ndarray, size: int) -> np.ndarray:
    """The profile as an isotropic size×size×3 NDF: each texel centre's θh = asin(r), linear between bins."""
    x, y = pixel_centres(size, size)
    r = np.sqrt(x * x + y * y)
    inside = disk_mask(size, size) & (r < 1.0)
    p = np.where(inside, np.interp(np.arcsin(np.minimum(r, 1.0)), theta_h, grey), 0.0)
    return np.repeat(p[..., None], 3, axis=2)
