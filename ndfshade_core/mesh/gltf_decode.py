"""Decode the glTF data trimesh reads wrong or not at all, by rewriting the tree before it parses.

trimesh leaves sparse accessors at their base values, reads normalized integer attributes
(`KHR_mesh_quantization`) as raw integers, and fills Draco primitives with zeros unless a decoder
is installed. Here, before trimesh sees the file: `EXT_meshopt_compression` buffer views are
decoded (meshopt, meshoptimizer's codecs); `KHR_draco_mesh_compression` primitives are decoded
(DracoPy, Google's Draco); sparse accessors are applied and normalized integers turned into
floats. Each accessor so produced is a plain float32 (indices: uint32) accessor in one buffer
appended as an embedded `data:` URI, and the decoded extensions leave the tree. Decoded bytes
are bounded by `DECODED_BYTES_PER_TRIANGLE` times the triangle limit, checked before each
decoder runs where the file declares the size (meshopt) and after it where it does not (Draco).
"""

from __future__ import annotations

import base64
import binascii
from typing import Any, Callable

import numpy as np

from ..errors import InputError
from .limits import FIELD, MeshLimits

DRACO = "KHR_draco_mesh_compression"
MESHOPT = "EXT_meshopt_compression"
EMPTY_URI = "data:application/octet-stream;base64,"
DECODED_BYTES_PER_TRIANGLE = 128
"""Decoded bytes allowed per triangle of the limit: positions, normals, UVs and indices need ~50."""
COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
NORMALIZED_DIVISOR = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
FLOAT, UINT = 5126, 5125
MESHOPT_MODES = ("ATTRIBUTES", "TRIANGLES", "INDICES")
MESHOPT_FILTERS = ("NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL", "COLOR")


def needs_decoding(tree: dict[str, Any]) -> bool:
    """Whether the tree holds anything `decode_tree` rewrites (most files do not: they pass untouched).

    Looked for where it is, not in `extensionsUsed`, which a file may leave out."""
    views = any(isinstance(v, dict) and MESHOPT in _dict(v, "extensions") for v in _list(tree, "bufferViews"))
    primitives = any(
        isinstance(p, dict) and DRACO in _dict(p, "extensions")
        for mesh in _list(tree, "meshes")
        for p in _list(mesh, "primitives")
    )
    accessors = any(
        isinstance(a, dict) and ("sparse" in a or a.get("normalized") is True) for a in _list(tree, "accessors")
    )
    return views or primitives or accessors


def decode_tree(tree: dict[str, Any], buffer: Callable[[int], bytes], limits: MeshLimits) -> dict[str, Any]:
    """`tree` with meshopt views, Draco primitives, sparse and normalized accessors made plain.

    `buffer(i)` gives the bytes of `buffers[i]` (the GLB chunk, an embedded URI or an uploaded file)."""
    writer = _Writer(tree, buffer, limits.max_triangles * DECODED_BYTES_PER_TRIANGLE)
    for index, view in enumerate(_list(tree, "bufferViews")):
        if isinstance(view, dict) and MESHOPT in _dict(view, "extensions"):
            writer.decode_meshopt_view(index, view)
    for mesh_index, mesh in enumerate(_list(tree, "meshes")):
        for primitive in _list(mesh, "primitives"):
            if isinstance(primitive, dict) and DRACO in _dict(primitive, "extensions"):
                writer.decode_draco_primitive(mesh_index, primitive)
    for index, accessor in enumerate(_list(tree, "accessors")):
        if isinstance(accessor, dict) and ("sparse" in accessor or accessor.get("normalized") is True):
            writer.make_plain(index, accessor)
    return writer.finish()


class _Writer:
    """Collects decoded arrays into one new buffer and points views and accessors at them."""

    def __init__(self, tree: dict[str, Any], buffer: Callable[[int], bytes], budget: int) -> None:
        self.tree = {
            **tree,
            "bufferViews": list(_list(tree, "bufferViews")),
            "accessors": list(_list(tree, "accessors")),
        }
        self.buffer = buffer
        self.budget = budget
        self.chunks: list[bytes] = []
        self.length = 0
        self.new_buffer = len(_list(tree, "buffers"))

    def store(self, blob: bytes) -> int:
        """Add `blob` (already counted against the budget) to the new buffer; its byte offset there."""
        offset = self.length
        self.chunks.append(blob + b"\0" * (-len(blob) % 4))
        self.length += len(self.chunks[-1])
        return offset

    def append(self, blob: bytes, what: str) -> int:
        """Add `blob` to the new buffer under a view of its own; the view's index."""
        self.spend(len(blob), what)
        offset = self.store(blob)
        self.tree["bufferViews"].append({"buffer": self.new_buffer, "byteOffset": offset, "byteLength": len(blob)})
        return len(self.tree["bufferViews"]) - 1

    def finish(self) -> dict[str, Any]:
        """The tree with the new buffer embedded, meshopt fallbacks emptied and the decoded extensions gone."""
        tree = self.tree
        buffers = []
        for buffer in _list(tree, "buffers"):
            buffers.append({"byteLength": 0, "uri": EMPTY_URI} if is_meshopt_fallback(buffer) else buffer)
        if self.chunks:
            blob = b"".join(self.chunks)
            buffers.append({"byteLength": len(blob), "uri": EMPTY_URI + base64.b64encode(blob).decode("ascii")})
        tree["buffers"] = buffers
        for key in ("extensionsUsed", "extensionsRequired"):
            if isinstance(tree.get(key), list):
                tree[key] = [name for name in tree[key] if name not in (DRACO, MESHOPT)]
        return tree

    def spend(self, size: int, what: str) -> None:
        self.budget -= size
        if self.budget < 0:
            raise InputError(
                f"glTF {what} decodes to more data than the triangle limit allows "
                f"({DECODED_BYTES_PER_TRIANGLE} bytes per triangle of the limit in all)",
                FIELD,
            )

    def view_bytes(self, index: Any, where: str) -> bytes:
        views = self.tree["bufferViews"]
        if not _is_index(index, len(views)) or not isinstance(views[index], dict):
            raise InputError(f"glTF {where} names bufferView {index!r}, which does not exist", FIELD)
        view = views[index]
        if view.get("buffer") == self.new_buffer:
            blob = b"".join(self.chunks)
        else:
            blob = self._buffer(view.get("buffer"), f"bufferViews[{index}]")
        start, length = _count(view.get("byteOffset", 0)), _count(view.get("byteLength"))
        if start + length > len(blob):
            raise InputError(f"glTF bufferViews[{index}] runs past the end of its buffer", FIELD)
        return blob[start : start + length]

    def _buffer(self, index: Any, where: str) -> bytes:
        if not _is_index(index, len(_list(self.tree, "buffers"))):
            raise InputError(f"glTF {where} names buffer {index!r}, which does not exist", FIELD)
        return self.buffer(index)

    def decode_meshopt_view(self, index: int, view: dict[str, Any]) -> None:
        """Replace a meshopt-compressed view by its decoded bytes (meshopt's glTF buffer decoder)."""
        import meshopt

        ext = view["extensions"][MESHOPT]
        where = f"bufferViews[{index}].extensions.{MESHOPT}"
        count, stride = _count(ext.get("count")), _count(ext.get("byteStride"))
        mode, filter_name = ext.get("mode"), ext.get("filter", "NONE")
        if mode not in MESHOPT_MODES or filter_name not in MESHOPT_FILTERS or not count or not stride:
            raise InputError(f"glTF {where} needs a count, a byteStride, a mode and a known filter", FIELD)
        self.spend(count * stride, "meshopt-compressed data")
        source = self._buffer(ext.get("buffer"), where)
        start, length = _count(ext.get("byteOffset", 0)), _count(ext.get("byteLength"))
        if start + length > len(source):
            raise InputError(f"glTF {where} runs past the end of its buffer", FIELD)
        try:
            decoded = meshopt.decode_gltf_buffer(source[start : start + length], count, stride, mode, filter_name)
        except Exception:  # noqa: BLE001 - the codec refuses damaged streams with its own exceptions
            raise InputError(
                f"glTF {where}: the meshopt-compressed data is damaged (it does not decode to {count} "
                f"items of {stride} bytes)",
                FIELD,
            ) from None
        offset = self.store(np.ascontiguousarray(decoded).tobytes())
        plain = {k: v for k, v in view.items() if k != "extensions"}
        plain.update(buffer=self.new_buffer, byteOffset=offset, byteLength=count * stride)
        if mode == "ATTRIBUTES":
            plain["byteStride"] = stride
        else:
            plain.pop("byteStride", None)
        self.tree["bufferViews"][index] = plain

    def decode_draco_primitive(self, mesh_index: int, primitive: dict[str, Any]) -> None:
        """Decode a Draco primitive's blob; its attribute and index accessors get the decoded arrays."""
        import DracoPy

        ext = primitive["extensions"][DRACO]
        where = f"meshes[{mesh_index}] primitive's {DRACO}"
        ids = ext.get("attributes") if isinstance(ext, dict) else None
        if not isinstance(ids, dict) or not isinstance(ext, dict):
            raise InputError(f"glTF {where} has no attributes map", FIELD)
        try:
            decoded = DracoPy.decode(self.view_bytes(ext.get("bufferView"), where))
        except InputError:
            raise
        except Exception:  # noqa: BLE001 - DracoPy raises its own failure types for damaged streams
            raise InputError(f"glTF {where}: the Draco-compressed data is damaged and does not decode", FIELD) from None
        by_id = {attribute["unique_id"]: attribute["data"] for attribute in decoded.attributes}
        attributes = primitive.get("attributes")
        for name, accessor in (attributes if isinstance(attributes, dict) else {}).items():
            if name in ids:
                if ids[name] not in by_id:
                    raise InputError(
                        f"glTF {where} names Draco attribute {ids[name]!r} for {name}, absent in its data", FIELD
                    )
                self.replace_accessor(accessor, np.asarray(by_id[ids[name]]), f"Draco {name}")
        faces = getattr(decoded, "faces", None)
        if "indices" in primitive and faces is not None:
            self.replace_accessor(primitive["indices"], np.asarray(faces, np.uint32).reshape(-1), "Draco indices")
        primitive["extensions"] = {k: v for k, v in primitive["extensions"].items() if k != DRACO}

    def replace_accessor(self, index: Any, values: np.ndarray, what: str) -> None:
        """Point accessor `index` at `values` (float32, or uint32 indices), no more items than it declares."""
        accessors = self.tree["accessors"]
        if not _is_index(index, len(accessors)) or not isinstance(accessors[index], dict):
            raise InputError(f"glTF {what} names accessor {index!r}, which does not exist", FIELD)
        accessor = accessors[index]
        declared = _count(accessor.get("count"))
        rows = values.reshape(len(values), -1) if values.ndim > 1 else values.reshape(-1, 1)
        if len(rows) > declared or rows.shape[1] != WIDTHS.get(accessor.get("type"), -1):
            raise InputError(
                f"glTF accessors[{index}] declares {declared} {accessor.get('type')} items; "
                f"the {what} data holds {len(rows)} of width {rows.shape[1]}",
                FIELD,
            )
        if accessor.get("normalized") is True and rows.dtype.kind in "iu":
            rows = _normalized(rows, accessor.get("componentType"))
        integer = rows.dtype.kind in "iu" and accessor.get("componentType") in (5121, 5123, UINT)
        stored = rows.astype(np.uint32 if integer else np.float32)
        view = self.append(np.ascontiguousarray(stored, stored.dtype.newbyteorder("<")).tobytes(), what)
        plain = {k: v for k, v in accessor.items() if k not in ("sparse", "normalized", "byteOffset", "min", "max")}
        plain.update(bufferView=view, count=len(rows), componentType=UINT if integer else FLOAT)
        accessors[index] = plain

    def make_plain(self, index: int, accessor: dict[str, Any]) -> None:
        """Apply a sparse accessor's substitutions and turn normalized integers into floats."""
        values = self.read_accessor(index, accessor)
        sparse = accessor.get("sparse")
        if sparse is not None:
            values = self.apply_sparse(index, accessor, values, sparse)
        if accessor.get("normalized") is True:
            values = _normalized(values, accessor.get("componentType"))
        self.replace_accessor(index, values, f"accessors[{index}]")

    def read_accessor(self, index: int, accessor: dict[str, Any]) -> np.ndarray:
        """The accessor's (count, width) items in their component type (zeros without a bufferView)."""
        dtype, width, count = self.layout(index, accessor)
        self.spend(count * width * dtype.itemsize, f"accessors[{index}]")
        if "bufferView" not in accessor:
            return np.zeros((count, width), dtype)
        blob = self.view_bytes(accessor["bufferView"], f"accessors[{index}]")
        stride = _count(self.tree["bufferViews"][accessor["bufferView"]].get("byteStride")) or width * dtype.itemsize
        start = _count(accessor.get("byteOffset", 0))
        if count and start + (count - 1) * stride + width * dtype.itemsize > len(blob):
            raise InputError(f"glTF accessors[{index}] runs past the end of its bufferView", FIELD)
        raw = np.frombuffer(blob, np.uint8, count=max(len(blob) - start, 0), offset=start) if count else b""
        rows = np.lib.stride_tricks.as_strided(raw, (count, width * dtype.itemsize), (stride, 1)) if count else raw
        return np.ascontiguousarray(rows).view(dtype).reshape(count, width)

    def layout(self, index: int, accessor: dict[str, Any]) -> tuple[np.dtype, int, int]:
        if accessor.get("componentType") not in COMPONENTS or accessor.get("type") not in WIDTHS:
            raise InputError(f"glTF accessors[{index}] has an unknown componentType or type", FIELD)
        return (
            np.dtype(COMPONENTS[accessor["componentType"]]).newbyteorder("<"),
            WIDTHS[accessor["type"]],
            _count(accessor.get("count")),
        )

    def apply_sparse(self, index: int, accessor: dict[str, Any], values: np.ndarray, sparse: Any) -> np.ndarray:
        where = f"accessors[{index}].sparse"
        if (
            not isinstance(sparse, dict)
            or not isinstance(sparse.get("indices"), dict)
            or not isinstance(sparse.get("values"), dict)
        ):
            raise InputError(f"glTF {where} needs a count, indices and values", FIELD)
        count = _count(sparse.get("count"))
        spec = sparse["indices"]
        if spec.get("componentType") not in (5121, 5123, UINT):
            raise InputError(f"glTF {where}.indices must be unsigned bytes, shorts or ints", FIELD)
        positions = self.read_accessor(index, {**spec, "type": "SCALAR", "count": count}).reshape(-1).astype(np.int64)
        substitutes = self.read_accessor(
            index,
            {**sparse["values"], "type": accessor["type"], "count": count, "componentType": accessor["componentType"]},
        )
        if count and (positions.min() < 0 or positions.max() >= len(values)):
            raise InputError(f"glTF {where}.indices point past the accessor's {len(values)} items", FIELD)
        values = values.copy()
        values[positions] = substitutes
        return values


def is_meshopt_fallback(buffer: Any) -> bool:
    """Whether a buffer is a meshopt fallback without data (its views are all compressed elsewhere)."""
    if not isinstance(buffer, dict) or "uri" in buffer or not isinstance(buffer.get("extensions"), dict):
        return False
    ext = buffer["extensions"].get(MESHOPT)
    return isinstance(ext, dict) and ext.get("fallback") is True


def _normalized(values: np.ndarray, component: Any) -> np.ndarray:
    """Normalized integers as the floats they stand for (glTF 2.0 §3.11: signed ones clamped at -1)."""
    divisor = NORMALIZED_DIVISOR.get(component)
    if divisor is None:
        return values.astype(np.float32)
    return np.maximum(values.astype(np.float64) / divisor, -1.0).astype(np.float32)


def decode_buffer(tree: dict[str, Any], index: int, binary: bytes | None, external: dict[str, bytes]) -> bytes:
    """The bytes of `buffers[index]`: the GLB chunk, an embedded base64 URI or an uploaded file."""
    buffer = _list(tree, "buffers")[index]
    uri = buffer.get("uri") if isinstance(buffer, dict) else None
    if uri is None:
        if index == 0 and binary is not None:
            return binary
        raise InputError(
            f"glTF buffers[{index}] has no data (a meshopt fallback whose views are not compressed)", FIELD
        )
    if isinstance(uri, str) and uri[:5].lower() == "data:":
        try:
            return base64.b64decode(uri.partition(",")[2], validate=True)
        except (binascii.Error, ValueError):
            raise InputError(f"glTF buffers[{index}] is an embedded URI that is not valid base64", FIELD) from None
    return external[uri]


def _list(node: Any, key: str) -> list[Any]:
    value = node.get(key, []) if isinstance(node, dict) else []
    return value if isinstance(value, list) else []


def _dict(node: dict[str, Any], key: str) -> dict[str, Any]:
    value = node.get(key)
    return value if isinstance(value, dict) else {}


def _count(value: Any) -> int:
    return value if isinstance(value, int) and not isinstance(value, bool) and value > 0 else 0


def _is_index(value: Any, length: int) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and 0 <= value < length
