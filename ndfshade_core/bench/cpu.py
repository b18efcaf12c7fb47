"""CPU baselines of `ndfshade bench`: NDF normalization vs `numpy.sum`, mesh ingest vs trimesh."""

from __future__ import annotations

import io
import time
from statistics import median
from typing import Callable

import numpy as np


def median_seconds(work: Callable[[], object], repeats: int, warmup: int = 1) -> tuple[float, float]:
    """Median (wall, process CPU) seconds of `repeats` calls after `warmup` untimed ones."""
    for _ in range(warmup):
        work()
    walls, cpus = [], []
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        work()
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return median(walls), median(cpus)


def _row(task: str, ours: tuple[float, float], baseline: str, theirs: tuple[float, float]) -> dict:
    return {
        "task": task,
        "ms": ours[0] * 1e3,
        "cpu_ms": ours[1] * 1e3,
        "baseline": baseline,
        "baseline_ms": theirs[0] * 1e3,
        "baseline_cpu_ms": theirs[1] * 1e3,
        "ratio": ours[0] / theirs[0],
        "cpu_ratio": ours[1] / theirs[1] if theirs[1] > 0 else None,
    }


def normalization_row(size: int, repeats: int) -> dict:
    """`normalize_ndf` of a size² RGB image beside a plain `numpy.sum` of the same array."""
    from ..ndf import normalize_ndf
    from ..ndf.presets import beckmann

    raw = beckmann(size, 0.3) * np.array([1.0, 0.8, 0.6])
    ours = median_seconds(lambda: normalize_ndf(raw, "luminance"), repeats)
    baseline = median_seconds(lambda: np.sum(raw), repeats)
    return _row(f"NDF normalization, {size}² RGB", ours, "numpy.sum", baseline)


def binary_ply(triangles: int) -> bytes:
    """A binary PLY of a folded grid with about `triangles` triangles (and no degenerate ones)."""
    import trimesh

    from ..mesh.builtin import cloth

    side = int(np.ceil(np.sqrt(triangles / 2.0))) + 1
    sheet = cloth(resolution=side)
    mesh = trimesh.Trimesh(sheet.vertices, sheet.faces, process=False)
    exported = mesh.export(file_type="ply", encoding="binary")
    if not isinstance(exported, bytes):
        raise TypeError(f"trimesh exported a binary PLY as {type(exported).__name__}, not bytes")
    return exported


def ingest_row(triangles: int, repeats: int) -> dict:
    """`mesh.load_mesh_bytes` of a binary PLY beside plain `trimesh.load` of the same bytes."""
    import trimesh

    from ..mesh.ingest import load_mesh_bytes

    data = binary_ply(triangles)
    count = len(load_mesh_bytes(data, "ply").faces)
    ours = median_seconds(lambda: load_mesh_bytes(data, "ply"), repeats, warmup=0)
    baseline = median_seconds(lambda: trimesh.load(io.BytesIO(data), file_type="ply"), repeats, warmup=0)
    return _row(f"mesh ingest, binary PLY, {count:,} triangles", ours, "trimesh.load", baseline)
