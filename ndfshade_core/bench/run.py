"""`ndfshade bench`: the speed/accuracy trade of the tiers, measured in one run (docs/measurements.md, "Measured:
speed against accuracy").

For each fixed scene (`scenes`): the float64 reference once, then every GL tier and
the GL baselines (`baselines`) timed round-robin (so drift in a shared machine's load
hits all alike), medians of warm renders; each tier's error against the reference via
`metrics.error_stats`. CPU rows (`cpu`) compare NDF normalization and mesh ingest
with numpy/trimesh. Targets are ratios and dB from this one run.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field, replace
from statistics import median
from typing import Any, Callable

import numpy as np

from ..metrics import error_stats
from .scenes import BenchScene, bench_scenes

FORMAT = "ndfshade.bench/1"
TIER_RUNS: tuple[tuple[str, dict[str, Any]], ...] = (("ndf", {}), ("vertex", {}), ("pixel", {}))
TERM_COST_RUNS = (
    ("pixel, no shadowing", {"shadowing": False}),
    ("pixel, no Fresnel", {"fresnel": False}),
    ("vertex, seed NDF coords", {"vertex_ndf_coords": True}),
)
DEFAULT_SHADER = "pyrender default shader (1 spp, float)"
SHIPPED_SHADER = "pyrender default shader (as shipped: 4x MSAA, RGBA8)"
UNLIT = "unlit one-texture-fetch draw"


@dataclass
class Settings:
    """How much work a run does (full or --quick)."""

    quick: bool
    repeats: int
    warmup: int = 2
    normalize_size: int = 1024
    ply_triangles: int = 1_000_000
    cpu_repeats: int = 3

    @classmethod
    def make(cls, quick: bool) -> "Settings":
        if quick:
            return cls(quick=True, repeats=3, warmup=1, normalize_size=256, ply_triangles=50_000, cpu_repeats=2)
        return cls(quick=False, repeats=15)


@dataclass
class BenchResult:
    """Every measured row, the targets checked against them, and where they were measured."""

    settings: Settings
    device: str
    rows: list[dict[str, Any]] = field(default_factory=list)
    cpu: list[dict[str, Any]] = field(default_factory=list)
    targets: list[dict[str, Any]] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "quick": self.settings.quick,
            "repeats": self.settings.repeats,
            "device": self.device,
            "rows": self.rows,
            "cpu": self.cpu,
            "targets": self.targets,
        }


def run_bench(quick: bool = False, progress: Callable[[str], None] | None = None) -> BenchResult:
    """Measure everything; `progress` is told what is being measured."""
    from OpenGL import GL

    from ..render.gl import warm_renderer

    settings = Settings.make(quick)
    warm_renderer()
    result = BenchResult(settings, device=GL.glGetString(GL.GL_RENDERER).decode())
    for case in bench_scenes(quick):
        if progress:
            progress(case.name)
        result.rows += scene_rows(case, settings)
    if progress:
        progress("NDF normalization and mesh ingest")
    from .cpu import ingest_row, normalization_row

    result.cpu = [
        normalization_row(settings.normalize_size, settings.cpu_repeats * 5),
        ingest_row(settings.ply_triangles, settings.cpu_repeats),
    ]
    result.targets = check_targets(result)
    return result


def scene_rows(case: BenchScene, settings: Settings) -> list[dict[str, Any]]:
    """Reference, tiers and baselines of one scene."""
    from ..render import RenderOptions
    from ..render.gl import render_gl
    from ..render.reference import render_reference
    from .baselines import DefaultShaderFloat, DefaultShaderShipped, UnlitTextureDraw

    start = time.perf_counter()
    reference = render_reference(case.scene, case.material, RenderOptions(tier="reference"), case.mesh)
    reference_ms = (time.perf_counter() - start) * 1e3

    runs: dict[str, tuple[str, Callable[[], np.ndarray]]] = {}
    term_runs = TERM_COST_RUNS if case.name == "smooth sphere" else ()
    for label, overrides in TIER_RUNS + term_runs:
        options = RenderOptions(tier=label.split(",")[0], **overrides)
        runs[label] = ("tier", functools.partial(render_gl, case.scene, case.material, options, case.mesh))
    if term_runs:  # what the second light costs the ndf tier (no error column: another scene)
        one_light = replace(case.scene, lights=case.scene.lights[:1])
        runs["ndf, first light only"] = (
            "cost",
            lambda: render_gl(one_light, case.material, RenderOptions(tier="ndf"), case.mesh),
        )
    for label, baseline in (
        (DEFAULT_SHADER, DefaultShaderFloat),
        (SHIPPED_SHADER, DefaultShaderShipped),
        (UNLIT, UnlitTextureDraw),
    ):
        runs[label] = ("baseline", baseline(case))
    images = {label: work() for label, (_, work) in runs.items()}
    times = round_robin({label: work for label, (_, work) in runs.items()}, settings)

    common = {
        "scene": case.name,
        "vertices": len(case.mesh.vertices),
        "triangles": len(case.mesh.faces),
        "size": f"{case.scene.width}x{case.scene.height}",
    }
    rows = [
        {
            **common,
            "kind": "tier",
            "name": "reference",
            "ms": reference_ms,
            **error_stats(reference, reference),
            "edge_pixels": 0,
        }
    ]
    for label, (kind, _) in runs.items():
        row = {**common, "kind": kind, "name": label, "ms": times[label][0], "cpu_ms": times[label][1]}
        if kind == "tier":
            row.update(error_stats(images[label], reference, case.scene.exposure))
            row["edge_pixels"] = int(np.count_nonzero((images[label][..., 3] > 0) != (reference[..., 3] > 0)))
        rows.append(row)
    return rows


def round_robin(works: dict[str, Callable[[], object]], settings: Settings) -> dict[str, tuple[float, float]]:
    """Median (wall ms, CPU ms) of each work, interleaved: warm-ups, then one call of each per round.

    CPU time is this process's, all threads (llvmpipe rasterizes in our own threads), so it
    counts the work done even when other processes load the machine and stretch wall time.
    """
    for _ in range(settings.warmup):
        for work in works.values():
            work()
    samples: dict[str, list[tuple[float, float]]] = {label: [] for label in works}
    for _ in range(settings.repeats):
        for label, work in works.items():
            wall, cpu = time.perf_counter(), time.process_time()
            work()
            samples[label].append(((time.perf_counter() - wall) * 1e3, (time.process_time() - cpu) * 1e3))
    return {label: (median(v[0] for v in values), median(v[1] for v in values)) for label, values in samples.items()}


def _row(result: BenchResult, scene: str, name: str) -> dict[str, Any]:
    return next(row for row in result.rows if row["scene"] == scene and row["name"] == name)


def check_targets(result: BenchResult) -> list[dict[str, Any]]:
    """Issue 3's targets, each with the measured value and whether it is met."""
    smooth = "smooth sphere"
    targets = [
        ("pixel tier PSNR on the smooth sphere", _row(result, smooth, "pixel")["psnr_db"], ">=", 45.0, "dB"),
        ("vertex tier PSNR on the smooth sphere", _row(result, smooth, "vertex")["psnr_db"], ">=", 35.0, "dB"),
    ]
    cpu_ratios = {}
    for scene in dict.fromkeys(row["scene"] for row in result.rows):
        for tier, baseline, goal in (("vertex", DEFAULT_SHADER, 1.0), ("ndf", UNLIT, 1.2)):
            name = f"{tier} time / {'pyrender default shader' if baseline == DEFAULT_SHADER else 'unlit draw'}, {scene}"
            ours, theirs = _row(result, scene, tier), _row(result, scene, baseline)
            targets.append((name, ours["ms"] / theirs["ms"], "<=", goal, "x"))
            cpu_ratios[name] = ours["cpu_ms"] / theirs["cpu_ms"]
    normalization, ingest = result.cpu
    for name, row, goal in (
        (f"{result.settings.normalize_size}² normalization / numpy.sum", normalization, 5.0),
        ("PLY ingest / trimesh.load", ingest, 2.0),
    ):
        targets.append((name, row["ratio"], "<=", goal, "x"))
        cpu_ratios[name] = row["cpu_ratio"]
    return [
        {
            "target": name,
            "value": float(value),
            "goal": f"{op} {goal:g}{unit}",
            "unit": unit,
            "met": bool(value >= goal if op == ">=" else value <= goal),
            "cpu_ratio": cpu_ratios.get(name),
        }
        for name, value, op, goal, unit in targets
    ]


def to_markdown(result: BenchResult) -> str:
    """The tables and targets as Markdown (what docs/measurements.md shows)."""
    lines = [
        f"Measured on {result.device}{' (--quick)' if result.settings.quick else ''}; "
        f"median of {result.settings.repeats} warm renders (reference: one render); errors against the "
        "float64 reference (PSNR on display values; absolute errors on linear radiance; edge px: pixels "
        "whose coverage differs).",
        "",
        "| scene | tier / baseline | ms | CPU ms | × pyrender default | PSNR dB | mean abs | p99 abs | max abs "
        "| NaN/Inf | edge px |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for row in result.rows:
        default = _row(result, row["scene"], DEFAULT_SHADER)["ms"]
        scene = f"{row['scene']} ({row['vertices']:,} v, {row['size']})"
        if "psnr_db" in row:
            errors = (
                f"{row['psnr_db']:.1f} | {row['mean_abs']:.2e} | {row['p99_abs']:.2e} | {row['max_abs']:.2e} | "
                f"{row['nonfinite']} | {row['edge_pixels']}"
            )
        else:
            errors = "– | – | – | – | – | –"
        cpu = f"{row['cpu_ms']:.1f}" if "cpu_ms" in row else "–"
        lines.append(f"| {scene} | {row['name']} | {row['ms']:.1f} | {cpu} | {row['ms'] / default:.2f} | {errors} |")
    lines += [
        "",
        "| task | ms | CPU ms | baseline | baseline ms | baseline CPU ms | ratio |",
        "|---|---:|---:|---|---:|---:|---:|",
    ]
    lines += [
        f"| {row['task']} | {row['ms']:.1f} | {row['cpu_ms']:.1f} | {row['baseline']} "
        f"| {row['baseline_ms']:.2f} | {row['baseline_cpu_ms']:.2f} | {row['ratio']:.2f} |"
        for row in result.cpu
    ]
    lines += ["", "| target | measured (wall) | CPU-time ratio | goal | met |", "|---|---:|---:|---|---|"]
    lines += [
        f"| {t['target']} | {t['value']:.2f}{t['unit'] if t['unit'] != 'dB' else ' dB'} | "
        f"{'–' if t['cpu_ratio'] is None else format(t['cpu_ratio'], '.2f') + 'x'} | {t['goal']} | "
        f"{'yes' if t['met'] else '**no**'} |"
        for t in result.targets
    ]
    return "\n".join(lines) + "\n"


def write_plot(result: BenchResult, path: str) -> None:
    """Error (PSNR) against time, one point per tier and scene."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7.5, 4.8), dpi=120)
    scenes = list(dict.fromkeys(row["scene"] for row in result.rows))
    markers = dict(zip(scenes, "osD^v"))
    colours = {"ndf": "tab:green", "vertex": "tab:orange", "pixel": "tab:blue", "reference": "tab:gray"}
    for row in result.rows:
        if row["kind"] != "tier" or row["name"] not in colours:
            continue
        psnr = min(row["psnr_db"], 150.0)
        axes.scatter(row["ms"], psnr, marker=markers[row["scene"]], color=colours[row["name"]], s=46)
    for scene in scenes:
        axes.scatter([], [], marker=markers[scene], color="black", label=scene)
    for tier, colour in colours.items():
        axes.scatter([], [], marker="s", color=colour, label=tier)
    axes.set_xscale("log")
    axes.set_xlabel("median time per frame (ms, log)")
    axes.set_ylabel("PSNR vs float64 reference (dB; reference plotted at 150)")
    axes.set_title(f"ndfshade tiers: error against time ({result.device.split(' (')[0]})")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=7, ncol=2, loc="lower right")
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
