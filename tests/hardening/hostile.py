"""Builders of hostile bytes, generated at test time: broken meshes, glTF with external URIs, bad PNGs.

Each builder returns the bytes of one file; nothing here is committed as a binary. The
mesh builders write the formats by hand (not through trimesh) so they can lie: declare
more elements than they hold, point at vertices that do not exist, or reference files.
"""

from __future__ import annotations

import io
import json
import struct
import zipfile
import zlib
from collections.abc import Sequence

Vertex = Sequence[float]
Face = Sequence[int]

TRIANGLE: list[Vertex] = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]
TRIANGLE_FACES: list[Face] = [(0, 1, 2)]


def obj(vertices: Sequence[Vertex], faces: Sequence[Face]) -> bytes:
    """Wavefront OBJ text (faces 0-based here, written 1-based)."""
    lines = [f"v {' '.join(str(c) for c in v)}" for v in vertices]
    lines += [f"f {' '.join(str(i + 1) for i in f)}" for f in faces]
    return ("\n".join(lines) + "\n").encode()


def off(vertices: Sequence[Vertex], faces: Sequence[Face], declared: tuple[int, int] | None = None) -> bytes:
    """OFF text; `declared` (vertices, faces) may claim more than is written."""
    count = declared or (len(vertices), len(faces))
    lines = ["OFF", f"{count[0]} {count[1]} 0"]
    lines += [" ".join(str(c) for c in v) for v in vertices]
    lines += [f"{len(f)} {' '.join(str(i) for i in f)}" for f in faces]
    return ("\n".join(lines) + "\n").encode()


def ply_ascii(vertices: Sequence[Vertex], faces: Sequence[Face], declared: tuple[int, int] | None = None) -> bytes:
    """ASCII PLY; `declared` (vertices, faces) may claim more than is written."""
    count = declared or (len(vertices), len(faces))
    header = [
        "ply",
        "format ascii 1.0",
        f"element vertex {count[0]}",
        "property float x",
        "property float y",
        "property float z",
        f"element face {count[1]}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    body = [" ".join(str(c) for c in v) for v in vertices]
    body += [f"{len(f)} {' '.join(str(i) for i in f)}" for f in faces]
    return ("\n".join(header + body) + "\n").encode()


def ply_binary(vertices: Sequence[Vertex], faces: Sequence[Face], declared: tuple[int, int] | None = None) -> bytes:
    """Little-endian binary PLY; `declared` may claim more elements than the payload holds."""
    count = declared or (len(vertices), len(faces))
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {count[0]}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {count[1]}\nproperty list uchar int vertex_indices\nend_header\n"
    ).encode()
    payload = b"".join(struct.pack("<3f", *v) for v in vertices)
    payload += b"".join(struct.pack("<B3i", 3, *f) for f in faces)
    return header + payload


def stl_binary(triangles: Sequence[Sequence[Vertex]], declared: int | None = None) -> bytes:
    """Binary STL; `declared` may claim more triangles than are written."""
    body = b"".join(
        struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *v) for v in t) + b"\0\0" for t in triangles
    )
    return (
        b"ndfshade hostile".ljust(80, b" ")
        + struct.pack("<I", declared if declared is not None else len(triangles))
        + body
    )


def stl_ascii_truncated() -> bytes:
    """An ASCII STL cut off in the middle of its first facet."""
    return b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0"


def zip_of(name: str, data: bytes) -> bytes:
    """A zip archive holding one file."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr(name, data)
    return buffer.getvalue()


def gltf(buffer_uri: str | None = None, image_uri: str | None = None) -> dict:
    """A one-triangle glTF 2.0 document whose buffer (and optionally an image) lives at a URI."""
    document: dict = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}
        ],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, **({"uri": buffer_uri} if buffer_uri is not None else {})}],
    }
    if image_uri is not None:
        document["images"] = [{"uri": image_uri}]
        document["textures"] = [{"source": 0}]
    return document


def gltf_bytes(buffer_uri: str | None = None, image_uri: str | None = None) -> bytes:
    """The glTF document as JSON bytes."""
    return json.dumps(gltf(buffer_uri, image_uri)).encode()


def glb(document: dict, binary: bytes | None = None) -> bytes:
    """A GLB container holding `document` and an optional BIN chunk."""
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
    if binary is not None:
        binary += b"\0" * (-len(binary) % 4)
        chunks += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def jpeg_header_bomb(width: int, height: int) -> bytes:
    """A JPEG that is only a start-of-frame header claiming width×height greyscale pixels."""
    frame = struct.pack(">BHHB", 8, height, width, 1) + bytes([1, 0x11, 0])
    return b"\xff\xd8\xff\xc0" + struct.pack(">H", len(frame) + 2) + frame + b"\xff\xd9"


def gltf_with_bin(uri: str = "x.bin") -> tuple[bytes, bytes]:
    """A one-triangle glTF whose buffer is the separate file `uri`, and that file's bytes."""
    binary = struct.pack("<9f", *(c for v in TRIANGLE for c in v))
    return gltf_bytes(uri), binary


def png_chunk(kind: bytes, data: bytes) -> bytes:
    """One PNG chunk with its CRC."""
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png(width: int, height: int, idat: bytes, bit_depth: int = 8, colour_type: int = 0) -> bytes:
    """A PNG with the given header and compressed IDAT payload (which may not match the header)."""
    header = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", header) + png_chunk(b"IDAT", idat) + png_chunk(b"IEND", b"")


def png_header_bomb(side: int = 20000) -> bytes:
    """A header claiming side×side 8-bit grey pixels with almost no data behind it."""
    return png(side, side, zlib.compress(b"\0" * 64))


def png_real_bomb(side: int = 20000) -> bytes:
    """A genuine decompression bomb: side×side 1-bit zeros (≈ 50 MB raw), a few tens of kB compressed."""
    return png_black_1bit(side, side)


def png_black_1bit(width: int, height: int) -> bytes:
    """A valid width×height 1-bit black PNG: 4096×2048 is ≈ 3 kB (decode amplification)."""
    row = b"\0" * (1 + (width + 7) // 8)
    compressor = zlib.compressobj(9)
    payload = b"".join(compressor.compress(row) for _ in range(height)) + compressor.flush()
    return png(width, height, payload, bit_depth=1)


def corrupt_idat(data: bytes) -> bytes:
    """`data` (a PNG) with bytes in the middle of its IDAT payload flipped (the CRC no longer matches)."""
    start = data.index(b"IDAT") + 8
    middle = bytearray(data)
    for offset in range(start, min(start + 16, len(data) - 12)):
        middle[offset] ^= 0xFF
    return bytes(middle)


def hdr(resolution: bytes = b"-Y 4 +X 16", pixels: bytes = b"", fmt: bytes = b"32-bit_rle_rgbe") -> bytes:
    """A Radiance .hdr: header, resolution line (which may lie about the size) and raw pixel bytes."""
    return b"#?RADIANCE\nFORMAT=" + fmt + b"\n\n" + resolution + b"\n" + pixels


def exr_header(attributes: Sequence[tuple[bytes, bytes, bytes]], flags: int = 2) -> bytes:
    """The start of an OpenEXR file: magic, version/flags and (name, type, value) attributes, no pixels."""
    body = b"".join(
        name + b"\0" + kind + b"\0" + struct.pack("<i", len(value)) + value for name, kind, value in attributes
    )
    return b"\x76\x2f\x31\x01" + struct.pack("<I", flags) + body + b"\0"


def exr_window(x0: int, y0: int, x1: int, y1: int) -> tuple[bytes, bytes, bytes]:
    """A dataWindow attribute (box2i) claiming any size."""
    return (b"dataWindow", b"box2i", struct.pack("<4i", x0, y0, x1, y1))


def glb_node_chain(depth: int, translation: float = 0.001) -> bytes:
    """A GLB whose one triangle hangs below a parent chain `depth` nodes deep, each moving it by `translation` in x."""
    document = gltf()
    document["nodes"] = [{"children": [i + 1], "translation": [translation, 0, 0]} for i in range(depth - 1)]
    document["nodes"].append({"mesh": 0, "translation": [translation, 0, 0]})
    return glb(document, struct.pack("<9f", *(c for v in TRIANGLE for c in v)))


def glb_node_cycle() -> bytes:
    """A GLB whose two nodes are each other's child (glTF nodes must form trees)."""
    document = gltf()
    document["nodes"] = [{"children": [1], "mesh": 0}, {"children": [0]}]
    return glb(document, struct.pack("<9f", *(c for v in TRIANGLE for c in v)))
