"""CPU baselines of `ndfshade bench`: NDF normalization vs `numpy.sum`, mesh ingest vs trimesh."""

from __future__ import annotations

import io
import time
from statistics import median
from typing import Callable

import numpy as np


def median_seconds(work: Callable[[], object], repeats: int, warmup: int = 1) -> float:
    """Median wall time of `repeats` calls after `warmup` untimed ones."""
    for _ in range(warmup):
        work()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return median(times)


def normalization_row(size: int, repeats: int) -> dict:
    """`normalize_ndf` of a size² RGB image beside a plain `numpy.sum` of the same array."""
    from .ndf import normalize_ndf
    from .ndf.presets import beckmann

    raw = beckmann(size, 0.3) * np.array([1.0, 0.8, 0.6])
    ours = median_seconds(lambda: normalize_ndf(raw, "luminance"), repeats)
    baseline = median_seconds(lambda: np.sum(raw), repeats)
    return {"task": f"NDF normalization, {size}² RGB", "ms": ours * 1e3, "baseline": "numpy.sum",
            "baseline_ms": baseline * 1e3, "ratio": ours / baseline}


def binary_ply(triangles: int) -> bytes:
    """A binary PLY of a folded grid with about `triangles` triangles (and no degenerate ones)."""
    import trimesh

    from .builtin_meshes import cloth

    side = int(np.ceil(np.sqrt(triangles / 2.0))) + 1
    sheet = cloth(resolution=side)
    mesh = trimesh.Trimesh(sheet.vertices, sheet.faces, process=False)
    return mesh.export(file_type="ply", encoding="binary")


def ingest_row(triangles: int, repeats: int) -> dict:
    """`mesh.load_mesh_bytes` of a binary PLY beside plain `trimesh.load` of the same bytes."""
    import trimesh

    from .mesh import load_mesh_bytes

    data = binary_ply(triangles)
    count = len(load_mesh_bytes(data, "ply").faces)
    ours = median_seconds(lambda: load_mesh_bytes(data, "ply"), repeats, warmup=0)
    baseline = median_seconds(lambda: trimesh.load(io.BytesIO(data), file_type="ply", force="mesh"), repeats,
                              warmup=0)
    return {"task": f"mesh ingest, binary PLY, {count:,} triangles", "ms": ours * 1e3, "baseline": "trimesh.load",
            "baseline_ms": baseline * 1e3, "ratio": ours / baseline}
