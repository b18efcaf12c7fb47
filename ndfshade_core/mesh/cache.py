"""Content ids for uploaded mesh files and a bounded in-process LRU of parsed meshes."""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict

import numpy as np

from .data import MeshData
from .limits import MIB, MeshLimits, normalize_type


def mesh_id(data: bytes, file_type: str) -> str:
    """First 32 hex digits of SHA-256 over the normalized type name, a NUL byte, and the bytes."""
    digest = hashlib.sha256(normalize_type(file_type).encode("ascii") + b"\0")
    digest.update(data)
    return digest.hexdigest()[:32]


def _nbytes(mesh: MeshData) -> int:
    """Bytes the mesh keeps alive: a view counts the whole buffer it views (trimesh hands out
    slices of larger arrays), and a buffer shared by several arrays counts once."""
    held: dict[int, int] = {}
    for array in (mesh.vertices, mesh.faces, mesh.normals, mesh.uvs):
        if array is None:
            continue
        root = array
        while isinstance(root.base, np.ndarray):
            root = root.base
        held[id(root)] = max(root.nbytes, array.nbytes)
    return sum(held.values())


def _frozen(mesh: MeshData) -> MeshData:
    for array in (mesh.vertices, mesh.faces, mesh.normals, mesh.uvs):
        if array is not None:
            array.flags.writeable = False
    return mesh


class MeshCache:
    """Least-recently-used parsed meshes, bounded by entry count and by total array bytes.

    Keyed by (mesh id, limits) so a mesh accepted under looser limits is not handed out under
    stricter ones. Thread-safe; the stored arrays are made read-only.
    """

    def __init__(self, max_entries: int = 16, max_bytes: int = 512 * MIB) -> None:
        self.max_entries = max_entries
        self.max_bytes = max_bytes
        self._entries: OrderedDict[tuple[str, MeshLimits], MeshData] = OrderedDict()
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._entries)

    def get(self, identity: str, limits: MeshLimits) -> MeshData | None:
        """The cached mesh for this id and limits (marked recently used), or None."""
        with self._lock:
            mesh = self._entries.get((identity, limits))
            if mesh is not None:
                self._entries.move_to_end((identity, limits))
            return mesh

    def put(self, identity: str, limits: MeshLimits, mesh: MeshData) -> MeshData:
        """Store `mesh` (its arrays made read-only) and evict the oldest beyond the bounds."""
        mesh = _frozen(mesh)
        with self._lock:
            self._entries[(identity, limits)] = mesh
            self._entries.move_to_end((identity, limits))
            total = sum(_nbytes(m) for m in self._entries.values())
            while len(self._entries) > 1 and (len(self._entries) > self.max_entries or total > self.max_bytes):
                _, evicted = self._entries.popitem(last=False)
                total -= _nbytes(evicted)
        return mesh
