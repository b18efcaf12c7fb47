"""Points on the visible part of a mesh's front-facing triangles, each weighted by the screen area it
stands for: the samples of the auto tier's prediction (`auto.predict_psnr`, docs/tiers.md "The auto tier").

Triangles are clipped to the view frustum in homogeneous clip space (the four sides and the near
plane; the far plane already encloses the mesh's bounding sphere), so a triangle with corners off
screen or behind the camera adds the part of it that GL rasterizes instead of nothing. Each clipped
polygon is fanned into pieces; a piece covering more than 1/`SPLIT_FRACTION` of the screen is split
into k² congruent (in object space) triangles so that none does, and each triangle is sampled at its
centroid and edge midpoints. Clipping is linear in clip space, which is linear in object space, so every
point carries barycentrics with respect to its original triangle's corners (interpolating attributes
there is what GL's perspective-correct interpolation does) and the screen areas of the pieces sum to
the clipped triangle's.
"""

from __future__ import annotations

import numpy as np

from ..mesh.data import MeshData
from ..scene import Scene
from ..shading import normalize
from .camera import clip_planes, projection_matrix, view_matrix

MAX_TRIANGLES = 6000  # sampled triangles (a fixed-seed subset of larger meshes)
SPLIT_FRACTION = 64  # no sampled triangle covers more than 1/64 of the screen (a full-screen one: 8 × 8 splits)
# inside the frustum: plane · (x, y, z, w) ≥ 0 (left, right, bottom, top, near)
_PLANES = np.array([[1.0, 0, 0, 1], [-1.0, 0, 0, 1], [0, 1.0, 0, 1], [0, -1.0, 0, 1], [0, 0, 1.0, 1]])
_PATTERN = np.array([[1 / 3, 1 / 3, 1 / 3], [0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5]])


def screen_samples(scene: Scene, mesh: MeshData) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(projected pixel area per sample (S,), its triangle's corner indices (S, 3), its barycentrics
    (S, 3)) over the front-facing triangles' parts inside the view; None when nothing is covered."""
    camera = scene.camera
    centre, radius = mesh.bounding_sphere
    near, far = clip_planes(camera, centre, radius)
    matrix = projection_matrix(camera, scene.width / scene.height, near, far) @ view_matrix(camera)
    vertices = mesh.vertices.astype(np.float64)
    clip = np.c_[vertices, np.ones(len(vertices))] @ matrix.T
    faces = mesh.faces
    scale = 1.0
    if len(faces) > MAX_TRIANGLES:
        faces = faces[np.random.default_rng(0).choice(len(faces), MAX_TRIANGLES, replace=False)]
        scale = len(mesh.faces) / MAX_TRIANGLES
    face_normal = np.mean(normalize(mesh.normals.astype(np.float64))[faces], axis=1)
    facing = np.einsum("tc,tc->t", face_normal, np.asarray(camera.eye) - vertices[faces].mean(axis=1)) > 0
    faces = faces[facing]
    piece_face, piece_bary = _clip(clip[faces])
    half = 0.5 * np.array([scene.width, scene.height], dtype=np.float64)
    corner_clip = clip[faces]
    area = _screen_area(piece_bary, corner_clip[piece_face], half)
    keep = area > 0
    piece_face, piece_bary, area = piece_face[keep], piece_bary[keep], area[keep]
    splits = np.ceil(np.sqrt(area * SPLIT_FRACTION / (scene.width * scene.height))).astype(int)
    weights, owners, barys = [], [], []
    for k in np.unique(splits):
        chosen = splits == k
        sub = np.einsum("skj,pjc->pskc", _split_pattern(int(k)), piece_bary[chosen]).reshape(-1, 3, 3)
        owner = np.repeat(piece_face[chosen], k * k)
        sub_area = _screen_area(sub, corner_clip[owner], half)
        weights.append(np.repeat(sub_area * scale / len(_PATTERN), len(_PATTERN)))
        owners.append(np.repeat(owner, len(_PATTERN)))
        barys.append(np.einsum("qj,pjc->pqc", _PATTERN, sub).reshape(-1, 3))
    if not weights or not np.sum(np.concatenate(weights)) > 0:
        return None
    return np.concatenate(weights), faces[np.concatenate(owners)], np.concatenate(barys)


def _clip(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The parts of triangles (T, 3, 4 clip coordinates) inside the frustum, as triangles: (the index of
    each piece's triangle (P,), its corners' barycentrics (P, 3, 3))."""
    distance = corners @ _PLANES.T  # (T, 3 corners, 5 planes)
    inside = np.all(distance >= 0, axis=(1, 2))
    crossing = ~inside & ~np.any(np.all(distance < 0, axis=1), axis=1)
    faces, barys = [np.flatnonzero(inside)], [np.broadcast_to(np.eye(3), (int(inside.sum()), 3, 3))]
    for index in np.flatnonzero(crossing):
        polygon = _clip_polygon(np.eye(3), distance[index])
        fan = [(polygon[0], polygon[i], polygon[i + 1]) for i in range(1, len(polygon) - 1)]
        faces.append(np.full(len(fan), index))
        barys.append(np.array(fan).reshape(-1, 3, 3))
    return np.concatenate(faces), np.concatenate(barys)


def _clip_polygon(polygon: np.ndarray, corner_distance: np.ndarray) -> list[np.ndarray]:
    """Sutherland–Hodgman: a polygon (its vertices' barycentrics) cut by each plane in turn; a vertex's
    distance to a plane is linear in its barycentrics (`corner_distance`: the corners', 3 × 5)."""
    vertices = list(polygon)
    for plane in range(corner_distance.shape[1]):
        d = [float(v @ corner_distance[:, plane]) for v in vertices]
        cut = []
        for i, (v, dv) in enumerate(zip(vertices, d)):
            w, dw = vertices[(i + 1) % len(vertices)], d[(i + 1) % len(vertices)]
            if dv >= 0:
                cut.append(v)
            if (dv >= 0) != (dw >= 0):
                cut.append(v + (w - v) * (dv / (dv - dw)))
        vertices = cut
        if len(vertices) < 3:
            return []
    return vertices


def _split_pattern(k: int) -> np.ndarray:
    """A triangle split into k² congruent ones: (k², 3 corners, 3 barycentrics of the whole)."""
    point = lambda i, j: (i / k, j / k, 1.0 - (i + j) / k)  # noqa: E731
    up = [(point(i, j), point(i + 1, j), point(i, j + 1)) for i in range(k) for j in range(k - i)]
    down = [(point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)) for i in range(k) for j in range(k - i - 1)]
    return np.array(up + down)


def _screen_area(bary: np.ndarray, corner_clip: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Pixel area of triangles (P, 3, 3 barycentrics) of triangles whose corners are (P, 3, 4) in clip space."""
    clip = np.einsum("pkj,pjc->pkc", bary, corner_clip)
    w = np.maximum(clip[..., 3:], 1e-300)
    a, b, c = (clip[:, k, :2] / w[:, k] * half for k in range(3))
    return 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
