"""Randomly damaged files (fixed seeds): every outcome is an InputError or a valid mesh, never a crash."""

from __future__ import annotations

import json
import random

import numpy as np
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.data import MeshData
from ndfshade_core.mesh.ingest import load_mesh_bytes

from . import meshbytes as mb

CASES = 150


def _samples() -> dict[str, bytes]:
    mesh = mb.sphere(1, uv=True)
    samples = {kind: mb.export(mesh, kind) for kind in mb.FORMATS}
    samples["ply-ascii"] = mb.export(mesh, "ply", encoding="ascii")
    samples["stl-ascii"] = mb.export(mesh, "stl_ascii")
    return samples


def _damage(data: bytes, rng: random.Random) -> bytes:
    out = bytearray(data)
    for _ in range(rng.randint(1, 6)):
        at = rng.randrange(len(out) + 1)
        choice = rng.random()
        if choice < 0.35 and out:
            out[min(at, len(out) - 1)] = rng.randrange(256)
        elif choice < 0.5:
            out[at:at] = rng.choice([b"0", b"-", b"\n", b" 9999999", b"nan", b"1e308", b"/"])
        elif choice < 0.7:
            del out[at : at + rng.randint(1, 64)]
        elif choice < 0.8:
            del out[at:]
        else:
            source = rng.randrange(len(out) + 1)
            out[at:at] = out[source : source + rng.randint(1, 200)]
    return bytes(out)


def _assert_valid(mesh: MeshData) -> None:
    assert np.isfinite(mesh.vertices).all() and np.abs(mesh.vertices).max() <= 1e15
    assert mesh.faces.min() >= 0 and mesh.faces.max() < len(mesh.vertices)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-9)
    if mesh.uvs is not None:
        assert mesh.uvs.shape == (len(mesh.vertices), 2) and np.isfinite(mesh.uvs).all()


def _load(data: bytes, kind: str) -> str:
    try:
        _assert_valid(load_mesh_bytes(data, kind))
        return "loaded"
    except InputError as error:
        assert error.field == "file" and error.message
        return "refused"


@pytest.mark.parametrize("seed", [1, 2])
def test_damaged_bytes(seed: int) -> None:
    rng = random.Random(seed)
    samples = _samples()
    outcomes = [
        _load(_damage(samples[name], rng), name.split("-")[0])
        for name in (rng.choice(sorted(samples)) for _ in range(CASES))
    ]
    assert "refused" in outcomes


def _paths(node, prefix=()):
    if isinstance(node, dict):
        for key, value in node.items():
            yield prefix + (key,)
            yield from _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield prefix + (index,)
            yield from _paths(value, prefix + (index,))


JSON_VALUES = [
    0,
    -1,
    1,
    2,
    3,
    5,
    7,
    10**12,
    2**32,
    1.5,
    "x",
    "",
    None,
    True,
    [],
    {},
    [0, 1],
    5121,
    5123,
    5125,
    5126,
    "VEC2",
    "MAT4",
    "SCALAR",
]


@pytest.mark.parametrize("seed", [1, 2])
def test_damaged_gltf_json(seed: int) -> None:
    """Wrong types, counts, indices and modes anywhere in the glTF tree."""
    rng = random.Random(seed)
    sphere = mb.sphere(1)
    tree, blob = mb.gltf_tree(sphere.vertices, sphere.faces, buffer_uri=None, normals=sphere.vertex_normals)
    outcomes = []
    for _ in range(CASES):
        damaged = json.loads(json.dumps(tree))
        for _ in range(rng.randint(1, 3)):
            path = rng.choice(list(_paths(damaged)))
            parent = damaged
            for key in path[:-1]:
                parent = parent[key]
            if rng.random() < 0.8 or not isinstance(parent, dict):
                parent[path[-1]] = json.loads(json.dumps(rng.choice(JSON_VALUES)))
            else:
                del parent[path[-1]]
        outcomes.append(_load(mb.glb(damaged, blob), "glb"))
    assert "refused" in outcomes and "loaded" in outcomes
