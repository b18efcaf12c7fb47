"""Apply upload options to a parsed mesh: up axis, flipped winding, crease-angle normals, re-centring.

Order: rotate Z-up to Y-up, flip, re-smooth (from the flipped winding), then re-centre; the
rotation and the re-centring are rigid or uniform, so they commute with the normals.
"""

from __future__ import annotations

import numpy as np

from .data import MeshData
from .smooth import smooth_by_angle
from .upload import MeshOptions

# (x, y, z) of a Z-up file → (x, z, −y): +Z becomes +Y and −Y (Blender's forward) becomes +Z.
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def apply_options(mesh: MeshData, options: MeshOptions) -> MeshData:
    """A new MeshData with `options` applied (the input is not modified)."""
    vertices, faces, normals = mesh.vertices, mesh.faces, mesh.normals
    if options.up_axis == "z":
        vertices, normals = vertices @ Z_UP_TO_Y_UP.T, normals @ Z_UP_TO_Y_UP.T
    if options.flip_normals:
        faces, normals = np.ascontiguousarray(faces[:, ::-1]), -normals
    mesh = MeshData(vertices, faces, normals, mesh.uvs)
    if options.smooth_angle_deg is not None:
        mesh = smooth_by_angle(mesh, options.smooth_angle_deg)
    if options.recenter:
        centre, radius = mesh.bounding_sphere
        mesh = MeshData((mesh.vertices - centre) / (radius if radius > 0 else 1.0), mesh.faces, mesh.normals, mesh.uvs)
    return mesh
