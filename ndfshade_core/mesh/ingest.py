"""Safe mesh ingest: OBJ, PLY, STL, OFF, GLB and glTF from bytes into `MeshData`.

Order of work, cheapest first: size limit and archive refusal (`limits`); a header
check per format that refuses too many triangles or a truncated body before parsing
(`headers`, `gltf`: a glTF/GLB `uri` that is neither an embedded base64 `data:` URI nor
the exact name of a file uploaded with it is refused without being read); a glTF's Draco,
meshopt, sparse and normalized data is decoded (`gltf_decode`) and its node tree flattened
(`gltf_nodes`) in a rewrite of its JSON; then trimesh
parses with `process=False` and a resolver that serves only those uploaded buffers and
refuses every other lookup; then numpy validates, merges and fills normals (`clean`), and
the upload's options are applied (`adjust`). Every refusal is an `InputError` with field "file".

Multi-part files (glTF scenes, OBJ groups) are baked into one mesh with their node
transforms, like trimesh's `force='mesh'`, but here, because trimesh's own baking drops
the file's vertex normals. Normals from the file are kept (normalized); UVs are kept when
every part has them (as trimesh reports them: OpenGL convention, v up). Units and scale
are never changed: a mesh in millimetres stays in millimetres, so scenes place the camera.
"""

from __future__ import annotations

import io
import os
import stat
import struct
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, cast

import numpy as np

from ..errors import InputError
from .adjust import apply_options
from .cache import MeshCache, mesh_id
from .clean import clean_mesh
from .data import MeshData
from .gltf import check_glb, check_gltf, rewrite_json
from .gltf_decode import decode_buffer, decode_tree, needs_decoding
from .gltf_nodes import flatten_tree
from .headers import Declared, check_obj, check_off, check_ply, check_stl
from .limits import FIELD, MeshLimits, check_parts, check_size, check_triangles, normalize_type, refuse_archive
from .packing import pack_mesh, unpack_mesh
from .upload import MeshUpload

if TYPE_CHECKING:  # imported where it parses: trimesh takes a second to load
    import trimesh

__all__ = [
    "MeshLimits",
    "MeshCache",
    "load_mesh_bytes",
    "load_mesh_file",
    "load_mesh_cached",
    "load_upload",
    "load_upload_cached",
    "mesh_id",
    "pack_mesh",
    "unpack_mesh",
    "RefusingResolver",
    "BufferResolver",
]

HEADER_CHECKS: dict[str, Callable[..., Any]] = {
    "ply": check_ply,
    "stl": check_stl,
    "off": check_off,
    "obj": check_obj,
    "glb": check_glb,
    "gltf": check_gltf,
}
SHARED_CACHE = MeshCache()


class RefusingResolver:
    """A trimesh resolver whose every lookup refuses: uploads may not name other files or URLs."""

    def get(self, name: str) -> bytes:
        shown = repr(str(name)[:60])
        raise InputError(
            f"the file refers to an external resource ({shown}); only self-contained files are accepted", FIELD
        )

    __getitem__ = get

    def __contains__(self, name: object) -> bool:
        return False

    def keys(self) -> list[str]:
        return []

    def write(self, name: str, data: bytes) -> None:
        raise InputError("mesh ingest never writes files", FIELD)

    def namespaced(self, namespace: str) -> RefusingResolver:
        return self


class BufferResolver(RefusingResolver):
    """Serves exactly the glTF buffer uris `gltf` matched to uploaded files; refuses the rest."""

    def __init__(self, buffers: dict[str, bytes]) -> None:
        self.buffers = buffers

    def get(self, name: str) -> bytes:
        if isinstance(name, str) and name in self.buffers:
            return self.buffers[name]
        return super().get(name)

    __getitem__ = get

    def __contains__(self, name: object) -> bool:
        return name in self.buffers

    def keys(self) -> list[str]:
        return list(self.buffers)


def load_mesh_bytes(data: bytes, file_type: str, limits: MeshLimits = MeshLimits()) -> MeshData:
    """Parse an uploaded mesh of format `file_type` (obj, ply, stl, off, glb, gltf) under `limits`."""
    return load_upload(MeshUpload(file_type, data), limits)[0]


def load_upload(upload: MeshUpload, limits: MeshLimits = MeshLimits()) -> tuple[MeshData, tuple[str, ...]]:
    """The mesh of an upload with its options applied, and the names of the resources it used."""
    kind = normalize_type(upload.file_type)
    check_size(len(upload.data), limits)
    if upload.total_bytes > limits.max_bytes:
        raise InputError(
            f"the files are {upload.total_bytes} bytes together; the limit is {limits.max_bytes} bytes", FIELD
        )
    data = upload.data if isinstance(upload.data, bytes) else bytes(upload.data)
    refuse_archive(data)
    resources = dict(upload.resources)
    buffers: dict[str, str] = {}
    if kind in ("gltf", "glb"):
        buffers = HEADER_CHECKS[kind](data, limits, resources)
        external = {uri: resources[name] for uri, name in buffers.items()}
        data = rewrite_json(data, kind, lambda tree, binary: flatten_tree(_decoded(tree, binary, external, limits)))
        declared = None
    else:
        declared = HEADER_CHECKS[kind](data, limits)
    if kind == "obj" and b"\t" in data:
        data = data.replace(b"\t", b" ")  # OBJ allows any blank; trimesh's parser reads only spaces
    for name in set(buffers.values()):
        refuse_archive(resources[name])
    resolver = BufferResolver({uri: resources[name] for uri, name in buffers.items()})
    mesh = clean_mesh(*_parse(data, kind, limits, declared, resolver))
    if not upload.options.is_default:
        mesh = apply_options(mesh, upload.options)
    return mesh, tuple(sorted(set(buffers.values())))


def load_upload_cached(
    upload: MeshUpload, limits: MeshLimits = MeshLimits(), cache: MeshCache | None = None
) -> tuple[MeshData, MeshUpload]:
    """`load_upload` through the shared LRU; the upload returned keeps only the resources used.

    Cached under the kept upload's content id, so a stored upload (which holds only what it
    uses) finds the mesh its ingest parsed.
    """
    cache = SHARED_CACHE if cache is None else cache
    mesh = cache.get(upload.content_id(), limits)
    if mesh is not None:
        return mesh, upload
    mesh, used = load_upload(upload, limits)
    kept = upload.keeping(used)
    return cache.put(kept.content_id(), limits, mesh), kept


def load_mesh_cached(
    data: bytes, file_type: str, limits: MeshLimits = MeshLimits(), cache: MeshCache | None = None
) -> MeshData:
    """`load_mesh_bytes` through a bounded in-process LRU keyed by `mesh_id` (and the limits).

    The cached MeshData's arrays are read-only, since every caller shares them.
    """
    return load_upload_cached(MeshUpload(file_type, data), limits, cache)[0]


def load_mesh_file(path: str | os.PathLike[str], limits: MeshLimits = MeshLimits()) -> MeshData:
    """Load a mesh file from disk, its type from the suffix, with the same checks as an upload.

    Only the file itself is read; references inside it (glTF buffers, OBJ mtllib) are not
    followed, even to files beside it.
    """
    path = Path(path)
    file_type = path.suffix
    normalize_type(file_type)
    try:
        with open(path, "rb") as handle:
            info = os.fstat(handle.fileno())
            if not stat.S_ISREG(info.st_mode):
                raise InputError(f"{path.name} is not a regular file", FIELD)
            check_size(info.st_size, limits)
            data = handle.read(limits.max_bytes + 1)
    except OSError as error:
        raise InputError(f"cannot read {path.name}: {error.strerror}", FIELD) from None
    return load_mesh_bytes(data, file_type, limits)


def _decoded(
    tree: dict[str, Any], binary: bytes | None, external: dict[str, bytes], limits: MeshLimits
) -> dict[str, Any]:
    """The tree with its compressed, sparse and normalized data made plain (`gltf_decode`)."""
    if not needs_decoding(tree):
        return tree
    try:
        return decode_tree(tree, lambda index: decode_buffer(tree, index, binary, external), limits)
    except InputError:
        raise
    except Exception:  # noqa: BLE001 - a field of the wrong kind in untrusted JSON is bad input, not a crash
        raise InputError(
            "malformed glTF: its Draco, meshopt, sparse or normalized accessor data does not follow the glTF "
            "specification (a field is missing or of the wrong type)",
            FIELD,
        ) from None


def _parse(
    data: bytes, kind: str, limits: MeshLimits, declared: Declared | None, resolver: RefusingResolver
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    """trimesh's parse, checked against the header's counts, every part baked with its transform."""
    import trimesh

    try:
        with np.errstate(all="ignore"):  # damaged numbers overflow inside trimesh; the checks below judge them
            scene = trimesh.load_scene(
                io.BytesIO(data),
                file_type=kind,
                resolver=cast("trimesh.resolvers.Resolver", resolver),  # duck-typed
                process=False,
            )
        parts = [
            (transform, scene.geometry[name])
            for transform, name in (scene.graph[node] for node in scene.graph.nodes_geometry)
        ]
    except InputError:
        raise
    except Exception as error:  # noqa: BLE001 - any parser failure on untrusted bytes is bad input
        raise InputError(f"could not read the {kind.upper()} file: {_parser_failure(error)}", FIELD) from None
    check_parts(len(parts), limits, "mesh parts")
    vertices_total = sum(len(getattr(mesh, "vertices", ())) for _, mesh in parts)
    parts = [(transform, mesh) for transform, mesh in parts if isinstance(mesh, trimesh.Trimesh)]
    faces_total = sum(len(mesh.faces) for _, mesh in parts)
    if declared is not None and (
        (vertices_total != declared.vertices and not declared.reindexed) or faces_total < declared.faces
    ):
        raise InputError(
            f"truncated or malformed {kind.upper()} file: the header declares {declared.vertices} "
            f"vertices and {declared.faces} faces, the file holds {vertices_total} vertices and "
            f"{faces_total} triangles",
            FIELD,
        )
    if faces_total == 0:
        raise InputError("the file contains no triangles (an empty mesh or a point cloud)", FIELD)
    check_triangles(faces_total, limits, declared=False)
    return _bake([_part(transform, mesh) for transform, mesh in parts])


def _parser_failure(error: Exception) -> str:
    """What a parser's exception says about the file, in words (its own text only where it is words)."""
    if isinstance(error, KeyError):
        return (
            f"a required field {str(error.args[0])[:60]!r} is missing" if error.args else "a required field is missing"
        )
    if isinstance(error, IndexError):
        return "an index (of a vertex, accessor, view or buffer) is out of range"
    if isinstance(error, UnicodeDecodeError):
        return "its text is not UTF-8 or ASCII"
    if isinstance(error, NameError):  # trimesh's reader meets a file without views or accessors
        return "it is incomplete: a mesh names data (accessors, views, buffers) the file does not hold"
    if isinstance(error, (TypeError, AttributeError)):
        return "a field has the wrong type (a number, list or object where another is expected)"
    if isinstance(error, (struct.error, EOFError)):
        return "it ends before the data its header declares"
    if isinstance(error, AssertionError):
        return "its declared sizes do not match its data (a view or accessor runs past its buffer)"
    text = str(error).strip().splitlines()[0][:160] if str(error).strip() else ""
    return f"it is malformed ({text})" if text else "it is malformed"


def _part(
    transform: np.ndarray, mesh: trimesh.Trimesh
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    """One part's arrays moved by its node transform (normals by the inverse transpose)."""
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    # Only normals the file supplied (trimesh keeps them in its cache); reading the cache
    # directly skips trimesh's re-hash of the arrays and never computes anything.
    loaded = mesh._cache.cache.get("vertex_normals")
    normals = np.asarray(loaded, np.float64) if loaded is not None and np.shape(loaded) == vertices.shape else None
    uv = getattr(mesh.visual, "uv", None)
    uvs = np.asarray(uv, np.float64) if uv is not None and np.shape(uv) == (len(vertices), 2) else None
    transform = np.asarray(transform, dtype=np.float64)
    if not np.array_equal(transform, np.eye(4)):
        linear = transform[:3, :3]
        vertices = vertices @ linear.T + transform[:3, 3]
        determinant = np.linalg.det(linear)
        if normals is not None:
            normals = normals @ np.linalg.inv(linear) if determinant != 0 else None
        if determinant < 0:
            faces = faces[:, ::-1]
    return vertices, faces, normals, uvs


def _bake(
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Concatenate parts; normals missing in some parts become NaN rows (filled later)."""
    if len(parts) == 1:
        return parts[0]
    offsets = np.cumsum([0] + [len(v) for v, _, _, _ in parts[:-1]])
    vertices = np.concatenate([v for v, _, _, _ in parts])
    faces = np.concatenate([f + offset for (_, f, _, _), offset in zip(parts, offsets)])
    normals = None
    if any(n is not None for _, _, n, _ in parts):
        normals = np.concatenate([n if n is not None else np.full_like(v, np.nan) for v, _, n, _ in parts])
    uvs = np.concatenate([u for _, _, _, u in parts]) if all(u is not None for _, _, _, u in parts) else None
    return vertices, faces, normals, uvs
