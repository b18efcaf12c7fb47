"""`ndfshade bench --env`: the environment's sample count N, and the prefiltered method, traded
against its error.

For the sphere and the cloth under each builtin environment (no lights), with the bench's
isotropic and anisotropic materials: the float64 reference once, then the pixel tier at
N ∈ SAMPLE_COUNTS and with `env_method` prefiltered, each the median of warm renders, with its PSNR
against the reference (`metrics.error_stats`); the prefiltered method's first render also builds
its map and table, so cold minus warm is that build (about 0 where an earlier case built the same
NDF and environment: the build is cached by content). Targets (docs/environment.md, "Environment
lighting"): N = 64 within 35 dB of the reference on every builtin, the default N within 30 dB;
prefiltered ≥ 30 dB on every case and ≥ 35 dB on the isotropic ones.
"""

from __future__ import annotations

import time
from statistics import median
from typing import Any, Callable

from ..environment.lighting import resolve_environment
from ..environment.spec import BUILTIN_NAMES, EnvironmentSpec
from ..mesh.build import build_mesh
from ..metrics import error_stats
from ..options import DEFAULT_ENV_SAMPLES, RenderOptions
from ..render import render
from ..scene import Light, MeshSpec, Scene
from .scenes import CLOTH_CAMERA, SPHERE_CAMERA, anisotropic_material, isotropic_material

SAMPLE_COUNTS = (1, 4, 16, 64, 256)
PREFILTERED = "prefiltered"  # a row's `samples` for the prefiltered method
DARK = (Light(intensity=0.0),)


def env_cases(quick: bool) -> list[tuple[str, Scene, Any]]:
    """(name, scene, material): sphere and cloth × builtins × isotropic, anisotropic (64² quick, else 128²)."""
    size = 64 if quick else 128
    meshes = {
        "sphere": (MeshSpec("sphere", (("subdivisions", 5),)), SPHERE_CAMERA),
        "cloth": (MeshSpec("cloth", (("resolution", 160),)), CLOTH_CAMERA),
    }
    materials = {"isotropic": isotropic_material(), "anisotropic": anisotropic_material()}
    cases = []
    for mesh_name, (spec, camera) in meshes.items():
        for builtin in BUILTIN_NAMES:
            for material_name, material in materials.items():
                scene = Scene(
                    mesh=spec,
                    camera=camera,
                    lights=DARK,
                    width=size,
                    height=size,
                    environment=EnvironmentSpec(builtin=builtin, background="environment"),
                )
                cases.append((f"{mesh_name}, {builtin}, {material_name}", scene, material))
    return cases


def _timed(
    scene: Scene, material: Any, options: RenderOptions, mesh: Any, environment: Any, repeats: int
) -> tuple[Any, float, float]:
    """(image, first render's ms, median ms of `repeats` warm renders)."""
    began = time.perf_counter()
    image = render(scene, material, options, mesh, environment)  # upload, compile (and the prefiltered build)
    cold_ms = (time.perf_counter() - began) * 1000.0
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        image = render(scene, material, options, mesh, environment)
        times.append((time.perf_counter() - began) * 1000.0)
    return image, cold_ms, median(times)


def run_env_bench(
    quick: bool = False,
    progress: Callable[[str], None] | None = None,
    cases: list[tuple[str, Scene, Any]] | None = None,
) -> dict[str, Any]:
    """Every case's reference time and, per N and for prefiltered, the median time and PSNR; and the
    targets. `cases` replaces `env_cases(quick)` (a test's one small case)."""
    repeats = 3 if quick else 5
    rows: list[dict[str, Any]] = []
    for name, scene, material in cases if cases is not None else env_cases(quick):
        if progress:
            progress(name)
        if scene.environment is None:
            raise ValueError(f"environment bench case {name!r} has no environment")
        mesh, environment = build_mesh(scene.mesh), resolve_environment(scene.environment)
        began = time.perf_counter()
        reference = render(scene, material, RenderOptions(tier="reference"), mesh, environment)
        reference_ms = (time.perf_counter() - began) * 1000.0
        for count in (*SAMPLE_COUNTS, PREFILTERED):
            options = (
                RenderOptions(tier="pixel", env_method=count)
                if isinstance(count, str)
                else RenderOptions(tier="pixel", env_samples=count)
            )
            image, cold_ms, ms = _timed(scene, material, options, mesh, environment, repeats)
            row = {
                "case": name,
                "samples": count,
                "ms": ms,
                "reference_ms": reference_ms,
                "psnr_db": error_stats(image, reference)["psnr_db"],
            }
            if count == PREFILTERED:
                row["build_ms"] = max(cold_ms - ms, 0.0)
            rows.append(row)
    return {"format": "ndfshade.bench-env/2", "quick": quick, "rows": rows, "targets": env_targets(rows)}


def env_targets(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The targets over the bench's rows: N = 64 and the default N on every case; prefiltered on
    every case and on the isotropic ones (a case named "…, isotropic")."""
    targets = []
    for count, floor in ((64, 35.0), (DEFAULT_ENV_SAMPLES, 30.0)):
        worst = min(row["psnr_db"] for row in rows if row["samples"] == count)
        targets.append(
            {
                "target": f"N = {count} ≥ {floor:g} dB on every case",
                "worst_db": float(worst),
                "met": bool(worst >= floor),
            }
        )
    for label, floor in (("every", 30.0), ("isotropic", 35.0)):
        chosen = [
            row["psnr_db"]
            for row in rows
            if row["samples"] == PREFILTERED and (label == "every" or row["case"].endswith(", isotropic"))
        ]
        if chosen:
            worst = min(chosen)
            targets.append(
                {
                    "target": f"prefiltered ≥ {floor:g} dB on {label} case",
                    "worst_db": float(worst),
                    "met": bool(worst >= floor),
                }
            )
    return targets


def env_markdown(result: dict[str, Any]) -> str:
    """One row per case: PSNR / ms at each N and prefiltered (its build, its time against N = 64's); the targets."""
    columns = (*SAMPLE_COUNTS, PREFILTERED)
    head = (
        "| case | reference ms | "
        + " | ".join(f"N = {n}" for n in SAMPLE_COUNTS)
        + " | prefiltered | prefiltered build | prefiltered / N = 64 time |\n"
    )
    lines = [head, "|---|---:|" + "---:|" * (len(columns) + 2) + "\n"]
    for case in dict.fromkeys(row["case"] for row in result["rows"]):
        rows = {row["samples"]: row for row in result["rows"] if row["case"] == case}
        cells = " | ".join(f"{rows[n]['psnr_db']:.1f} dB / {rows[n]['ms']:.0f} ms" for n in columns)
        pre = rows[PREFILTERED]
        lines.append(
            f"| {case} | {rows[SAMPLE_COUNTS[0]]['reference_ms']:.0f} | {cells} | {pre['build_ms']:.0f} ms | "
            f"{pre['ms'] / rows[64]['ms']:.2f}× |\n"
        )
    lines.append("\n")
    lines += [
        f"- {t['target']}: worst {t['worst_db']:.1f} dB, {'met' if t['met'] else 'NOT met'}\n"
        for t in result["targets"]
    ]
    return "".join(lines)


def write_env_plot(result: dict[str, Any], path: str) -> None:
    """PSNR against time, one line per case through N = 1 … 256."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7.5, 4.8), dpi=120)
    for k, case in enumerate(dict.fromkeys(row["case"] for row in result["rows"])):
        rows = [row for row in result["rows"] if row["case"] == case and row["samples"] != PREFILTERED]
        colour = plt.cm.tab20(k % 20)
        axes.plot(
            [row["ms"] for row in rows], [row["psnr_db"] for row in rows], marker="os"[k % 2], color=colour, label=case
        )
        for row in result["rows"]:
            if row["case"] == case and row["samples"] == PREFILTERED:  # the prefiltered method: a star beside its line
                axes.plot([row["ms"]], [row["psnr_db"]], marker="*", markersize=11, color=colour, linestyle="none")
    axes.set_xscale("log")
    axes.set_xlabel("median time per frame (ms, log), pixel tier, N = 1 … 256; ★ prefiltered")
    axes.set_ylabel("PSNR vs float64 reference (dB)")
    axes.set_title("environment lighting: error against time")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=6, ncol=2, loc="lower right")
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
