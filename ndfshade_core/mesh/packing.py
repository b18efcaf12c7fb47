"""The packed mesh wire format `ndfshade.mesh/1` (docs/api.md, "HTTP API"; decoded by static/js/wire.js).

Body: uint32 LE N, N bytes of UTF-8 JSON header, payload. The payload holds float32
position (always), then the requested normal / uv / tangent, then uint32 indices, all
little-endian; offsets count from the payload start. The header is padded with spaces so
the payload starts on a 4-byte boundary of the body too, so a browser can view every array
in place (`new Float32Array(body, 4 + N + offset)`).
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from .data import MeshData
from .frame import uv_tangents

FORMAT = "ndfshade.mesh/1"
OPTIONAL_ATTRIBUTES = ("normal", "uv", "tangent")
COMPONENTS = {"position": 3, "normal": 3, "uv": 2, "tangent": 3}
LENGTH = struct.Struct("<I")


def requested_attributes(attributes: Iterable[str]) -> tuple[str, ...]:
    """The optional attributes asked for, in wire order; "position" is implied; others refused."""
    names = {str(name).strip() for name in attributes} - {"", "position"}
    unknown = sorted(names - set(OPTIONAL_ATTRIBUTES))
    if unknown:
        raise InputError(
            f"unknown attribute {unknown[0][:40]!r} (choose from {', '.join(OPTIONAL_ATTRIBUTES)})", "attributes"
        )
    return tuple(name for name in OPTIONAL_ATTRIBUTES if name in names)


def pack_mesh(mesh: MeshData, attributes: Iterable[str], tangent_axis: Sequence[float] = (0.0, 1.0, 0.0)) -> bytes:
    """The wire body for `mesh` with position, indices and exactly the requested attributes.

    "tangent" is `frame.uv_tangents` (UV-based, the axis rule where UVs cannot give one);
    "uv" needs a mesh with texture coordinates.
    """
    names = requested_attributes(attributes)
    axis = np.asarray(tangent_axis, dtype=np.float64)
    if axis.shape != (3,) or not np.isfinite(axis).all() or not axis.any():
        raise InputError("must be three finite numbers, not all zero", "tangent_axis")
    if "uv" in names and mesh.uvs is None:
        raise InputError("the mesh has no texture coordinates, so `uv` cannot be sent", "attributes")
    arrays: dict[str, np.ndarray] = {"position": mesh.vertices}
    for name in names:
        if name == "normal":
            arrays[name] = mesh.normals
        elif name == "uv":
            assert mesh.uvs is not None  # refused above
            arrays[name] = mesh.uvs
        else:
            arrays[name] = uv_tangents(mesh.vertices, mesh.faces, mesh.normals, mesh.uvs, axis)
    chunks, described, offset = [], {}, 0
    for name, array in arrays.items():
        chunk = np.ascontiguousarray(array, dtype="<f4").tobytes()
        described[name] = {"offset": offset, "components": COMPONENTS[name], "type": "float32"}
        chunks.append(chunk)
        offset += len(chunk)
    indices = np.ascontiguousarray(mesh.faces, dtype="<u4").tobytes()
    centre, radius = mesh.bounding_sphere
    header = {
        "format": FORMAT,
        "vertex_count": int(len(mesh.vertices)),
        "index_count": int(mesh.faces.size),
        "attributes": described,
        "indices": {"offset": offset, "type": "uint32"},
        "bounds": {"centre": [float(c) for c in centre], "radius": float(radius)},
    }
    text = json.dumps(header, separators=(",", ":")).encode("utf-8")
    text += b" " * (-(LENGTH.size + len(text)) % 4)
    return b"".join([LENGTH.pack(len(text)), text, *chunks, indices])


def packed_header(data: bytes) -> tuple[dict[str, Any], int]:
    """(header, its length N) of a packed body, without touching the payload."""
    if len(data) < LENGTH.size:
        raise InputError("packed mesh is too short to hold a header", "mesh")
    (length,) = LENGTH.unpack_from(data)
    if LENGTH.size + length > len(data):
        raise InputError("packed mesh header runs past the end of the body", "mesh")
    try:
        header = json.loads(bytes(data[LENGTH.size : LENGTH.size + length]).decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        raise InputError("packed mesh header is not JSON", "mesh") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise InputError(f"packed mesh format is not {FORMAT}", "mesh")
    return header, length


def unpack_mesh(data: bytes) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """(header, arrays) of a packed body: attributes as (V, components) float32, "indices" (F, 3) uint32."""
    header, length = packed_header(data)
    payload = memoryview(data)[LENGTH.size + length :]
    count = header["vertex_count"]

    def view(offset: int, dtype: str, shape: tuple[int, int]) -> np.ndarray:
        size = shape[0] * shape[1] * 4
        if offset % 4 or offset + size > len(payload):
            raise InputError("packed mesh array does not fit in the payload", "mesh")
        return np.frombuffer(payload[offset : offset + size], dtype=dtype).reshape(shape)

    arrays = {
        name: view(spec["offset"], "<f4", (count, spec["components"])) for name, spec in header["attributes"].items()
    }
    arrays["indices"] = view(header["indices"]["offset"], "<u4", (header["index_count"] // 3, 3))
    return header, arrays
