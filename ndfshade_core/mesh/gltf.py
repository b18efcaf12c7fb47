"""glTF / GLB checks made on the JSON before trimesh sees the file.

A glTF names its buffers and images by `uri`; trimesh resolves anything that is not a
base64 `data:` URI through its resolver (by default: files beside the model, or the
network). Here a `uri` is either an embedded base64 `data:` URI or a plain relative name
(no scheme, no absolute or drive path, no `..`, `.`, query or fragment) that, percent-decoded,
is *exactly* the name of a file uploaded with the model; anything else is refused unread.
Buffers must be found among the uploaded files; other references (images: materials are
not used) may be absent. The resolver in `ingest` serves only the buffers named here.
The accessor counts give the triangle count before any buffer is decoded.
"""

from __future__ import annotations

import json
import re
import struct
from typing import Any, Callable, Collection
from urllib.parse import unquote

from ..errors import InputError
from .gltf_decode import is_meshopt_fallback
from .limits import FIELD, MeshLimits, check_parts, check_triangles

GLB_MAGIC = b"glTF"
GLB_HEADER = struct.Struct("<4sII")
CHUNK_HEADER = struct.Struct("<II")
CHUNK_JSON, CHUNK_BIN = 0x4E4F534A, 0x004E4942
TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN = 4, 5, 6
SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


def check_glb(data: bytes, limits: MeshLimits, available: Collection[str] = ()) -> dict[str, str]:
    """Validate the GLB container and its JSON chunk (uris, triangle count); the buffer uris
    that name files among `available`, mapped to those names."""
    if len(data) < GLB_HEADER.size + CHUNK_HEADER.size or not data.startswith(GLB_MAGIC):
        raise InputError("not a GLB file (it must start with the 12-byte 'glTF' header)", FIELD)
    _, version, length = GLB_HEADER.unpack_from(data)
    if version != 2:
        raise InputError(f"unsupported GLB version {version} (only glTF 2.0)", FIELD)
    if length > len(data):
        raise InputError(f"truncated GLB file: the header declares {length} bytes, the file has {len(data)}", FIELD)
    chunk_length, chunk_type = CHUNK_HEADER.unpack_from(data, GLB_HEADER.size)
    start = GLB_HEADER.size + CHUNK_HEADER.size
    if chunk_type != CHUNK_JSON or start + chunk_length > length:
        raise InputError("malformed GLB file: the first chunk must be the JSON chunk and fit in the file", FIELD)
    has_bin = (
        start + chunk_length + CHUNK_HEADER.size <= length
        and CHUNK_HEADER.unpack_from(data, start + chunk_length)[1] == CHUNK_BIN
    )
    return _check_tree(_parse_json(data[start : start + chunk_length]), limits, has_bin, available)


def rewrite_json(data: bytes, kind: str, change: Callable[[dict[str, Any], bytes | None], dict[str, Any]]) -> bytes:
    """The glTF or GLB (already checked) with its JSON replaced by `change(tree, GLB binary chunk or None)`."""
    if kind == "gltf":
        return json.dumps(change(json.loads(data.decode("utf-8")), None)).encode()
    json_length = int.from_bytes(data[12:16], "little")
    end = GLB_HEADER.size + CHUNK_HEADER.size + json_length
    total = int.from_bytes(data[8:12], "little")
    binary = None
    if end + CHUNK_HEADER.size <= total:
        bin_length, bin_type = CHUNK_HEADER.unpack_from(data, end)
        if bin_type == CHUNK_BIN:
            binary = data[end + CHUNK_HEADER.size : min(end + CHUNK_HEADER.size + bin_length, total)]
    text = json.dumps(change(json.loads(data[GLB_HEADER.size + CHUNK_HEADER.size : end].decode("utf-8")), binary))
    chunk = text.encode() + b" " * (-len(text.encode()) % 4)
    rest = data[end:total]
    length = GLB_HEADER.size + CHUNK_HEADER.size + len(chunk) + len(rest)
    return data[:8] + length.to_bytes(4, "little") + len(chunk).to_bytes(4, "little") + data[16:20] + chunk + rest


def check_gltf(data: bytes, limits: MeshLimits, available: Collection[str] = ()) -> dict[str, str]:
    """Validate a JSON glTF (every buffer embedded or among `available`), as `check_glb`."""
    return _check_tree(_parse_json(data), limits, False, available)


def _parse_json(raw: bytes) -> dict[str, Any]:
    try:
        tree = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as error:
        raise InputError(
            f"malformed glTF JSON: the file is not UTF-8 text (byte 0x{raw[error.start]:02x} at offset "
            f"{error.start} is not part of a UTF-8 character); is it a GLB or another format named .gltf?",
            FIELD,
        ) from None
    except json.JSONDecodeError as error:
        raise InputError(
            f"malformed glTF JSON at line {error.lineno}, column {error.colno}: {error.msg[:80].lower()}", FIELD
        ) from None
    except RecursionError:
        raise InputError("malformed glTF JSON: its objects or lists are nested too deeply", FIELD) from None
    if not isinstance(tree, dict):
        raise InputError("malformed glTF JSON: the top level must be an object", FIELD)
    return tree


def _check_tree(tree: dict[str, Any], limits: MeshLimits, has_bin: bool, available: Collection[str]) -> dict[str, str]:
    found = _external_buffers(tree, available)
    buffers = tree.get("buffers", [])
    for index, buffer in enumerate(buffers if isinstance(buffers, list) else []):
        if (
            isinstance(buffer, dict)
            and "uri" not in buffer
            and not (index == 0 and has_bin)
            and not is_meshopt_fallback(buffer)
        ):
            raise InputError(f"glTF buffers[{index}] has no uri and is not the GLB binary chunk", FIELD)
    check_parts(len(_list(tree, "nodes")), limits, "scene nodes")
    triangles, parts = declared_triangles(tree)
    check_parts(parts, limits, "mesh primitive instances")
    check_triangles(triangles, limits, declared=True)
    return found


def _external_buffers(tree: dict[str, Any], available: Collection[str]) -> dict[str, str]:
    """Check every `uri` (buffers, images, extensions); {buffer uri: uploaded file name}."""
    found: dict[str, str] = {}
    stack: list[tuple[str, Any]] = [("", tree)]
    while stack:
        path, node = stack.pop()
        if isinstance(node, dict):
            children = []
            for key, value in node.items():
                where = f"{path}.{key}" if path else str(key)
                if key == "uri" and not _embedded(value):
                    name = _relative_name(value)
                    shown = repr(value[:60]) if isinstance(value, str) else type(value).__name__
                    if name is None:
                        raise InputError(
                            f"glTF {where} refers to an external resource ({shown}); only embedded "
                            "base64 data: URIs and the plain names of files uploaded with the model "
                            "are accepted",
                            FIELD,
                        )
                    if name in available:
                        if where.startswith("buffers["):
                            found[value] = name
                    elif where.startswith("buffers["):
                        raise InputError(
                            f"glTF {where} refers to an external resource ({shown}) that was not "
                            f"uploaded: send {name[:80]!r} with the model as another `file` part (in the "
                            "editor: choose or drop it together with the model, or drop their folder), "
                            "or embed it",
                            FIELD,
                        )
                children.append((where, value))
            stack.extend(reversed(children))  # depth first, in document order
        elif isinstance(node, list):
            stack.extend(reversed([(f"{path}[{i}]", value) for i, value in enumerate(node)]))
    return found


def _relative_name(uri: Any) -> str | None:
    """The file name a relative-reference `uri` names (percent-decoded), or None if it is not one."""
    if not isinstance(uri, str) or not uri or len(uri) > 1000 or SCHEME.match(uri) or any(c in uri for c in "?#\\"):
        return None
    name = unquote(uri)
    if (
        name.startswith("/")
        or any(ord(c) < 32 or c in "\\:" for c in name)
        or any(segment in ("", ".", "..") for segment in name.split("/"))
    ):
        return None
    return name


def _embedded(uri: Any) -> bool:
    if not isinstance(uri, str):
        return False
    head = uri[:256].lower()
    return head.startswith("data:") and ";base64," in head


def _count(value: Any) -> int:
    return value if isinstance(value, int) and not isinstance(value, bool) and value > 0 else 0


def _list(node: Any, key: str) -> list[Any]:
    """node[key] when node is an object and that is a list, else []: structure errors are trimesh's to report."""
    value = node.get(key, []) if isinstance(node, dict) else []
    return value if isinstance(value, list) else []


def declared_triangles(tree: dict[str, Any]) -> tuple[int, int]:
    """(triangles, primitive instances) the tree declares, each mesh counted once per node using it."""
    accessors = _list(tree, "accessors")

    def accessor_count(index: Any) -> int:
        valid = isinstance(index, int) and 0 <= index < len(accessors) and isinstance(accessors[index], dict)
        return _count(accessors[index].get("count")) if valid else 0

    per_mesh, primitives = [], []
    for mesh in _list(tree, "meshes"):
        triangles = 0
        primitives.append(len(_list(mesh, "primitives")))
        for primitive in _list(mesh, "primitives"):
            if not isinstance(primitive, dict):
                continue
            attributes = primitive.get("attributes")
            if not isinstance(attributes, dict):
                attributes = {}
            count = accessor_count(primitive["indices"] if "indices" in primitive else attributes.get("POSITION"))
            mode = primitive.get("mode", TRIANGLES)
            triangles += (
                count // 3 if mode == TRIANGLES else max(count - 2, 0) if mode in (TRIANGLE_STRIP, TRIANGLE_FAN) else 0
            )
        per_mesh.append(triangles)
    instances = [0] * len(per_mesh)
    for node in _list(tree, "nodes"):
        index = node.get("mesh") if isinstance(node, dict) else None
        if isinstance(index, int) and 0 <= index < len(per_mesh):
            instances[index] += 1
    return (
        sum(t * max(n, 1) for t, n in zip(per_mesh, instances)),
        sum(p * max(n, 1) for p, n in zip(primitives, instances)),
    )
