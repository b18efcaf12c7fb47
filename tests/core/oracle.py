"""An independent, deliberately plain evaluation of the seed's model on an exact sphere.

Written from the seed's eq. 2-5 and docs/model.md ("The model") without calling ndfshade's model, frame or
sampling code, so the reference renderer is checked against a second implementation, not against itself.
"""

from __future__ import annotations

import math

import numpy as np


def srgb(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def bilinear(img: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Texel (i, j) centre at x = (2j+1)/W − 1, y = 1 − (2i+1)/H; clamp at the edges."""
    h, w = img.shape[:2]
    fj = (x + 1) * w / 2 - 0.5
    fi = (1 - y) * h / 2 - 0.5
    j0, i0 = np.floor(fj).astype(int), np.floor(fi).astype(int)
    a, b = (fj - j0)[:, None], (fi - i0)[:, None]
    J0, J1 = np.clip(j0, 0, w - 1), np.clip(j0 + 1, 0, w - 1)
    I0, I1 = np.clip(i0, 0, h - 1), np.clip(i0 + 1, 0, h - 1)
    return img[I0, J0] * (1 - a) * (1 - b) + img[I0, J1] * a * (1 - b) + img[I1, J0] * (1 - a) * b + img[I1, J1] * a * b


def render_sphere(
    ndf: np.ndarray,
    size: int,
    light_dir,
    li: float,
    ka,
    kd,
    ks,
    f0,
    axis=(0.0, 1.0, 0.0),
    eye=(0.0, 0.0, 4.0),
    yfov_deg=30.0,
    shadowing=True,
    fresnel=True,
) -> tuple[np.ndarray, np.ndarray]:
    """Linear RGB image and coverage of a unit sphere at the origin, camera on +z looking at it."""
    eye = np.asarray(eye, float)
    tan_half = math.tan(math.radians(yfov_deg) / 2)
    j, i = np.meshgrid(np.arange(size), np.arange(size))
    dx = (2 * (j + 0.5) / size - 1) * tan_half
    dy = (1 - 2 * (i + 0.5) / size) * tan_half
    d = np.stack([dx, dy, -np.ones_like(dx)], -1).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    # |eye + s d|² = 1
    bq = d @ eye
    disc = bq * bq - (eye @ eye - 1)
    hit = disc > 0
    s = -bq - np.sqrt(np.where(hit, disc, 0))
    p = eye + s[:, None] * d
    n = p / np.linalg.norm(p, axis=1, keepdims=True)
    v = -d
    l = np.asarray(light_dir, float) / np.linalg.norm(light_dir)
    nl, nv = n @ l, np.sum(n * v, 1)
    hvec = l + v
    h = hvec / np.linalg.norm(hvec, axis=1, keepdims=True)
    nh, hv = np.sum(n * h, 1), h @ l
    a = np.asarray(axis, float)
    t = a - (n @ a)[:, None] * n
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    bt = np.cross(n, t)
    p_h = bilinear(ndf, np.sum(h * t, 1), np.sum(h * bt, 1))
    g = np.minimum(1, np.minimum(2 * nh * nv / hv, 2 * nh * nl / hv)) if shadowing else np.ones_like(nl)
    f0 = np.asarray(f0, float)
    f = f0 + (1 - f0) * ((1 - hv) ** 5)[:, None] if fresnel else np.ones((len(nl), 3))
    with np.errstate(divide="ignore", invalid="ignore"):  # masked below where n·l or n·v ≤ 0
        S = li * g[:, None] * f / (math.pi * nl * nv)[:, None]
    spec = np.nan_to_num(np.asarray(ks) * S * p_h * nl[:, None])
    lit = (nl > 0) & (nv > 0)
    out = np.asarray(ka, float) + np.where(
        lit[:, None],
        np.asarray(kd) / math.pi * li * nl[:, None] + spec,
        np.where((nl > 0)[:, None], np.asarray(kd) / math.pi * li * np.maximum(nl, 0)[:, None], 0),
    )
    out = np.where(hit[:, None], out, 0.0)
    return out.reshape(size, size, 3), hit.reshape(size, size)
