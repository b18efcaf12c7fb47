"""Damaged files are refused in words about the file, never with a decoder's own text.

The texts below are what the libraries said before (a run over real damaged files found them in
refusals): `RGBE_ReadPixels_RLE returned READ_ERROR` (imagecodecs), `Invalid part index` and
`Unable to read` (OpenEXR), `'utf-8' codec can't decode` (Python), pypng's and Pillow's messages.
"""

from __future__ import annotations

import io
import json

import imagecodecs
import numpy as np
import OpenEXR
import pytest

from ndfshade_core.environment.load import decode_environment_bytes
from ndfshade_core.errors import InputError
from ndfshade_core.imageio import encode_png8
from ndfshade_core.mesh.ingest import load_mesh_bytes

LIBRARY_TEXT = ("RGBE_", "READ_ERROR", "Invalid part", "Unable to", "codec", "Errno", "Traceback", "local variable")
SKY = np.random.default_rng(6).uniform(0.1, 9.0, (32, 64, 3)).astype(np.float32)


def exr_file() -> bytes:
    buffer = io.BytesIO()
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, {"RGB": SKY}) as exr:
        exr.write(buffer)
    return buffer.getvalue()


def damaged_offsets(data: bytes) -> bytes:
    """The EXR with its line offset table (right after the header's closing NUL) overwritten."""
    last = b"type\0string\0\r\0\0\0scanlineimage"  # the header's last attribute, then its closing NUL
    table = data.index(last) + len(last) + 1
    return data[:table] + b"\xff" * 64 + data[table + 64 :]


def refusal(call) -> str:
    with pytest.raises(InputError) as error:
        call()
    message = error.value.message
    assert not any(text in message for text in LIBRARY_TEXT), message
    return message


@pytest.mark.parametrize(
    ("data", "words"),
    [
        (imagecodecs.rgbe_encode(SKY, rle=True)[:-900], "run-length encoded scanlines end early"),
        (exr_file()[:-300], "OpenEXR image could not be decoded: its pixel data is damaged or truncated"),
        (damaged_offsets(exr_file()), "OpenEXR image could not be decoded: its pixel data is damaged or truncated"),
        (encode_png8(np.zeros((64, 128), np.uint8))[:-30], "PNG could not be decoded: the file is damaged"),
    ],
    ids=["hdr-truncated-rle", "exr-truncated", "exr-offsets", "png-truncated"],
)
def test_damaged_environments_are_refused_in_words(data: bytes, words: str) -> None:
    assert words in refusal(lambda: decode_environment_bytes(data))


def test_a_gltf_that_is_not_text_is_refused_in_words() -> None:
    data = b'{"asset": {"version": "2.0"}, "x": "\xa6"}'
    assert "not UTF-8 text (byte 0xa6 at offset 36" in refusal(lambda: load_mesh_bytes(data, "gltf"))


def test_malformed_gltf_json_names_the_place() -> None:
    assert "at line 2, column 2" in refusal(lambda: load_mesh_bytes(b'{"asset": {"version": "2.0"}\n}}', "gltf"))


PRIMITIVE = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}]}
PRIMITIVE["meshes"] = [{"primitives": [{"attributes": {"POSITION": 0}}]}]


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        ({}, "it is incomplete: a mesh names data (accessors, views, buffers) the file does not hold"),
        (
            {
                "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
                "bufferViews": [{"buffer": 0, "byteLength": 360}],
                "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64," + "A" * 48}],
            },
            "its declared sizes do not match its data",
        ),
    ],
    ids=["no-accessors", "view-past-its-buffer"],
)
def test_gltf_parser_failures_are_said_in_words(extra: dict, words: str) -> None:
    """trimesh said `cannot access local variable 'access'` and gave a bare AssertionError here."""
    data = json.dumps({**PRIMITIVE, **extra}).encode()
    assert words in refusal(lambda: load_mesh_bytes(data, "gltf"))
