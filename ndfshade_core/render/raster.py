"""Exact float64 G-buffer: for each pixel centre, the nearest triangle its camera ray hits.

No GL involved, so the reference is independent of the renderers it judges. Triangles
are projected to find the pixel centres their screen box covers; each candidate ray is
intersected with its triangle (Möller–Trumbore, float64), giving perspective-correct
barycentrics and depth; the nearest hit per pixel wins. One sample per pixel, no culling.
Candidates go in chunks (the same hits whatever their size), with a `checkpoint` called before each
(it raises to stop the work, as `reference` says).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from ..scene import Camera
from .camera import basis

CANDIDATES_PER_CHUNK = 1 << 16  # pixel × triangle candidates per chunk: about 40 ms here
BARYCENTRIC_TOLERANCE = 1e-12


@dataclass(frozen=True)
class GBuffer:
    """Per-pixel hit: triangle index (−1 = background), barycentrics (w0, w1, w2), distance."""

    triangle: np.ndarray  # (H, W) int64
    barycentric: np.ndarray  # (H, W, 3) float64
    distance: np.ndarray  # (H, W) float64, along the unit ray

    @property
    def coverage(self) -> np.ndarray:
        """True where a triangle was hit."""
        return self.triangle >= 0

    def interpolate(self, faces: np.ndarray, attribute: np.ndarray) -> np.ndarray:
        """Per-vertex attribute interpolated at the covered pixels, shape (covered, C)."""
        covered = self.coverage
        corners = attribute[faces[self.triangle[covered]]]  # (N, 3, C)
        return np.einsum("nk,nkc->nc", self.barycentric[covered], corners)


def rasterize(
    vertices: np.ndarray,
    faces: np.ndarray,
    camera: Camera,
    width: int,
    height: int,
    checkpoint: Callable[[], None] | None = None,
) -> GBuffer:
    """Ray-cast every pixel centre against the triangles it may hit (`checkpoint`: module docstring)."""
    right, up, backward = basis(camera)
    eye = np.asarray(camera.eye, dtype=np.float64)
    # Camera-space vertices: x right, y up, looking down −z.
    relative = np.asarray(vertices, dtype=np.float64) - eye
    cam = np.stack([relative @ right, relative @ up, relative @ backward], axis=-1)
    tan_half = math.tan(math.radians(camera.yfov_deg) / 2.0)
    aspect = width / height

    triangles = cam[faces]  # (F, 3, 3)
    depth = -triangles[..., 2]
    in_front = np.all(depth > 1e-12, axis=1)
    safe_depth = np.where(depth > 1e-12, depth, 1.0)
    # Continuous pixel coordinates: column j's centre is at j + 0.5, row 0 at the top.
    px = (triangles[..., 0] / safe_depth / (tan_half * aspect) + 1.0) * 0.5 * width
    py = (1.0 - triangles[..., 1] / safe_depth / tan_half) * 0.5 * height
    col0 = np.where(in_front, np.ceil(px.min(axis=1) - 0.5), 0).clip(0, width)
    col1 = np.where(in_front, np.floor(px.max(axis=1) - 0.5), width - 1).clip(-1, width - 1)
    row0 = np.where(in_front, np.ceil(py.min(axis=1) - 0.5), 0).clip(0, height)
    row1 = np.where(in_front, np.floor(py.max(axis=1) - 0.5), height - 1).clip(-1, height - 1)
    cols = (col1 - col0 + 1).clip(0).astype(np.int64)
    rows = (row1 - row0 + 1).clip(0).astype(np.int64)
    counts = cols * rows

    best = np.full(width * height, np.inf)
    best_triangle = np.full(width * height, -1, dtype=np.int64)
    best_bary = np.zeros((width * height, 2))
    pixel_x = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * tan_half * aspect
    pixel_y = (1.0 - 2.0 * (np.arange(height) + 0.5) / height) * tan_half

    for chunk in _chunks(counts):
        if checkpoint is not None:
            checkpoint()
        tri = np.repeat(chunk, counts[chunk])
        offset = np.arange(tri.size) - np.repeat(np.cumsum(counts[chunk]) - counts[chunk], counts[chunk])
        col = col0[tri].astype(np.int64) + offset % cols[tri]
        row = row0[tri].astype(np.int64) + offset // cols[tri]
        direction = np.stack([pixel_x[col], pixel_y[row], -np.ones(tri.size)], axis=-1)
        direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
        distance, b1, b2 = _intersect(direction, triangles[tri])
        hit = np.isfinite(distance)
        if not np.any(hit):
            continue
        pixel = (row * width + col)[hit]
        distance, b1, b2, tri = distance[hit], b1[hit], b2[hit], tri[hit]
        order = np.lexsort((distance, pixel))
        first = np.ones(order.size, dtype=bool)
        first[1:] = pixel[order][1:] != pixel[order][:-1]
        winners = order[first]
        pixel = pixel[winners]
        closer = distance[winners] < best[pixel]
        target = pixel[closer]
        chosen = winners[closer]
        best[target] = distance[chosen]
        best_triangle[target] = tri[chosen]
        best_bary[target] = np.stack([b1[chosen], b2[chosen]], axis=-1)

    barycentric = np.concatenate([1.0 - best_bary.sum(axis=1, keepdims=True), best_bary], axis=1)
    barycentric[best_triangle < 0] = 0.0
    return GBuffer(
        best_triangle.reshape(height, width), barycentric.reshape(height, width, 3), best.reshape(height, width)
    )


def _chunks(counts: np.ndarray) -> Iterator[np.ndarray]:
    """Triangle index arrays whose candidate totals stay near CANDIDATES_PER_CHUNK."""
    nonempty = np.flatnonzero(counts)
    if nonempty.size == 0:
        return
    running = np.cumsum(counts[nonempty])
    bins = running // CANDIDATES_PER_CHUNK
    edges = np.flatnonzero(np.diff(bins)) + 1
    yield from np.split(nonempty, edges)


def _intersect(direction: np.ndarray, triangle: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Möller–Trumbore for rays from the origin; distance is inf where there is no hit."""
    p0, p1, p2 = triangle[:, 0], triangle[:, 1], triangle[:, 2]
    e1, e2 = p1 - p0, p2 - p0
    pvec = np.cross(direction, e2)
    det = np.einsum("ij,ij->i", e1, pvec)
    valid = np.abs(det) > 1e-300
    inv = np.divide(1.0, det, out=np.zeros_like(det), where=valid)
    tvec = -p0
    b1 = np.einsum("ij,ij->i", tvec, pvec) * inv
    qvec = np.cross(tvec, e1)
    b2 = np.einsum("ij,ij->i", direction, qvec) * inv
    distance = np.einsum("ij,ij->i", e2, qvec) * inv
    tol = -BARYCENTRIC_TOLERANCE
    hit = valid & (b1 >= tol) & (b2 >= tol) & (b1 + b2 <= 1.0 - tol) & (distance > 0)
    return np.where(hit, distance, np.inf), b1, b2
