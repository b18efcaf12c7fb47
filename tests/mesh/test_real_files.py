"""Files as real tools write them that used to be refused: MeshLab's per-face UV PLY, glued OFF headers."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.ingest import load_mesh_bytes

from . import meshbytes as mb


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian"])
def test_ply_with_per_face_texture_coordinates_loads_with_its_seam(fmt: str) -> None:
    mesh = load_mesh_bytes(mb.ply_face_uvs(fmt), "ply")
    assert len(mesh.faces) == 2
    assert len(mesh.vertices) == 5  # vertex 0 is split by its two UVs
    corners = mesh.uvs[mesh.faces]  # (F, 3, 2): every corner keeps the UV the file gave it
    np.testing.assert_allclose(corners, mb.SQUARE_CORNER_UVS, atol=1e-7)
    np.testing.assert_allclose(mesh.vertices[mesh.faces], mb.SQUARE[mb.SQUARE_FACES], atol=1e-7)


def test_truncated_ply_with_per_face_texture_coordinates_is_still_refused() -> None:
    data = mb.ply_face_uvs("ascii")
    with pytest.raises(InputError, match="PLY file"):  # trimesh's parser fails on it (numbers enough)
        load_mesh_bytes(data[: data.rindex(b"\n3 ") + 1], "ply")


CUBE = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
CUBE_QUADS = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]


def _off(first_line: str) -> bytes:
    lines = [first_line] + [" ".join(map(str, v)) for v in CUBE] + ["4 " + " ".join(map(str, q)) for q in CUBE_QUADS]
    return ("\n".join(lines) + "\n").encode()


@pytest.mark.parametrize("first_line", ["OFF8 6 12", "OFF 8 6 12", "COFF8 6 12", "OFF\n8 6 12"])
def test_off_counts_may_follow_or_touch_the_keyword(first_line: str) -> None:
    mesh = load_mesh_bytes(_off(first_line), "off")
    assert (len(mesh.vertices), len(mesh.faces)) == (8, 12)


def test_glued_off_header_that_declares_too_much_is_truncated() -> None:
    with pytest.raises(InputError, match="truncated OFF file: the header declares 80 vertices"):
        load_mesh_bytes(_off("OFF80 6 12"), "off")


@pytest.mark.parametrize("first_line, shown", [("NOFF 8 6 12", "'NOFF'"), ("OFFX 8 6 12", "'OFFX'")])
def test_other_first_words_are_named(first_line: str, shown: str) -> None:
    with pytest.raises(InputError, match=f"must start with the keyword OFF or COFF.*not {shown}"):
        load_mesh_bytes(_off(first_line), "off")
