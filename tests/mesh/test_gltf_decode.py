"""glTF data trimesh reads wrong, decoded before it parses (`ndfshade_core.mesh.gltf_decode`).

Every file is made here: Draco streams by DracoPy, meshopt streams by meshopt's encoder, sparse
and quantized accessors by hand; the loaded geometry is compared with the arrays encoded (or,
for lossy Draco, with DracoPy's own decode of the stream).
"""

from __future__ import annotations

import json

import DracoPy
import meshopt
import numpy as np
import pytest
import trimesh

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.ingest import load_mesh_bytes
from ndfshade_core.mesh.limits import MeshLimits

from .meshbytes import data_uri, glb


def tall_sphere() -> trimesh.Trimesh:
    """An icosphere stretched to y ∈ [-4, 4], so flat or zero geometry cannot pass for it."""
    mesh = trimesh.creation.icosphere(2)
    mesh.vertices[:, 1] *= 4.0
    return mesh


def corners(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each triangle's corner positions, rotated to start at its smallest corner, rows sorted: the
    triangles as a set, whatever the vertex order, merging or rotation within a triangle."""
    triangles = np.round(np.asarray(vertices, np.float64)[np.asarray(faces)], 4)
    keys = [tuple(map(tuple, t)) for t in triangles]
    rotated = []
    for t in keys:
        start = min(range(3), key=lambda i: t[i])
        rotated.append(t[start:] + t[:start])
    return np.array(sorted(rotated))


def document(accessors: list, views: list, attributes: dict, indices: int | None, **extra) -> dict:
    """A one-mesh glTF tree over the given accessors and views (the GLB chunk is buffer 0)."""
    primitive = {"attributes": attributes, "mode": 4, **({"indices": indices} if indices is not None else {})}
    primitive.update(extra.pop("primitive", {}))
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [extra.pop("node", {"mesh": 0})],
        "meshes": [{"primitives": [primitive]}],
        "accessors": accessors,
        "bufferViews": views,
        **extra,
    }


def draco_glb(mesh: trimesh.Trimesh, declared_faces: int | None = None) -> tuple[bytes, bytes]:
    """A GLB whose one primitive is Draco-compressed (positions and normals), and the Draco stream."""
    stream = DracoPy.encode(mesh.vertices, mesh.faces, normals=mesh.vertex_normals)
    decoded = DracoPy.decode(stream)
    ids = {attribute["attribute_type"]: attribute["unique_id"] for attribute in decoded.attributes}
    count = len(decoded.points)
    tree = document(
        accessors=[
            {"componentType": 5125, "count": 3 * (declared_faces or len(mesh.faces)), "type": "SCALAR"},
            {"componentType": 5126, "count": count, "type": "VEC3", "min": [-1, -4, -1], "max": [1, 4, 1]},
            {"componentType": 5126, "count": count, "type": "VEC3"},
        ],
        views=[{"buffer": 0, "byteOffset": 0, "byteLength": len(stream)}],
        attributes={"POSITION": 1, "NORMAL": 2},
        indices=0,
        primitive={
            "extensions": {
                "KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": ids[0], "NORMAL": ids[1]}}
            }
        },
        buffers=[{"byteLength": len(stream)}],
        extensionsUsed=["KHR_draco_mesh_compression"],
        extensionsRequired=["KHR_draco_mesh_compression"],
    )
    return glb(tree, stream), stream


def test_draco_geometry_is_decoded() -> None:
    data, stream = draco_glb(tall_sphere())
    loaded = load_mesh_bytes(data, "glb")
    reference = DracoPy.decode(stream)
    assert len(loaded.faces) == len(reference.faces)
    assert np.array_equal(corners(loaded.vertices, loaded.faces), corners(reference.points, reference.faces))
    assert loaded.vertices[:, 1].max() == pytest.approx(4.0, abs=1e-3)


def test_a_draco_stream_with_more_triangles_than_declared_is_refused() -> None:
    data, _ = draco_glb(tall_sphere(), declared_faces=10)
    with pytest.raises(InputError, match="declares 30 SCALAR items; the Draco indices data holds 960"):
        load_mesh_bytes(data, "glb")


def test_damaged_draco_data_is_refused_in_words() -> None:
    data, stream = draco_glb(tall_sphere())
    start = data.index(stream)
    damaged = data[: start + 8] + b"\xff" * (len(stream) - 8) + data[start + len(stream) :]
    with pytest.raises(InputError, match="Draco-compressed data is damaged"):
        load_mesh_bytes(damaged, "glb")


def plain_accessors(vertices: np.ndarray, faces: np.ndarray) -> tuple[bytes, list, list]:
    """(blob, views, accessors) of float32 positions (accessor 0) and uint32 indices (accessor 1)."""
    positions, indices = np.asarray(vertices, "<f4").tobytes(), np.asarray(faces, "<u4").tobytes()
    views = [
        {"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
        {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)},
    ]
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": len(vertices), "type": "VEC3"},
        {"bufferView": 1, "componentType": 5125, "count": int(np.size(faces)), "type": "SCALAR"},
    ]
    return positions + indices, views, accessors


GRID = np.array([[x, 0.0, z] for z in range(3) for x in range(3)], float)
GRID_FACES = np.array([[r * 3 + c, r * 3 + c + 3, r * 3 + c + 1] for r in range(2) for c in range(2)])
GRID_FACES = np.concatenate([GRID_FACES, [[f[2], f[1], f[1] + 1] for f in GRID_FACES]])


@pytest.mark.parametrize("with_base", [True, False], ids=["over-a-buffer", "over-zeros"])
def test_sparse_accessors_are_applied(with_base: bool) -> None:
    """As Khronos' SimpleSparseAccessor: a few vertices raised to y = 4 by sparse substitution."""
    blob, views, accessors = plain_accessors(GRID if with_base else np.zeros_like(GRID), GRID_FACES)
    raised = np.array([4, 7], "<u2")
    lifted = GRID[raised] + [0.0, 4.0, 0.0]
    sparse = {
        "count": 2,
        "indices": {"bufferView": 2, "componentType": 5123},
        "values": {"bufferView": 3},
    }
    views += [
        {"buffer": 0, "byteOffset": len(blob), "byteLength": 4},
        {"buffer": 0, "byteOffset": len(blob) + 4, "byteLength": 24},
    ]
    blob += raised.tobytes() + np.asarray(lifted, "<f4").tobytes()
    accessors[0]["sparse"] = sparse
    if not with_base:
        del accessors[0]["bufferView"]
    tree = document(accessors, views, {"POSITION": 0}, 1, buffers=[{"byteLength": len(blob)}])
    loaded = load_mesh_bytes(glb(tree, blob), "glb")
    expected = (GRID if with_base else np.zeros_like(GRID)).copy()
    expected[raised] = lifted
    triangles = expected[GRID_FACES]
    kept = np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]), axis=1) > 0
    assert loaded.vertices[:, 1].max() == pytest.approx(4.0)
    assert np.array_equal(corners(loaded.vertices, loaded.faces), corners(expected, GRID_FACES[kept]))


def test_sparse_indices_past_the_accessor_are_refused() -> None:
    blob, views, accessors = plain_accessors(GRID, GRID_FACES)
    views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": 16})
    blob += np.array([99, 0], "<u2").tobytes() + np.zeros(3, "<f4").tobytes()
    accessors[0]["sparse"] = {
        "count": 1,
        "indices": {"bufferView": 2, "componentType": 5123},
        "values": {"bufferView": 2, "byteOffset": 4},
    }
    tree = document(accessors, views, {"POSITION": 0}, 1, buffers=[{"byteLength": len(blob)}])
    with pytest.raises(InputError, match="sparse.indices point past the accessor's 9 items"):
        load_mesh_bytes(glb(tree, blob), "glb")


def test_normalized_integer_positions_are_dequantized() -> None:
    """KHR_mesh_quantization alone: int16 normalized positions, the node's scale giving metres."""
    mesh = tall_sphere()
    quantized = np.round(mesh.vertices / 4.0 * 32767).astype("<i2")
    positions, indices = quantized.tobytes(), np.asarray(mesh.faces, "<u4").tobytes()
    positions += b"\0" * (-len(positions) % 4)
    tree = document(
        accessors=[
            {"bufferView": 0, "componentType": 5122, "normalized": True, "count": len(quantized), "type": "VEC3"},
            {"bufferView": 1, "componentType": 5125, "count": int(np.size(mesh.faces)), "type": "SCALAR"},
        ],
        views=[
            {"buffer": 0, "byteOffset": 0, "byteLength": quantized.nbytes, "byteStride": 8},
            {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)},
        ],
        attributes={"POSITION": 0},
        indices=1,
        node={"mesh": 0, "scale": [4.0, 4.0, 4.0]},
        buffers=[{"byteLength": len(positions) + len(indices)}],
        extensionsUsed=["KHR_mesh_quantization"],
        extensionsRequired=["KHR_mesh_quantization"],
    )
    # a byteStride of 8 (6 bytes of data, 2 of padding), as quantizers align rows: re-lay the rows
    padded = np.zeros((len(quantized), 4), "<i2")
    padded[:, :3] = quantized
    positions = padded.tobytes()
    tree["bufferViews"][0]["byteLength"] = len(positions)
    tree["bufferViews"][1]["byteOffset"] = len(positions)
    loaded = load_mesh_bytes(glb(tree, positions + indices), "glb")
    expected = np.maximum(quantized / 32767.0, -1.0) * 4.0
    assert np.array_equal(corners(loaded.vertices, loaded.faces), corners(expected, mesh.faces))
    assert loaded.vertices[:, 1].max() == pytest.approx(4.0, abs=1e-3)


def meshopt_gltf(mesh: trimesh.Trimesh) -> bytes:
    """A .gltf whose views are meshopt-compressed (embedded) over a fallback buffer without data."""
    rows = np.asarray(mesh.vertices, "<f4").view(np.uint8).reshape(len(mesh.vertices), 12)
    indices = np.asarray(mesh.faces, "<u4").reshape(-1)
    attributes = meshopt.encode_gltf_buffer(rows, "ATTRIBUTES")
    triangles = meshopt.encode_gltf_buffer(indices, "TRIANGLES")
    packed = attributes + b"\0" * (-len(attributes) % 4) + triangles
    tree = document(
        accessors=[
            {"bufferView": 0, "componentType": 5126, "count": len(rows), "type": "VEC3"},
            {"bufferView": 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"},
        ],
        views=[
            {
                "buffer": 1,
                "byteLength": rows.nbytes,
                "byteStride": 12,
                "extensions": {
                    "EXT_meshopt_compression": {
                        "buffer": 0,
                        "byteLength": len(attributes),
                        "byteStride": 12,
                        "count": len(rows),
                        "mode": "ATTRIBUTES",
                    }
                },
            },
            {
                "buffer": 1,
                "byteOffset": rows.nbytes,
                "byteLength": indices.nbytes,
                "extensions": {
                    "EXT_meshopt_compression": {
                        "buffer": 0,
                        "byteOffset": len(packed) - len(triangles),
                        "byteLength": len(triangles),
                        "byteStride": 4,
                        "count": len(indices),
                        "mode": "TRIANGLES",
                    }
                },
            },
        ],
        attributes={"POSITION": 0},
        indices=1,
        buffers=[
            {"byteLength": len(packed), "uri": data_uri(packed)},
            {"byteLength": rows.nbytes + indices.nbytes, "extensions": {"EXT_meshopt_compression": {"fallback": True}}},
        ],
        extensionsUsed=["EXT_meshopt_compression"],
        extensionsRequired=["EXT_meshopt_compression"],
    )
    return json.dumps(tree).encode()


def test_meshopt_views_are_decoded() -> None:
    mesh = tall_sphere()
    loaded = load_mesh_bytes(meshopt_gltf(mesh), "gltf")
    assert len(loaded.faces) == len(mesh.faces)
    assert np.array_equal(corners(loaded.vertices, loaded.faces), corners(mesh.vertices, mesh.faces))


def test_damaged_meshopt_data_is_refused_in_words() -> None:
    tree = json.loads(meshopt_gltf(tall_sphere()))
    tree["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["byteLength"] //= 2  # cut short
    with pytest.raises(InputError, match="meshopt-compressed data is damaged"):
        load_mesh_bytes(json.dumps(tree).encode(), "gltf")


def test_decoded_bytes_are_bounded_before_meshopt_runs() -> None:
    tree = json.loads(meshopt_gltf(tall_sphere()))
    tree["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["count"] = 10**9
    with pytest.raises(InputError, match="decodes to more data than the triangle limit allows"):
        load_mesh_bytes(json.dumps(tree).encode(), "gltf", MeshLimits(max_triangles=10_000))


def mutations(tree: dict, seed: int, count: int):
    """`count` copies of `tree`, each with one to three fields (uris kept) set to a hostile value."""
    values = [None, -1, 0, 1, 10**12, "x", [], {}, True, 2.5, "NONE", "ATTRIBUTES"]
    rng = np.random.default_rng(seed)

    def fields(node, path=()):
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
        for key, value in items:
            if key != "uri":
                yield (*path, key)
                yield from fields(value, (*path, key))

    paths = list(fields(tree))
    for _ in range(count):
        mutated = json.loads(json.dumps(tree))
        for _ in range(rng.integers(1, 4)):
            *parents, last = paths[rng.integers(len(paths))]
            node = mutated
            try:
                for key in parents:
                    node = node[key]
                node[last] = values[rng.integers(len(values))]
            except (KeyError, IndexError, TypeError):
                pass  # an earlier mutation removed the path
        yield mutated


@pytest.mark.parametrize("kind", ["draco", "meshopt"])
def test_mutated_compressed_files_are_refused_or_loaded_never_crash(kind: str) -> None:
    """Hostile field values in the extensions and accessors give InputError (400), not a server error."""
    if kind == "meshopt":
        tree, blob = json.loads(meshopt_gltf(tall_sphere())), None
    else:
        data, blob = draco_glb(tall_sphere())
        tree = json.loads(data[20 : 20 + int.from_bytes(data[12:16], "little")])
    for mutated in mutations(tree, seed=23, count=150):
        try:
            load_mesh_bytes(
                json.dumps(mutated).encode() if blob is None else glb(mutated, blob), "gltf" if blob is None else "glb"
            )
        except InputError:
            pass
