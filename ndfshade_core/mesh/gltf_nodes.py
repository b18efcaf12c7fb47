"""Flatten a glTF scene's node tree into root nodes with baked world matrices, in linear time.

trimesh walks the tree edge by edge and then finds each mesh node's world transform along its
path from the root, which grows much faster than the depth (a 500-node parent chain: 23 s, 250
nodes that each hold a mesh: 85 s). So the tree is flattened first, one visit per node: each node
of the scene trimesh loads (`scene`, else the first) that holds a mesh becomes a root node whose
`matrix` is its world transform (its parents' times its own `matrix`·T·R·S, as glTF and trimesh
compose them); other nodes go. A node reached twice (a cycle, a shared child) is refused: glTF
nodes form trees.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import InputError
from .limits import FIELD


def flatten_tree(tree: dict[str, Any]) -> dict[str, Any]:
    """`tree` with `nodes` replaced by the scene's mesh nodes, each a root with its world `matrix`."""
    scenes = tree.get("scenes")
    if not isinstance(scenes, list) or not scenes:
        return tree
    index = tree.get("scene", 0)
    if not _is_index(index, len(scenes)) or not isinstance(scenes[index], dict):
        raise InputError(f"glTF scene {index!r} does not exist", FIELD)
    nodes = tree.get("nodes", [])
    nodes = nodes if isinstance(nodes, list) else []
    reached = [False] * len(nodes)
    stack = [(root, np.eye(4)) for root in reversed(_indices(scenes[index].get("nodes", []), f"scenes[{index}].nodes"))]
    flat = []
    while stack:
        node_index, parent = stack.pop()
        if not _is_index(node_index, len(nodes)) or not isinstance(nodes[node_index], dict):
            raise InputError(f"glTF scene refers to node {node_index!r}, which does not exist", FIELD)
        if reached[node_index]:
            raise InputError(
                f"glTF node {node_index} is reached twice from the scene (a cycle or a shared child): "
                "glTF nodes must form trees",
                FIELD,
            )
        reached[node_index] = True
        node = nodes[node_index]
        world = parent @ _local_matrix(node, node_index)
        if "mesh" in node:
            flat.append({"mesh": node["mesh"], "matrix": world.T.reshape(-1).tolist()})
        children = _indices(node.get("children", []), f"nodes[{node_index}].children")
        stack.extend((child, world) for child in reversed(children))
    return {**tree, "nodes": flat, "scenes": [{"nodes": list(range(len(flat)))}], "scene": 0}


def _local_matrix(node: dict[str, Any], index: int) -> np.ndarray:
    """The node's `matrix` (column-major) times its translation, rotation (unit quaternion x, y, z, w) and scale."""
    matrix = np.eye(4)
    if "matrix" in node:
        matrix = np.array(_numbers(node, "matrix", 16, index)).reshape(4, 4).T
    if "translation" in node:
        step = np.eye(4)
        step[:3, 3] = _numbers(node, "translation", 3, index)
        matrix = matrix @ step
    if "rotation" in node:
        matrix = matrix @ _rotation(_numbers(node, "rotation", 4, index))
    if "scale" in node:
        matrix = matrix @ np.diag([*_numbers(node, "scale", 3, index), 1.0])
    return matrix


def _rotation(quaternion: list[float]) -> np.ndarray:
    """The rotation of quaternion (x, y, z, w), normalized first (identity for a zero one, as trimesh does)."""
    q = np.array(quaternion, dtype=np.float64)
    norm = float(np.dot(q, q))
    matrix = np.eye(4)
    if norm < 1e-12:
        return matrix
    x, y, z, w = q * math.sqrt(2.0 / norm)
    matrix[:3, :3] = [
        [1 - y * y - z * z, x * y - z * w, x * z + y * w],
        [x * y + z * w, 1 - x * x - z * z, y * z - x * w],
        [x * z - y * w, y * z + x * w, 1 - x * x - y * y],
    ]
    return matrix


def _numbers(node: dict[str, Any], key: str, count: int, index: int) -> list[float]:
    value = node[key]
    if (
        not isinstance(value, list)
        or len(value) != count
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    ):
        raise InputError(f"glTF nodes[{index}].{key} must be {count} finite numbers", FIELD)
    return [float(v) for v in value]


def _indices(value: Any, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise InputError(f"glTF {where} must be a list of node indices", FIELD)
    return value


def _is_index(value: Any, length: int) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and 0 <= value < length
