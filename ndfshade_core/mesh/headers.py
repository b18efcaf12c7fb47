"""Cheap pre-parse checks of PLY, STL, OFF and OBJ: declared counts and truncation.

Each reader looks only at a header, or makes one vectorized pass over the bytes (ASCII STL
facets, OBJ face words), and refuses a file that declares more triangles than allowed, or
that is too short to hold what its header declares, before the parser runs. PLY and OFF
readers return the declared counts so the caller can check the parsed result against them
(trimesh silently loads fewer faces from a truncated ASCII PLY or OFF).
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .limits import FIELD, MeshLimits, check_parts, check_triangles

HEADER_SEARCH_BYTES = 1 << 20
PLY_SIZES = {
    "char": 1,
    "int8": 1,
    "uchar": 1,
    "uint8": 1,
    "short": 2,
    "int16": 2,
    "ushort": 2,
    "uint16": 2,
    "int": 4,
    "int32": 4,
    "uint": 4,
    "uint32": 4,
    "float": 4,
    "float32": 4,
    "double": 8,
    "float64": 8,
}
PLY_INDEX_LISTS = ("vertex_indices", "vertex_index")
PLY_FORMATS = ("ascii", "binary_little_endian", "binary_big_endian")
STL_HEADER_BYTES, STL_TRIANGLE_BYTES = 84, 50
NEWLINE, ZERO, MINUS = ord("\n"), ord("0"), ord("-")
OBJ_TOKEN_BEFORE = np.zeros(256, bool)
OBJ_TOKEN_BEFORE[[ord(" "), ord("\t"), ord("/")]] = True
OBJ_TOKEN_AFTER = np.zeros(256, bool)
OBJ_TOKEN_AFTER[[ord(" "), ord("\t"), ord("/"), ord("\r"), NEWLINE]] = True
OBJ_BLANK = np.zeros(256, bool)
OBJ_BLANK[[ord(" "), ord("\t")]] = True
WORD_SEPARATOR = OBJ_BLANK.copy()
WORD_SEPARATOR[[ord("\r"), NEWLINE]] = True


PLY_UV_PAIRS = (("texture_u", "texture_v"), ("u", "v"), ("s", "t"))
OFF_KEYWORDS = ("COFF", "OFF")


@dataclass(frozen=True)
class Declared:
    """Counts a header promises: the parsed mesh must have at least these faces, and exactly these
    vertices unless `reindexed` (the parser splits and drops vertices by their texture coordinates)."""

    vertices: int
    faces: int
    reindexed: bool = False


def _truncated(kind: str, declared: str, needed: int, present: int) -> InputError:
    return InputError(
        f"truncated {kind} file: the header declares {declared} "
        f"(at least {needed} bytes of data) but only {present} bytes follow",
        FIELD,
    )


def _count(token: str, what: str, kind: str) -> int:
    if not token.isdigit():
        raise InputError(f"malformed {kind} header: the {what} count {token[:20]!r} is not a whole number", FIELD)
    return int(token)


PlyElement = tuple[str, int, list[tuple[str, int, int | None]]]  # name, count, [(property, size, list size)]


def _read_ply_header(data: bytes) -> tuple[str, list[PlyElement], int]:
    """(encoding, elements, offset of the body) from a PLY header, or a clear refusal."""
    if not (data.startswith(b"ply\n") or data.startswith(b"ply\r\n")):
        raise InputError("not a PLY file (it must start with the line 'ply')", FIELD)
    match = re.search(rb"end_header[ \t]*\r?\n", data[:HEADER_SEARCH_BYTES])
    if match is None:
        raise InputError("malformed PLY header: no end_header line", FIELD)
    encoding = None
    elements: list[PlyElement] = []
    for line in data[: match.start()].decode("ascii", errors="replace").splitlines()[1:]:
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "format" and len(words) >= 2 and words[1] in PLY_FORMATS:
            encoding = words[1]
        elif words[0] == "element" and len(words) == 3:
            elements.append((words[1], _count(words[2], words[1], "PLY"), []))
        elif words[0] == "property" and elements and len(words) == 3 and words[1] in PLY_SIZES:
            elements[-1][2].append((words[2], PLY_SIZES[words[1]], None))
        elif (
            words[0] == "property"
            and elements
            and len(words) == 5
            and words[1] == "list"
            and words[2] in PLY_SIZES
            and words[3] in PLY_SIZES
        ):
            elements[-1][2].append((words[4], PLY_SIZES[words[3]], PLY_SIZES[words[2]]))
        else:
            raise InputError(f"malformed PLY header line {line.strip()[:40]!r}", FIELD)
    if encoding is None:
        raise InputError(
            "malformed PLY header: no 'format ascii|binary_little_endian|binary_big_endian 1.0' line", FIELD
        )
    return encoding, elements, match.end()


def check_ply(data: bytes, limits: MeshLimits) -> Declared | None:
    """Refuse too many faces or a body too short for the declared elements, from the header alone.

    In a PLY whose only list is the faces' vertex indices, every index beyond a face's third
    adds one triangle and a fixed number of bytes (binary) or one word (ASCII), so the body
    gives the exact triangle count of polygon faces too.
    """
    encoding, elements, body_start = _read_ply_header(data)
    counts = {name: count for name, count, _ in elements}
    vertices, faces = counts.get("vertex", 0), counts.get("face", 0)
    check_triangles(faces, limits, declared=True)
    # A face's vertex index list needs at least 3 entries; other lists may be empty.
    needed_bytes = needed_tokens = 0
    lists = []
    for name, count, properties in elements:
        for property_name, size, list_size in properties:
            items = 3 if name == "face" and list_size is not None and property_name in PLY_INDEX_LISTS else 0
            needed_bytes += count * (size if list_size is None else list_size + items * size)
            needed_tokens += count * (1 if list_size is None else 1 + items)
            if list_size is not None:
                lists.append((items, size))
    body = len(data) - body_start
    if encoding == "ascii":
        needed_bytes = max(0, 2 * needed_tokens - 1)  # a digit and a separator per number
    if body < needed_bytes:
        raise _truncated("PLY", f"{vertices} vertices and {faces} faces", needed_bytes, body)
    exact_polygons = len(lists) == 1 and lists[0][0] == 3
    if encoding == "ascii":
        words = _word_count(np.frombuffer(data, np.uint8, offset=body_start))
        if words < needed_tokens:
            raise InputError(
                f"truncated PLY file: the header declares {vertices} vertices and {faces} faces "
                f"(at least {needed_tokens} numbers) but only {words} numbers follow",
                FIELD,
            )
        if exact_polygons:  # likewise one more word per extra index
            check_triangles(faces + words - needed_tokens, limits, declared=True)
        return Declared(vertices, faces, reindexed=_ply_has_uvs(elements))
    if exact_polygons:
        check_triangles(faces + (body - needed_bytes) // lists[0][1], limits, declared=True)
    return None


def _ply_has_uvs(elements: list[PlyElement]) -> bool:
    """Whether trimesh will re-index the vertices: it splits them by per-corner UVs (MeshLab's face
    `texcoord` list) and drops unreferenced ones when vertices carry UVs (`trimesh.exchange.ply`)."""
    properties = {name: {p for p, _, _ in props} for name, _, props in elements}
    vertex, face = properties.get("vertex", set()), properties.get("face", set())
    return "texcoord" in face or any(u in vertex and v in vertex for u, v in PLY_UV_PAIRS)


def _word_count(text: np.ndarray) -> int:
    """Blank-separated words in ASCII bytes."""
    blank = WORD_SEPARATOR[text]
    return int(np.count_nonzero(blank[:-1] & ~blank[1:])) + int(len(text) > 0 and not blank[0])


def check_stl(data: bytes, limits: MeshLimits) -> None:
    """Binary STL: the triangle count in the header; ASCII STL: the number of facets."""
    declared: int | None = struct.unpack_from("<I", data, 80)[0] if len(data) >= STL_HEADER_BYTES else None
    expected = 0 if declared is None else STL_HEADER_BYTES + STL_TRIANGLE_BYTES * declared
    if declared is not None and expected == len(data):
        check_triangles(declared, limits, declared=True)
    elif data[:1024].lstrip()[:5].lower() == b"solid":
        check_triangles(data.lower().count(b"endfacet"), limits, declared=True)
    elif declared is None:
        raise InputError(f"not an STL file: {len(data)} bytes is shorter than a binary STL header", FIELD)
    else:
        check_triangles(declared, limits, declared=True)
        if len(data) < expected:
            raise _truncated("binary STL", f"{declared} triangles", expected, len(data))
        raise InputError(
            f"malformed binary STL: {declared} triangles need {expected} bytes, the file has {len(data)}", FIELD
        )


def check_off(data: bytes, limits: MeshLimits) -> Declared:
    """Read `OFF` / `COFF` and the vertex/face counts; refuse too many faces or too little data.

    The counts may follow the keyword on its line, even glued to it (`OFF8 6 12`), as
    trimesh's reader accepts.
    """
    text = data[:HEADER_SEARCH_BYTES].decode("ascii", errors="replace")
    tokens: list[str] = []
    consumed = 0
    for line in text.splitlines(keepends=True):
        consumed += len(line)
        tokens.extend(line.split("#", 1)[0].split())
        if tokens and not tokens[0].startswith(OFF_KEYWORDS):
            break
        if tokens:
            keyword = next(k for k in OFF_KEYWORDS if tokens[0].startswith(k))
            if tokens[0] != keyword and tokens[0][len(keyword) :].isdigit():
                tokens[:1] = [keyword, tokens[0][len(keyword) :]]
        if len(tokens) >= 3:
            break
    if not tokens or tokens[0] not in OFF_KEYWORDS:
        shown = repr(tokens[0][:20]) if tokens else "nothing"
        raise InputError(
            f"not an OFF file: it must start with the keyword OFF or COFF (optionally followed by "
            f"the vertex, face and edge counts), not {shown}",
            FIELD,
        )
    if len(tokens) < 3:
        raise InputError("malformed OFF header: no vertex and face counts", FIELD)
    vertices = _count(tokens[1], "vertex", "OFF")
    faces = _count(tokens[2], "face", "OFF")
    check_triangles(faces, limits, declared=True)
    needed = max(0, 2 * (3 * vertices + 4 * faces) - 1)
    body = len(data) - consumed
    if body < needed:
        raise _truncated("OFF", f"{vertices} vertices and {faces} faces", needed, body)
    return Declared(vertices, faces)


def check_obj(data: bytes, limits: MeshLimits) -> None:
    """Count the triangles of the `f` lines (n indices → n − 2) and the material switches; refuse index 0.

    Vectorized over the bytes from the first face line on (OBJ writers put vertices first):
    a regular expression over a 40 MB file costs about as much as parsing it.
    """
    lines = data.count(b"\nf ") + data.count(b"\nf\t") + data.startswith((b"f ", b"f\t"))
    check_triangles(lines, limits, declared=True)  # a lower bound, before allocating anything
    check_parts(data.count(b"usemtl"), limits, "material switches (usemtl)")
    if not lines:
        return
    starts = [i for i in (data.find(b"\nf "), data.find(b"\nf\t")) if i >= 0]
    first = 0 if data.startswith((b"f ", b"f\t")) else min(starts)
    edge = np.array([NEWLINE], np.uint8)
    padded = np.concatenate([edge, np.frombuffer(data, np.uint8, offset=first), edge])
    newlines = np.flatnonzero(padded == NEWLINE)
    check_triangles(_obj_triangles(padded, newlines), limits, declared=True)
    if _obj_zero_index(padded, newlines):
        raise InputError("invalid OBJ face index 0 (OBJ indices start at 1)", FIELD)


def _obj_face_lines(padded: np.ndarray, newlines: np.ndarray) -> np.ndarray:
    """Which lines (between consecutive newlines) are `f` lines."""
    line_starts = newlines[:-1] + 1
    after = padded[np.minimum(line_starts + 1, len(padded) - 1)]  # the last "line" is the final newline
    return (padded[line_starts] == ord("f")) & OBJ_BLANK[after]


def _obj_triangles(padded: np.ndarray, newlines: np.ndarray) -> int:
    """Σ (words − 3) over `f` lines: "f" and n index words make n − 2 triangles (comment words count too)."""
    separator = WORD_SEPARATOR[padded]
    word_starts = separator[:-1] & ~separator[1:]  # [i]: a word starts at i + 1
    words = np.add.reduceat(word_starts, newlines[:-1], dtype=np.int64)
    return int(np.maximum(words[_obj_face_lines(padded, newlines)] - 3, 0).sum())


def _obj_zero_index(padded: np.ndarray, newlines: np.ndarray) -> bool:
    """Whether an `f` line holds an index word 0 (or -0, 00): trimesh would wrap it to the last vertex."""
    zeros = np.flatnonzero(padded[1:-1] == ZERO) + 1
    zeros = zeros[OBJ_TOKEN_AFTER[padded[zeros + 1]]]  # a 0 that ends a word
    before = zeros - 1
    while (more := padded[before] == ZERO).any():  # back over leading zeros
        before[more] -= 1
    before[padded[before] == MINUS] -= 1
    zeros = before[OBJ_TOKEN_BEFORE[padded[before]]]  # ... and starts one
    if not len(zeros):
        return False
    line = np.searchsorted(newlines, zeros) - 1
    return bool(_obj_face_lines(padded, newlines)[line].any())
