"""Ingest speed: `load_mesh_bytes` of a binary PLY beside plain `trimesh.load` of the same bytes.

The issue's target is a ratio measured in one run (≤ 2× for 1M triangles), so both are timed
alternately on the same bytes, after one warm-up each, and the medians compared.
`python -m ndfshade_core.mesh_bench [TRIANGLES] [REPEATS]` prints the figures.
"""

from __future__ import annotations

import io
import statistics
import sys
import time

from .builtin_meshes import torus
from .mesh import load_mesh_bytes
from .mesh_limits import MeshLimits


def ply_bytes(triangles: int) -> bytes:
    """A binary little-endian PLY (float32 xyz, int32 faces) of a torus with about `triangles` faces."""
    import trimesh

    rings = max(2, int(round((triangles / 4) ** 0.5)))
    segments = max(2, int(round(triangles / (2 * rings))))
    mesh = torus(segments=segments, rings=rings)
    return trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).export(file_type="ply")


def measure_ingest(triangles: int = 1_000_000, repeats: int = 5) -> dict[str, float]:
    """Median seconds of our ingest and of `trimesh.load` on one generated PLY, and their ratio."""
    import trimesh

    data = ply_bytes(triangles)
    limits = MeshLimits(max_bytes=max(len(data), MeshLimits().max_bytes))
    ours, theirs = [], []
    faces = 0
    for round_index in range(repeats + 1):
        began = time.perf_counter()
        faces = len(load_mesh_bytes(data, "ply", limits).faces)
        middle = time.perf_counter()
        trimesh.load(io.BytesIO(data), file_type="ply")
        ended = time.perf_counter()
        if round_index:   # the first round warms imports and caches
            ours.append(middle - began)
            theirs.append(ended - middle)
    ingest, load = statistics.median(ours), statistics.median(theirs)
    return {"triangles": faces, "bytes": len(data), "ingest_s": ingest, "trimesh_load_s": load,
            "ratio": ingest / load}


def main(argv: list[str]) -> int:
    triangles = int(argv[0]) if argv else 1_000_000
    repeats = int(argv[1]) if len(argv) > 1 else 5
    result = measure_ingest(triangles, repeats)
    print(f"binary PLY, {result['triangles']} triangles, {result['bytes'] / 2**20:.1f} MiB: "
          f"ingest {result['ingest_s'] * 1000:.0f} ms, trimesh.load {result['trimesh_load_s'] * 1000:.0f} ms, "
          f"ratio {result['ratio']:.2f} (median of {repeats})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
