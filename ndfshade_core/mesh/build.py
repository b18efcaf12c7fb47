"""The mesh a scene names (`scene.MeshSpec`): a builtin built from its parameters, or a file read
through the guarded ingest. Here, above the model, so that parsing a scene loads no mesh code."""

from __future__ import annotations

import functools
from typing import Any

from ..errors import InputError
from ..scene import MeshSpec
from .builtin import BUILDERS
from .data import MeshData
from .ingest import load_mesh_file


def build_mesh(spec: MeshSpec) -> MeshData:
    """The mesh of `spec`, built or loaded. Uploaded meshes (`mesh_id`) live in the server's store,
    which resolves them and passes the mesh to the renderer itself."""
    if spec.mesh_id is not None:
        raise InputError("mesh ids are resolved by the server's mesh store", "mesh.id")
    if spec.builtin is not None:
        return _build_builtin(spec.builtin, spec.parameters)
    if spec.path is None:
        raise InputError("names no builtin mesh, file or uploaded mesh", "mesh")
    return load_mesh_file(spec.path)


@functools.lru_cache(maxsize=8)
def _build_builtin(name: str, parameters: tuple[tuple[str, Any], ...]) -> MeshData:
    """Builtin meshes are deterministic, so one read-only copy per parameter set is shared."""
    mesh = BUILDERS[name](**dict(parameters))
    for array in (mesh.vertices, mesh.faces, mesh.normals, mesh.uvs):
        if array is not None:
            array.flags.writeable = False
    return mesh
