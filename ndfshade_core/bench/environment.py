"""`ndfshade bench --env`: the environment's sample count N traded against its error.

For the sphere and the cloth under each builtin environment (no lights), with the bench's
isotropic and anisotropic materials: the float64 reference once, then the pixel tier at
N ∈ SAMPLE_COUNTS, each the median of warm renders, with its PSNR against the reference
(`metrics.error_stats`). Targets (docs/environment.md, "Environment lighting"): N = 64 within 35 dB of
the reference on every builtin, the default N within 30 dB.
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
DARK = (Light(intensity=0.0),)


def env_cases(quick: bool) -> list[tuple[str, Scene, Any]]:
    """(name, scene, material): sphere and cloth × builtins × isotropic, anisotropic (64² quick, else 128²)."""
    size = 64 if quick else 128
    meshes = {"sphere": (MeshSpec("sphere", (("subdivisions", 5),)), SPHERE_CAMERA),
              "cloth": (MeshSpec("cloth", (("resolution", 160),)), CLOTH_CAMERA)}
    materials = {"isotropic": isotropic_material(), "anisotropic": anisotropic_material()}
    cases = []
    for mesh_name, (spec, camera) in meshes.items():
        for builtin in BUILTIN_NAMES:
            for material_name, material in materials.items():
                scene = Scene(mesh=spec, camera=camera, lights=DARK, width=size, height=size,
                              environment=EnvironmentSpec(builtin=builtin, background="environment"))
                cases.append((f"{mesh_name}, {builtin}, {material_name}", scene, material))
    return cases


def run_env_bench(quick: bool = False, progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Every case's reference time and, per N, the median time and PSNR; and the targets."""
    repeats = 3 if quick else 5
    rows: list[dict[str, Any]] = []
    for name, scene, material in env_cases(quick):
        if progress:
            progress(name)
        if scene.environment is None:
            raise ValueError(f"environment bench case {name!r} has no environment")
        mesh, environment = build_mesh(scene.mesh), resolve_environment(scene.environment)
        began = time.perf_counter()
        reference = render(scene, material, RenderOptions(tier="reference"), mesh, environment)
        reference_ms = (time.perf_counter() - began) * 1000.0
        for count in SAMPLE_COUNTS:
            options = RenderOptions(tier="pixel", env_samples=count)
            image = render(scene, material, options, mesh, environment)  # warm: upload and compile
            times = []
            for _ in range(repeats):
                began = time.perf_counter()
                image = render(scene, material, options, mesh, environment)
                times.append((time.perf_counter() - began) * 1000.0)
            rows.append({"case": name, "samples": count, "ms": median(times), "reference_ms": reference_ms,
                         "psnr_db": error_stats(image, reference)["psnr_db"]})
    targets = []
    for count, floor in ((64, 35.0), (DEFAULT_ENV_SAMPLES, 30.0)):
        worst = min(row["psnr_db"] for row in rows if row["samples"] == count)
        targets.append({"target": f"N = {count} ≥ {floor:g} dB on every case", "worst_db": float(worst),
                        "met": bool(worst >= floor)})
    return {"format": "ndfshade.bench-env/1", "quick": quick, "rows": rows, "targets": targets}


def env_markdown(result: dict[str, Any]) -> str:
    """One row per case: PSNR / ms at each N, then the targets."""
    head = "| case | reference ms | " + " | ".join(f"N = {n}" for n in SAMPLE_COUNTS) + " |\n"
    lines = [head, "|---|---:|" + "---:|" * len(SAMPLE_COUNTS) + "\n"]
    for case in dict.fromkeys(row["case"] for row in result["rows"]):
        rows = {row["samples"]: row for row in result["rows"] if row["case"] == case}
        cells = " | ".join(f"{rows[n]['psnr_db']:.1f} dB / {rows[n]['ms']:.0f} ms" for n in SAMPLE_COUNTS)
        lines.append(f"| {case} | {rows[SAMPLE_COUNTS[0]]['reference_ms']:.0f} | {cells} |\n")
    lines.append("\n")
    lines += [f"- {t['target']}: worst {t['worst_db']:.1f} dB, {'met' if t['met'] else 'NOT met'}\n"
              for t in result["targets"]]
    return "".join(lines)


def write_env_plot(result: dict[str, Any], path: str) -> None:
    """PSNR against time, one line per case through N = 1 … 256."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(7.5, 4.8), dpi=120)
    for k, case in enumerate(dict.fromkeys(row["case"] for row in result["rows"])):
        rows = [row for row in result["rows"] if row["case"] == case]
        axes.plot([row["ms"] for row in rows], [row["psnr_db"] for row in rows], marker="os"[k % 2],
                  color=plt.cm.tab20(k % 20), label=case)
    axes.set_xscale("log")
    axes.set_xlabel("median time per frame (ms, log), pixel tier, N = 1 … 256")
    axes.set_ylabel("PSNR vs float64 reference (dB)")
    axes.set_title("environment lighting: error against time")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=6, ncol=2, loc="lower right")
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
