"""Normals recomputed by crease angle: smooth across gentle edges, split vertices at sharp ones.

Each triangle corner joins the corners of the neighbouring triangles around the same point
when the edge between the two triangles bends by less than the threshold (the angle between
their face normals). Every connected group of corners around a point becomes one vertex
whose normal is the area-weighted sum of its triangles' normals (as in `clean`). Triangles
meet where their corners share a *position*, so a UV seam neither stops nor splits smoothing;
vertices keep their UVs. Unlike trimesh's `smooth_shade`, which smooths whole face groups,
the grouping is per point, so a crease that fades out along a surface stays sharp where it is.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .clean import identical_rows, row_keys
from .data import MeshData

NEXT_CORNER = np.array([1, 2, 0])


def smooth_by_angle(mesh: MeshData, angle_deg: float) -> MeshData:
    """`mesh` with normals smoothed across edges bending less than `angle_deg`, split at the others."""
    vertices, faces = mesh.vertices, mesh.faces
    corners = len(faces) * 3
    cross = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    unit = cross / np.linalg.norm(cross, axis=1, keepdims=True)
    positions = vertices + 0.0  # −0 and +0 are one point
    position, point_first = identical_rows(positions, row_keys(positions))
    point = position[faces]  # (F, 3) position id of each corner
    first = np.arange(corners)  # edge k of face f runs from
    second = (first.reshape(-1, 3) - np.arange(3) + NEXT_CORNER).ravel()  # corner 3f+k to the next corner
    a, b = point.ravel(), point[:, NEXT_CORNER].ravel()
    key = np.minimum(a, b).astype(np.int64) * len(point_first) + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    pair = np.flatnonzero(key[order][1:] == key[order][:-1])  # consecutive records of one edge
    left, right = order[pair], order[pair + 1]
    smooth = (unit[left // 3] * unit[right // 3]).sum(axis=1) > np.cos(np.radians(angle_deg))
    left, right = left[smooth], right[smooth]
    same = a[left] == a[right]  # both edges run the same way
    links_from = np.concatenate([first[left], second[left]])
    links_to = np.concatenate(
        [np.where(same, first[right], second[right]), np.where(same, second[right], first[right])]
    )
    graph = coo_matrix((np.ones(len(links_from), np.int8), (links_from, links_to)), shape=(corners, corners))
    _, group = connected_components(graph, directed=False)
    original = faces.ravel()
    if len(point_first) == len(vertices):  # one vertex per point: each group is a new vertex
        new_index = group
        first_corner = np.empty(group.max() + 1, np.int64)
        first_corner[group[::-1]] = np.arange(corners)[::-1]
    else:  # UV seams: a group may hold several vertices
        _, first_corner, new_index = np.unique(
            original.astype(np.int64) * corners + group, return_index=True, return_inverse=True
        )
    summed = np.stack(
        [np.bincount(group, weights=np.repeat(cross[:, k], 3), minlength=corners) for k in range(3)], axis=1
    )[group[first_corner]]
    length = np.linalg.norm(summed, axis=1, keepdims=True)
    own = unit[first_corner // 3]  # a group whose normals cancel
    normals = np.where(length > 0, summed / np.where(length > 0, length, 1.0), own)
    select = original[first_corner]
    return MeshData(
        vertices[select],
        new_index.reshape(-1, 3).astype(np.int64),
        normals,
        None if mesh.uvs is None else mesh.uvs[select],
    )
