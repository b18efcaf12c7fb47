"""Bounds on an uploaded mesh and the checks that need no parsing: size, type, archives.

Everything here runs before any parser sees the bytes, so a hostile upload costs at most
a length check and a look at its first few hundred bytes.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError

MIB = 1024 * 1024
FORMATS = ("glb", "gltf", "obj", "off", "ply", "stl")
ARCHIVE_TYPES = frozenset({"zip", "gz", "tgz", "tar", "tar.gz", "tar.bz2", "bz2", "xz", "7z", "rar", "zst"})
# (signature, offset, name): compressed or archived data is refused whatever the declared type.
ARCHIVE_SIGNATURES = (
    (b"PK\x03\x04", 0, "zip"),
    (b"PK\x05\x06", 0, "zip"),
    (b"PK\x07\x08", 0, "zip"),
    (b"\x1f\x8b", 0, "gzip"),
    (b"BZh", 0, "bzip2"),
    (b"\xfd7zXZ\x00", 0, "xz"),
    (b"7z\xbc\xaf\x27\x1c", 0, "7z"),
    (b"Rar!\x1a\x07", 0, "rar"),
    (b"\x28\xb5\x2f\xfd", 0, "zstd"),
    (b"ustar", 257, "tar"),
)
FIELD = "file"


@dataclass(frozen=True)
class MeshLimits:
    """Upload bounds: file size in bytes, triangles after triangulation (and instancing), and parts.

    A part is a glTF node or primitive instance, or an OBJ material switch (`usemtl`): trimesh
    spends Python-level work on each (OBJ material groups cost it quadratic time: 4000 took
    4.6 s here), so a small file could otherwise hold a worker for minutes.
    """

    max_bytes: int = 64 * MIB
    max_triangles: int = 2_000_000
    max_parts: int = 2000


def normalize_type(file_type: str) -> str:
    """Lower-case format name without a leading dot; archives and unknown formats refused."""
    name = str(file_type).strip().lower().lstrip(".")
    if name in ARCHIVE_TYPES:
        raise InputError(f"archives ({name}) are not accepted; upload the mesh file itself", FIELD)
    if name not in FORMATS:
        shown = name[:20] or "(none)"
        raise InputError(f"unsupported mesh format {shown!r} (supported: {', '.join(FORMATS)})", FIELD)
    return name


def check_size(size: int, limits: MeshLimits) -> None:
    """Refuse an empty file or one larger than `limits.max_bytes`."""
    if size == 0:
        raise InputError("the file is empty", FIELD)
    if size > limits.max_bytes:
        raise InputError(f"the file is {size} bytes; the limit is {limits.max_bytes} bytes", FIELD)


def refuse_archive(data: bytes) -> None:
    """Refuse zip/gzip/tar/... content even when it is declared as a mesh format."""
    for signature, offset, name in ARCHIVE_SIGNATURES:
        if data[offset : offset + len(signature)] == signature:
            raise InputError(f"archives are not accepted (this is {name} data); upload the mesh file itself", FIELD)


def check_triangles(count: int, limits: MeshLimits, declared: bool) -> None:
    """Refuse more than `limits.max_triangles`; `declared` says the count came from a header."""
    if count > limits.max_triangles:
        what = "the file declares" if declared else "the mesh has"
        raise InputError(f"{what} {count} triangles; the limit is {limits.max_triangles}", FIELD)


def check_parts(count: int, limits: MeshLimits, what: str) -> None:
    """Refuse more than `limits.max_parts` parts; `what` names them for the message."""
    if count > limits.max_parts:
        raise InputError(f"the file has {count} {what}; the limit is {limits.max_parts}", FIELD)
