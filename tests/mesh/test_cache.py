"""Content ids and the bounded LRU that keeps the same upload from being parsed twice."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.ingest import MeshCache, MeshLimits, load_mesh_cached, mesh_id

from . import meshbytes as mb


def test_mesh_id_is_sha256_of_type_and_bytes() -> None:
    data = mb.export(mb.sphere(1), "ply")
    identity = mesh_id(data, "ply")
    assert identity == hashlib.sha256(b"ply\0" + data).hexdigest()[:32]
    assert mesh_id(data, ".PLY") == identity
    assert mesh_id(data, "stl") != identity
    assert mesh_id(data + b" ", "ply") != identity


def test_mesh_id_refuses_unknown_types() -> None:
    with pytest.raises(InputError):
        mesh_id(b"x", "exe")


def test_same_upload_is_parsed_once() -> None:
    cache = MeshCache()
    data = mb.export(mb.sphere(1), "ply")
    first = load_mesh_cached(data, "ply", cache=cache)
    assert load_mesh_cached(data, "ply", cache=cache) is first
    assert cache.get(mesh_id(data, "ply"), MeshLimits()) is first
    assert len(cache) == 1


def test_cached_arrays_are_read_only() -> None:
    mesh = load_mesh_cached(mb.export(mb.sphere(1), "off"), "off", cache=MeshCache())
    with pytest.raises(ValueError):
        mesh.vertices[0, 0] = 5.0
    with pytest.raises(ValueError):
        mesh.normals[0, 0] = 5.0


def test_limits_are_part_of_the_key() -> None:
    """A mesh accepted under loose limits is not handed out under stricter ones."""
    cache = MeshCache()
    data = mb.export(mb.sphere(1), "ply")  # 80 triangles
    load_mesh_cached(data, "ply", cache=cache)
    with pytest.raises(InputError, match="limit is 10"):
        load_mesh_cached(data, "ply", MeshLimits(max_triangles=10), cache=cache)


def test_errors_are_not_cached() -> None:
    cache = MeshCache()
    with pytest.raises(InputError):
        load_mesh_cached(b"", "obj", cache=cache)
    assert len(cache) == 0


def test_least_recently_used_is_evicted_by_count() -> None:
    cache = MeshCache(max_entries=2)
    uploads = [mb.export(mb.sphere(s), "ply") for s in (0, 1, 2)]
    first = load_mesh_cached(uploads[0], "ply", cache=cache)
    load_mesh_cached(uploads[1], "ply", cache=cache)
    assert load_mesh_cached(uploads[0], "ply", cache=cache) is first  # now most recent
    load_mesh_cached(uploads[2], "ply", cache=cache)
    assert cache.get(mesh_id(uploads[1], "ply"), MeshLimits()) is None
    assert cache.get(mesh_id(uploads[0], "ply"), MeshLimits()) is first
    assert len(cache) == 2


def test_eviction_by_array_bytes_keeps_the_newest() -> None:
    small, big = mb.export(mb.sphere(1), "ply"), mb.export(mb.sphere(3), "ply")
    big_mesh = load_mesh_cached(big, "ply", cache=MeshCache())
    size = sum(a.nbytes for a in (big_mesh.vertices, big_mesh.faces, big_mesh.normals))
    cache = MeshCache(max_bytes=size)
    load_mesh_cached(small, "ply", cache=cache)
    newest = load_mesh_cached(big, "ply", cache=cache)
    assert len(cache) == 1 and cache.get(mesh_id(big, "ply"), MeshLimits()) is newest
    np.testing.assert_array_equal(newest.vertices, big_mesh.vertices)


def test_views_count_the_whole_buffer_they_keep_alive() -> None:
    """A mesh whose arrays are slices of one big buffer is charged for that buffer, once."""
    from ndfshade_core.mesh.data import MeshData

    buffer = np.zeros((100_000, 6))  # 4.8 MB kept alive by two small views
    mesh = MeshData(vertices=buffer[:3, :3], faces=np.array([[0, 1, 2]]), normals=buffer[:3, 3:])
    cache = MeshCache(max_bytes=buffer.nbytes + 1000)
    cache.put("a" * 32, MeshLimits(), mesh)
    other = MeshData(vertices=np.eye(3), faces=np.array([[0, 1, 2]]), normals=np.eye(3))
    cache.put("b" * 32, MeshLimits(), other)
    assert cache.get("a" * 32, MeshLimits()) is mesh, "the shared buffer is counted once, so both fit"
    cache.put(
        "c" * 32,
        MeshLimits(),
        MeshData(vertices=np.zeros((3, 3)), faces=np.array([[0, 1, 2]]), normals=np.zeros((2000, 3))[:3]),
    )
    assert cache.get("a" * 32, MeshLimits()) is None, "counting only the views' own bytes would keep it"
