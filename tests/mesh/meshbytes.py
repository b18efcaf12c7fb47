"""Mesh files generated at test time: valid ones in every format, and hand-made malformed ones."""

from __future__ import annotations

import base64
import json
import struct

import numpy as np
import trimesh

TRIANGLE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
FORMATS = ("obj", "ply", "stl", "off", "glb", "gltf")


def sphere(subdivisions: int = 2, uv: bool = False) -> trimesh.Trimesh:
    """An icosphere, optionally with (deterministic) texture coordinates."""
    mesh = trimesh.creation.icosphere(subdivisions)
    if uv:
        v = mesh.vertices
        mesh.visual = trimesh.visual.TextureVisuals(uv=np.stack([0.5 + 0.5 * v[:, 0], 0.5 + 0.5 * v[:, 1]], 1))
    return mesh


def export(mesh: trimesh.Trimesh, file_type: str, **options) -> bytes:
    """trimesh's writer for obj, ply, stl, off, glb; gltf via `gltf` below (embedded buffers)."""
    if file_type == "gltf":
        return gltf(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    data = mesh.export(file_type=file_type, **options)
    return data.encode() if isinstance(data, str) else data


def ply_header(fmt: str, vertices: int, faces: int, extra_vertex_properties: str = "") -> bytes:
    return (
        f"ply\nformat {fmt} 1.0\nelement vertex {vertices}\nproperty float x\nproperty float y\n"
        f"property float z\n{extra_vertex_properties}element face {faces}\n"
        "property list uchar int vertex_indices\nend_header\n"
    ).encode()


def ply_binary(vertices: np.ndarray, faces: np.ndarray, declared_faces: int | None = None) -> bytes:
    """Little-endian binary PLY of float32 vertices and int32 triangles."""
    body = np.asarray(vertices, "<f4").tobytes()
    body += b"".join(struct.pack("<B3i", 3, *map(int, face)) for face in faces)
    return (
        ply_header("binary_little_endian", len(vertices), len(faces) if declared_faces is None else declared_faces)
        + body
    )


def ply_ascii(vertices: np.ndarray, faces: np.ndarray, declared_faces: int | None = None) -> bytes:
    lines = [" ".join(repr(float(c)) for c in v) for v in vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in face) for face in faces]
    return (
        ply_header("ascii", len(vertices), len(faces) if declared_faces is None else declared_faces)
        + ("\n".join(lines) + "\n").encode()
    )


def obj(vertices: np.ndarray, faces: np.ndarray, head: str = "") -> bytes:
    """OBJ text; `faces` are written as given (OBJ indices start at 1)."""
    lines = [head] if head else []
    lines += ["v " + " ".join(str(c) for c in v) for v in vertices]
    lines += ["f " + " ".join(str(i) for i in face) for face in faces]
    return ("\n".join(lines) + "\n").encode()


def off(vertices: np.ndarray, faces: np.ndarray, declared_faces: int | None = None) -> bytes:
    lines = [f"OFF\n{len(vertices)} {len(faces) if declared_faces is None else declared_faces} 0"]
    lines += [" ".join(str(c) for c in v) for v in vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in face) for face in faces]
    return ("\n".join(lines) + "\n").encode()


def stl_binary(triangles: np.ndarray, declared: int | None = None) -> bytes:
    """Binary STL of (F, 3, 3) corner positions with zero facet normals."""
    records = b"".join(struct.pack("<3f9fH", 0, 0, 0, *np.asarray(t, float).ravel(), 0) for t in triangles)
    count = len(triangles) if declared is None else declared
    return b"binary stl written by the ndfshade tests".ljust(80, b" ") + struct.pack("<I", count) + records


def gltf_tree(
    vertices: np.ndarray,
    faces: np.ndarray,
    buffer_uri: str | None,
    normals: np.ndarray | None = None,
    nodes: list[dict] | None = None,
    declared_indices: int | None = None,
) -> tuple[dict, bytes]:
    """A glTF 2.0 JSON tree with one mesh, and its binary buffer (float32 attributes, uint32 indices).

    `buffer_uri=None` leaves the uri out (the GLB binary chunk); `nodes` default to one plain node.
    """
    positions = np.asarray(vertices, "<f4").tobytes()
    indices = np.asarray(faces, "<u4").tobytes()
    blob = positions + indices
    views = [
        {"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
        {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)},
    ]
    accessors = [
        {
            "bufferView": 0,
            "componentType": 5126,
            "count": len(vertices),
            "type": "VEC3",
            "min": np.min(vertices, 0).tolist(),
            "max": np.max(vertices, 0).tolist(),
        },
        {
            "bufferView": 1,
            "componentType": 5125,
            "type": "SCALAR",
            "count": int(np.size(faces)) if declared_indices is None else declared_indices,
        },
    ]
    attributes = {"POSITION": 0}
    if normals is not None:
        extra = np.asarray(normals, "<f4").tobytes()
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(extra)})
        accessors.append({"bufferView": 2, "componentType": 5126, "count": len(normals), "type": "VEC3"})
        attributes["NORMAL"] = 2
        blob += extra
    buffer = {"byteLength": len(blob)}
    if buffer_uri is not None:
        buffer["uri"] = buffer_uri
    tree = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "nodes": nodes if nodes is not None else [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": attributes, "indices": 1, "mode": 4}]}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [buffer],
    }
    tree["scenes"] = [{"nodes": list(range(len(tree["nodes"])))}]
    return tree, blob


def data_uri(blob: bytes) -> str:
    return "data:application/octet-stream;base64," + base64.b64encode(blob).decode()


def gltf(vertices: np.ndarray, faces: np.ndarray, **options) -> bytes:
    """A .gltf with its buffer embedded as a data: URI."""
    tree, blob = gltf_tree(vertices, faces, buffer_uri="", **options)
    tree["buffers"][0]["uri"] = data_uri(blob)
    return json.dumps(tree).encode()


def glb(tree: dict, blob: bytes | None) -> bytes:
    """A GLB container: the JSON chunk and (if given) the binary chunk, each padded to 4 bytes."""
    text = json.dumps(tree).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
    if blob is not None:
        blob += b"\0" * (-len(blob) % 4)
        chunks += struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


SQUARE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
SQUARE_FACES = np.array([[0, 1, 2], [0, 2, 3]])
# Per-corner UVs as MeshLab writes them: vertex 0 has a different UV in each face (a seam).
SQUARE_CORNER_UVS = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], [[0.5, 0.5], [1.0, 1.0], [0.0, 1.0]]])


def ply_face_uvs(fmt: str) -> bytes:
    """Two triangles with a per-face `texcoord` list (MeshLab style), ASCII or little-endian binary."""
    header = (
        ply_header(fmt, len(SQUARE), len(SQUARE_FACES))
        .replace(b"end_header", b"property list uchar float texcoord\nend_header")
        .replace(b" 1.0\n", b" 1.0\ncomment TextureFile texture.png\n", 1)
    )
    if fmt == "ascii":
        lines = [" ".join(repr(float(c)) for c in v) for v in SQUARE]
        lines += [
            "3 " + " ".join(map(str, face)) + " 6 " + " ".join(repr(float(c)) for c in uv.ravel())
            for face, uv in zip(SQUARE_FACES, SQUARE_CORNER_UVS)
        ]
        return header + ("\n".join(lines) + "\n").encode()
    body = np.asarray(SQUARE, "<f4").tobytes()
    body += b"".join(
        struct.pack("<B3iB6f", 3, *map(int, face), 6, *uv.ravel()) for face, uv in zip(SQUARE_FACES, SQUARE_CORNER_UVS)
    )
    return header + body
