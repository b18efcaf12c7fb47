"""glTF node trees are flattened before trimesh (`mesh.gltf_nodes`): the same world transforms, in linear time."""

from __future__ import annotations

import io
import json
import struct

import numpy as np
import pytest
import trimesh

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.gltf import rewrite_json
from ndfshade_core.mesh.gltf_nodes import flatten_tree
from ndfshade_core.mesh.ingest import load_mesh_bytes

TRIANGLE = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]


def document(nodes: list[dict], roots: list[int]) -> dict:
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}
        ],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36}],
    }


def glb(tree: dict) -> bytes:
    text = json.dumps(tree).encode()
    text += b" " * (-len(text) % 4)
    binary = struct.pack("<9f", *(c for v in TRIANGLE for c in v))
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def random_tree(rng: np.random.Generator, count: int = 40) -> dict:
    """Nodes with random matrix / T, R, S, each child of an earlier node or a root; some hold the mesh."""
    nodes, roots = [], []
    for index in range(count):
        node: dict = {}
        if rng.random() < 0.3:
            matrix = np.eye(4)
            matrix[:3, :3] = rng.normal(size=(3, 3))
            matrix[:3, 3] = rng.normal(size=3)
            node["matrix"] = matrix.T.reshape(-1).tolist()
        else:
            node["translation"] = rng.normal(size=3).tolist()
            node["rotation"] = (rng.normal(size=4) * 3).tolist()  # not unit: both sides normalize
            node["scale"] = rng.uniform(0.5, 2.0, size=3).tolist()
        if rng.random() < 0.5:
            node["mesh"] = 0
        nodes.append(node)
        parent = int(rng.integers(-3, index)) if index else -1
        if parent < 0:
            roots.append(index)
        else:
            nodes[parent].setdefault("children", []).append(index)
    return document(nodes, roots)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_flattened_tree_puts_every_triangle_where_trimesh_does(seed: int) -> None:
    tree = random_tree(np.random.default_rng(seed))
    scene = trimesh.load_scene(io.BytesIO(glb(tree)), file_type="glb", process=False)
    expected = sorted(
        map(
            tuple,
            np.round(
                np.concatenate(
                    [
                        trimesh.transform_points(scene.geometry[name].vertices, transform)
                        for transform, name in (scene.graph[node] for node in scene.graph.nodes_geometry)
                    ]
                ),
                9,
            ),
        )
    )
    flat = flatten_tree(tree)
    assert all(set(node) == {"mesh", "matrix"} for node in flat["nodes"])
    assert len(flat["nodes"]) == sum("mesh" in node for node in tree["nodes"])
    mesh = load_mesh_bytes(glb(tree), "glb")
    got = sorted(map(tuple, np.round(np.asarray(mesh.vertices), 9)))
    assert len(got) == len(expected)
    np.testing.assert_allclose(got, expected, atol=1e-6)


def test_a_deep_chain_is_baked_in_one_pass() -> None:
    depth = 2000
    nodes = [{"children": [i + 1], "translation": [0.001, 0, 0]} for i in range(depth - 1)] + [
        {"mesh": 0, "translation": [0.001, 0, 0]}
    ]
    flat = flatten_tree(document(nodes, [0]))
    assert len(flat["nodes"]) == 1 and flat["nodes"][0]["matrix"][12] == pytest.approx(2.0)
    mesh = load_mesh_bytes(rewrite_json(glb(document(nodes, [0])), "glb", lambda tree, _: flatten_tree(tree)), "glb")
    assert float(np.max(mesh.vertices[:, 0])) == pytest.approx(3.0)


@pytest.mark.parametrize(
    "nodes, roots, message",
    [
        ([{"children": [1]}, {"children": [0], "mesh": 0}], [0], "reached twice"),
        ([{"children": [2]}, {"children": [2]}, {"mesh": 0}], [0, 1], "reached twice"),
        ([{"children": [5]}], [0], "does not exist"),
        ([{"mesh": 0, "translation": [0, "x", 0]}], [0], r"nodes\[0\].translation must be 3 finite numbers"),
        ([{"mesh": 0, "matrix": [1] * 15}], [0], "must be 16 finite numbers"),
        ([{"mesh": 0, "children": 3}], [0], "must be a list"),
    ],
)
def test_malformed_trees_are_refused_naming_the_node(nodes: list, roots: list, message: str) -> None:
    with pytest.raises(InputError, match=message) as error:
        load_mesh_bytes(glb(document(nodes, roots)), "glb")
    assert error.value.field == "file"
