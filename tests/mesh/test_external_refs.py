"""glTF/GLB references to files or URLs are refused without being read; OBJ/PLY references are not followed.

The referenced files are FIFOs holding a sentinel: the test keeps the FIFO open for reading
and writing itself, so opening it elsewhere does not block, and any read consumes the sentinel
(then waits for more). Each load runs with a time bound; on a timeout the test closes its end,
which ends any reader with EOF, and fails. Getting the sentinel back intact afterwards proves
nothing read the file.
"""

from __future__ import annotations

import json
import os
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.ingest import RefusingResolver, load_mesh_bytes, load_mesh_file

from . import meshbytes as mb

SENTINEL = b"SENTINEL-" * 8
LOAD_SECONDS = 20


class Fifo:
    """A FIFO holding SENTINEL, and a way to call something that must not read it."""

    def __init__(self, path: Path) -> None:
        os.mkfifo(path)
        self.path = path
        self.fd = os.open(path, os.O_RDWR | os.O_NONBLOCK)
        os.write(self.fd, SENTINEL)

    def call(self, function):
        """`function()`, failing (and releasing any reader) if it blocks on the FIFO."""
        with ThreadPoolExecutor(max_workers=1) as pool:
            future = pool.submit(function)
            try:
                return future.result(timeout=LOAD_SECONDS)
            except FutureTimeout:
                os.close(self.fd)
                self.fd = None
                pytest.fail(f"the load blocked: something is reading {self.path.name}")

    def close(self) -> None:
        if self.fd is not None:
            left = os.read(self.fd, len(SENTINEL) + 1)
            os.close(self.fd)
            assert left == SENTINEL, f"{self.path.name} was read"


@contextmanager
def sentinel_fifo(path: Path):
    """A `Fifo` at `path`; on exit asserts the sentinel was not consumed."""
    fifo = Fifo(path)
    try:
        yield fifo
    finally:
        fifo.close()


def _gltf_with_buffer_uri(uri: str) -> bytes:
    tree, _ = mb.gltf_tree(mb.TRIANGLE, [[0, 1, 2]], buffer_uri=uri)
    return json.dumps(tree).encode()


def _glb_with_buffer_uri(uri: str) -> bytes:
    tree, _ = mb.gltf_tree(mb.TRIANGLE, [[0, 1, 2]], buffer_uri=uri)
    return mb.glb(tree, None)


def _expect_refusal(call) -> str:
    with pytest.raises(InputError) as caught:
        call()
    assert caught.value.field == "file"
    assert "external resource" in caught.value.message
    return caught.value.message


URI_KINDS = ["absolute", "file-url", "parent", "bare"]


def _uri(kind: str, target: Path) -> str:
    return {"absolute": str(target), "file-url": target.as_uri(), "parent": f"../{target.name}", "bare": target.name}[
        kind
    ]


@pytest.mark.parametrize("container", [_gltf_with_buffer_uri, _glb_with_buffer_uri])
@pytest.mark.parametrize("kind", URI_KINDS)
def test_local_buffer_uri_refused_unread_from_bytes(tmp_path: Path, container, kind: str) -> None:
    with sentinel_fifo(tmp_path / "x.bin") as fifo:
        file_type = "gltf" if container is _gltf_with_buffer_uri else "glb"
        data = container(_uri(kind, fifo.path))
        message = _expect_refusal(lambda: fifo.call(lambda: load_mesh_bytes(data, file_type)))
        assert "buffers[0].uri" in message


@pytest.mark.parametrize("kind", URI_KINDS)
def test_local_buffer_uri_refused_unread_from_a_file_beside_it(tmp_path: Path, kind: str) -> None:
    """`load_mesh_file` of a model next to (or under) the file its uri names still refuses."""
    model_dir = tmp_path / "models"
    model_dir.mkdir()
    fifo_dir = tmp_path if kind == "parent" else model_dir
    with sentinel_fifo(fifo_dir / "x.bin") as fifo:
        model = model_dir / "model.gltf"
        model.write_bytes(_gltf_with_buffer_uri(_uri(kind, fifo.path)))
        _expect_refusal(lambda: fifo.call(lambda: load_mesh_file(model)))


def test_bare_name_of_a_real_valid_buffer_beside_the_model_is_refused(tmp_path: Path) -> None:
    """The neighbour holds exactly the buffer the model needs, so resolving it would succeed."""
    tree, blob = mb.gltf_tree(mb.TRIANGLE, [[0, 1, 2]], buffer_uri="x.bin")
    (tmp_path / "x.bin").write_bytes(blob)
    (tmp_path / "model.gltf").write_bytes(json.dumps(tree).encode())
    message = _expect_refusal(lambda: load_mesh_file(tmp_path / "model.gltf"))
    assert "'x.bin'" in message


@pytest.mark.parametrize(
    "uri",
    [
        "http://127.0.0.1:9/x.bin",
        "https://example.invalid/x.bin",
        "HTTP://127.0.0.1:9/base64,AAAA",
        "data:application/octet-stream,%00%00",
        "//host/share/x.bin",
        "C:\\models\\x.bin",
    ],
)
def test_remote_and_odd_buffer_uris_refused(uri: str) -> None:
    _expect_refusal(lambda: load_mesh_bytes(_gltf_with_buffer_uri(uri), "gltf"))
    _expect_refusal(lambda: load_mesh_bytes(_glb_with_buffer_uri(uri), "glb"))


def test_image_uri_refused_unread(tmp_path: Path) -> None:
    with sentinel_fifo(tmp_path / "texture.png") as fifo:
        tree = json.loads(mb.gltf(mb.TRIANGLE, [[0, 1, 2]]))
        tree["images"] = [{"uri": str(fifo.path)}]
        data = json.dumps(tree).encode()
        message = _expect_refusal(lambda: fifo.call(lambda: load_mesh_bytes(data, "gltf")))
        assert "images[0].uri" in message


def test_uri_inside_an_extension_refused() -> None:
    tree = json.loads(mb.gltf(mb.TRIANGLE, [[0, 1, 2]]))
    tree["extensions"] = {"EXT_example": {"sources": [{"uri": "/etc/passwd"}]}}
    message = _expect_refusal(lambda: load_mesh_bytes(json.dumps(tree).encode(), "gltf"))
    assert "extensions.EXT_example.sources[0].uri" in message


def test_non_string_uri_refused() -> None:
    _expect_refusal(lambda: load_mesh_bytes(_gltf_with_buffer_uri(["x.bin"]), "gltf"))


def test_obj_mtllib_and_texture_are_not_followed(tmp_path: Path) -> None:
    """Material files are optional for OBJ: the mesh loads, the referenced file stays unread."""
    with sentinel_fifo(tmp_path / "ball.mtl") as fifo:
        data = mb.obj(mb.TRIANGLE, [[1, 2, 3]], head=f"mtllib {fifo.path}")
        assert len(fifo.call(lambda: load_mesh_bytes(data, "obj")).faces) == 1
        (tmp_path / "ball.obj").write_bytes(mb.obj(mb.TRIANGLE, [[1, 2, 3]], head="mtllib ball.mtl"))
        assert len(fifo.call(lambda: load_mesh_file(tmp_path / "ball.obj")).faces) == 1


def test_ply_texture_comment_is_not_followed(tmp_path: Path) -> None:
    with sentinel_fifo(tmp_path / "texture.png") as fifo:
        header = mb.ply_header("ascii", 3, 1, "property float s\nproperty float t\n")
        comment = f"format ascii 1.0\ncomment TextureFile {fifo.path}\n".encode()
        data = header.replace(b"format ascii 1.0\n", comment) + b"0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n"
        mesh = fifo.call(lambda: load_mesh_bytes(data, "ply"))
        np.testing.assert_allclose(mesh.uvs, [[0, 0], [1, 0], [0, 1]])


def test_refusing_resolver_refuses_every_lookup() -> None:
    resolver = RefusingResolver()
    for lookup in (
        lambda: resolver.get("a.bin"),
        lambda: resolver["/etc/passwd"],
        lambda: resolver.write("out.bin", b"x"),
    ):
        with pytest.raises(InputError):
            lookup()
    assert "a.bin" not in resolver and list(resolver.keys()) == []
    assert resolver.namespaced("sub") is resolver
