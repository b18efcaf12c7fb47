"""Validate raw mesh arrays and turn them into renderable `MeshData`, in plain numpy.

Rules (docs/limits.md, "Limits"): every coordinate finite with |x| ≤ 1e15; every face index in range;
faces whose doubled area is below 1e-14 × (bounding-box diagonal)² are dropped as
degenerate, and a mesh left with none is refused. Bit-identical vertex records (position, plus the file's
normal and UV where present) are merged and unreferenced vertices dropped, so an STL's
per-triangle corners become one smooth surface. Missing or unusable normals are filled with
area-weighted smooth normals (the sum of adjacent faces' cross products, normalized).
Scale and orientation are never changed.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .data import MeshData
from .limits import FIELD

MAX_COORDINATE = 1e15
DEGENERATE_AREA = 1e-14
MIX = (np.uint64(30), np.uint64(0xBF58476D1CE4E5B9), np.uint64(27), np.uint64(0x94D049BB133111EB), np.uint64(31))


def clean_mesh(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray | None, uvs: np.ndarray | None) -> MeshData:
    """Validated, merged MeshData; `normals` rows that are NaN (or absent) get smooth normals."""
    _check_vertices(vertices)
    _check_faces(faces, len(vertices))
    if uvs is not None and not np.isfinite(uvs).all():
        bad = int(np.flatnonzero(~np.isfinite(uvs).all(axis=1))[0])
        raise InputError(f"vertex {bad} has a non-finite texture coordinate (NaN or infinity)", FIELD)
    faces, cross = _drop_degenerate(vertices, faces)
    vertices, faces, normals, uvs = _merge(vertices, faces, normals, uvs)
    return MeshData(vertices, faces, _fill_normals(vertices, faces, cross, normals), uvs)


def _check_vertices(vertices: np.ndarray) -> None:
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise InputError("vertices must have three coordinates (x, y, z)", FIELD)
    if not np.isfinite(vertices).all():
        bad = int(np.flatnonzero(~np.isfinite(vertices).all(axis=1))[0])
        raise InputError(f"vertex {bad} has a non-finite coordinate (NaN or infinity)", FIELD)
    if len(vertices) and np.abs(vertices).max() > MAX_COORDINATE:
        magnitude = np.abs(vertices).max(axis=1)
        bad = int(np.argmax(magnitude > MAX_COORDINATE))
        raise InputError(
            f"vertex {bad} has a coordinate of magnitude {magnitude[bad]:.3g}; the limit is {MAX_COORDINATE:.0e}", FIELD
        )


def _check_faces(faces: np.ndarray, vertex_count: int) -> None:
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise InputError("the file contains no triangles (an empty mesh or a point cloud)", FIELD)
    if faces.min() < 0 or faces.max() >= vertex_count:
        bad_face = int(np.flatnonzero(((faces < 0) | (faces >= vertex_count)).any(axis=1))[0])
        bad = [int(i) for i in faces[bad_face] if not 0 <= i < vertex_count][0]
        raise InputError(
            f"face {bad_face} refers to vertex {bad}, out of range for a mesh of {vertex_count} vertices", FIELD
        )


Cross = tuple[np.ndarray, np.ndarray, np.ndarray]


def _face_cross(vertices: np.ndarray, faces: np.ndarray) -> Cross:
    """Components of (p1 − p0) × (p2 − p0) per face: twice the area along the winding normal."""
    x, y, z = (np.ascontiguousarray(vertices[:, k])[faces] for k in range(3))  # (F, 3) each
    ex1, ey1, ez1 = x[:, 1] - x[:, 0], y[:, 1] - y[:, 0], z[:, 1] - z[:, 0]
    ex2, ey2, ez2 = x[:, 2] - x[:, 0], y[:, 2] - y[:, 0], z[:, 2] - z[:, 0]
    return ey1 * ez2 - ez1 * ey2, ez1 * ex2 - ex1 * ez2, ex1 * ey2 - ey1 * ex2


def _drop_degenerate(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, Cross]:
    cross = _face_cross(vertices, faces)
    diagonal_squared = float(np.sum((vertices.max(axis=0) - vertices.min(axis=0)) ** 2))
    keep = cross[0] ** 2 + cross[1] ** 2 + cross[2] ** 2 > (DEGENERATE_AREA * diagonal_squared) ** 2
    if not keep.any():
        raise InputError(f"all {len(faces)} faces are degenerate (zero area)", FIELD)
    if keep.all():
        return faces, cross
    return faces[keep], (cross[0][keep], cross[1][keep], cross[2][keep])


def _merge(
    vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray | None, uvs: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Merge bit-identical vertex records (±0 alike, `identical_rows`) and drop unreferenced
    vertices, keeping order."""
    records = np.ascontiguousarray(np.column_stack([a for a in (vertices, normals, uvs) if a is not None])) + 0.0
    key = row_keys(records)
    referenced = np.zeros(len(records), bool)
    referenced[faces.ravel()] = True
    if referenced.all() and not (np.diff(np.sort(key)) == 0).any():
        return vertices, faces, normals, uvs  # all keys distinct: nothing to merge
    group, representative = identical_rows(records, key)
    if len(representative) == len(records) and referenced.all():
        return vertices, faces, normals, uvs
    used = np.zeros(len(representative), bool)
    used[group[faces.ravel()]] = True
    kept = np.argsort(representative, kind="stable")
    kept = kept[used[kept]]  # groups in order of first appearance
    renumber = np.full(len(representative), -1, np.int64)
    renumber[kept] = np.arange(len(kept))
    select = representative[kept]
    faces = renumber[group[faces]]
    return (vertices[select], faces, None if normals is None else normals[select], None if uvs is None else uvs[select])


def row_keys(records: np.ndarray) -> np.ndarray:
    """A 64-bit hash of each row's float64 bits (add 0.0 first so −0 and +0 agree)."""
    key = np.zeros(len(records), np.uint64)
    for column in np.ascontiguousarray(records, dtype=np.float64).view(np.uint64).T:
        key = _mix(key ^ column)
    return key


def identical_rows(records: np.ndarray, key: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(group of each row, first row of each group) for bit-identical rows; groups numbered in key order.

    Rows are grouped by `row_keys` and confirmed equal, so a hash collision can only leave two
    rows apart, never join different ones.
    """
    order = np.argsort(key, kind="stable")
    ordered = records[order]
    first = np.ones(len(records), bool)
    first[1:] = (key[order][1:] != key[order][:-1]) | (ordered[1:] != ordered[:-1]).any(axis=1)
    group = np.empty(len(records), np.int64)
    group[order] = np.cumsum(first) - 1
    return group, order[first]


def _mix(z: np.ndarray) -> np.ndarray:
    """The splitmix64 finalizer: every input bit reaches every output bit (uint64, wrapping)."""
    z = (z ^ (z >> MIX[0])) * MIX[1]
    z = (z ^ (z >> MIX[2])) * MIX[3]
    return z ^ (z >> MIX[4])


def _fill_normals(vertices: np.ndarray, faces: np.ndarray, cross: Cross, normals: np.ndarray | None) -> np.ndarray:
    """The file's normals (normalized) where usable, else area-weighted smooth normals."""
    given = None
    if normals is not None:
        given_length = np.linalg.norm(normals, axis=1)
        usable = np.isfinite(given_length) & (given_length > 0)
        given = normals / np.where(usable, given_length, 1.0)[:, None]
        if usable.all():
            return given
    smooth = _smooth_normals(vertices, faces, cross)
    return smooth if given is None else np.where(usable[:, None], given, smooth)


def _smooth_normals(vertices: np.ndarray, faces: np.ndarray, cross: Cross) -> np.ndarray:
    """Sum of adjacent faces' cross products (area weighting), normalized."""
    summed = np.zeros((len(vertices), 3))
    for k in range(3):
        for corner in range(3):
            summed[:, k] += np.bincount(faces[:, corner], weights=cross[k], minlength=len(vertices))
    length = np.linalg.norm(summed, axis=1)
    if not (length > 0).all():
        # Adjacent faces cancel (e.g. two coincident faces of opposite winding): use one face's normal.
        fallback = np.zeros_like(summed)
        for corner in range(3):
            fallback[faces[:, corner]] = np.stack(cross, axis=1)
        summed = np.where((length > 0)[:, None], summed, fallback)
        length = np.linalg.norm(summed, axis=1)
    return summed / length[:, None]
