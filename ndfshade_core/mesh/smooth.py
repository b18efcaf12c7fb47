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

from .data import MeshData

EDGE_CORNERS = np.array([[0, 1], [1, 2], [2, 0]])


def smooth_by_angle(mesh: MeshData, angle_deg: float) -> MeshData:
    """`mesh` with normals smoothed across edges bending less than `angle_deg`, split at the others."""
    vertices, faces = mesh.vertices, mesh.faces
    corners = len(faces) * 3
    cross = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    unit = cross / np.linalg.norm(cross, axis=1, keepdims=True)
    _, position = np.unique(vertices, axis=0, return_inverse=True)
    point = position.reshape(-1)[faces]                                  # (F, 3) position id of each corner
    first = (np.arange(len(faces))[:, None] * 3 + EDGE_CORNERS[:, 0]).ravel()   # corner ids along each edge
    second = (np.arange(len(faces))[:, None] * 3 + EDGE_CORNERS[:, 1]).ravel()
    a, b = point.ravel()[first], point.ravel()[second]
    key = np.minimum(a, b).astype(np.int64) * (int(position.max()) + 1) + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    pair = np.flatnonzero(key[order][1:] == key[order][:-1])            # consecutive records of one edge
    left, right = order[pair], order[pair + 1]
    bends = (unit[left // 3] * unit[right // 3]).sum(axis=1)
    left, right = left[bends > np.cos(np.radians(angle_deg))], right[bends > np.cos(np.radians(angle_deg))]
    same = a[left] == a[right]                                           # both edges run the same way
    links_from = np.concatenate([first[left], second[left]])
    links_to = np.concatenate([np.where(same, first[right], second[right]),
                               np.where(same, second[right], first[right])])
    graph = coo_matrix((np.ones(len(links_from), np.int8), (links_from, links_to)), shape=(corners, corners))
    _, group = connected_components(graph, directed=False)
    original = faces.ravel()
    _, first_corner, new_index = np.unique(original.astype(np.int64) * corners + group, return_index=True,
                                           return_inverse=True)
    summed = np.stack([np.bincount(group, weights=np.repeat(cross[:, k], 3), minlength=corners)
                       for k in range(3)], axis=1)[group[first_corner]]
    length = np.linalg.norm(summed, axis=1, keepdims=True)
    own = unit[first_corner // 3]                                        # a group whose normals cancel
    normals = np.where(length > 0, summed / np.where(length > 0, length, 1.0), own)
    select = original[first_corner]
    return MeshData(vertices[select], new_index.reshape(-1, 3).astype(np.int64), normals,
                    None if mesh.uvs is None else mesh.uvs[select])
