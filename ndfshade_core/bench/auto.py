"""`ndfshade bench --auto`: the auto tier against the exhaustive answer over a scene set.

For each scene every GL tier is timed (median of warm renders) and measured against the
float64 reference; for each budget auto's choice (`auto.choose_tier`) stands beside the
cheapest tier that meets it. Printed: the share of cases where auto met the budget and the
median of auto's render time over the cheapest meeting tier's (docs/tiers.md, "The auto tier").
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from statistics import median
from typing import Any

from ..imageio import encode_png16
from ..material import Material, load_material
from ..mesh.build import build_mesh
from ..mesh.data import MeshData
from ..metrics import error_stats
from ..ndf.presets import beckmann, ggx
from ..render import RenderOptions, render
from ..render.auto import choose_tier
from ..render.shaders import GL_TIERS
from ..scene import Light, MeshSpec, Scene
from .scenes import BACKGROUND, CLOTH_CAMERA, FILL_LIGHT, GRAZING_LIGHT, KEY_LIGHT, SPHERE_CAMERA

BUDGETS = (30.0, 40.0, 50.0)
SIZE = 128
REPEATS = 5
BACK_LIGHT = Light(vector=(0.2, 0.3, -1.0), intensity=3.0)  # behind the mesh: rims only
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
RIM_PAIR = (BACK_LIGHT, Light(vector=(-1.0, 0.1, 0.05), color=(0.8, 0.9, 1.0), intensity=2.0))


@dataclass(frozen=True)
class AutoCase:
    """One scene of the set: name, scene, material, the mesh reused by every render."""

    name: str
    scene: Scene
    material: Material
    mesh: MeshData


def auto_cases() -> list[AutoCase]:
    """Sphere (smooth, coarse), torus, cloth × key+fill, grazing, back lights × isotropic, anisotropic
    and (in a checkout, from examples/) the seed's velvet: 36 scenes, 3 budgets each."""
    meshes = {
        "sphere": MeshSpec("sphere", (("subdivisions", 5),)),
        "coarse sphere": MeshSpec("sphere", (("subdivisions", 2),)),
        "torus": MeshSpec("torus", ()),
        "cloth": MeshSpec("cloth", (("resolution", 160),)),
    }
    built = {name: build_mesh(spec) for name, spec in meshes.items()}
    lights = {"key+fill": (KEY_LIGHT, FILL_LIGHT), "grazing": (GRAZING_LIGHT,), "back": RIM_PAIR}
    materials = {
        "beckmann": Material(ndf_image=encode_png16(beckmann(128, 0.2)), kd=(0.1, 0.1, 0.1), f0=(1.0, 0.57, 0.57)),
        "aniso ggx": Material(
            ndf_image=encode_png16(ggx(128, 0.15, 0.4)),
            kd=(0.1, 0.1, 0.1),
            f0=(1.0, 0.57, 0.57),
            tangent_axis=(1.0, 0.0, 0.0),
        ),
    }
    if EXAMPLES.is_dir():
        materials["velvet"] = load_material(EXAMPLES / "velvet" / "material.json")
    cases = []
    for mesh_name, spec in meshes.items():
        camera = CLOTH_CAMERA if mesh_name == "cloth" else SPHERE_CAMERA
        for light_name, rig in lights.items():
            for material_name, material in materials.items():
                scene = Scene(mesh=spec, camera=camera, lights=rig, width=SIZE, height=SIZE, background=BACKGROUND)
                cases.append(AutoCase(f"{mesh_name}, {light_name}, {material_name}", scene, material, built[mesh_name]))
    return cases


def run_auto_bench(cases: list[AutoCase], budgets: tuple[float, ...] = BUDGETS) -> dict[str, Any]:
    """Every case's exhaustive tiers and auto's choice per budget, and the summary ratios."""
    rows: list[dict[str, Any]] = []
    for case in cases:
        reference = render(case.scene, case.material, RenderOptions(tier="reference"), case.mesh)
        tiers = {}
        for tier in GL_TIERS:
            options = RenderOptions(tier=tier)
            image = render(case.scene, case.material, options, case.mesh)
            times = []
            for _ in range(REPEATS):
                start = time.perf_counter()
                render(case.scene, case.material, options, case.mesh)
                times.append((time.perf_counter() - start) * 1e3)
            psnr_db = error_stats(image, reference, case.scene.exposure)["psnr_db"]
            tiers[tier] = {"ms": median(times), "psnr_db": psnr_db}
        for budget in budgets:
            start = time.perf_counter()
            choice = choose_tier(case.scene, case.material, budget, mesh=case.mesh)
            decide_ms = (time.perf_counter() - start) * 1e3
            meeting = [t for t in GL_TIERS if tiers[t]["psnr_db"] >= budget]
            cheapest = min(meeting, key=lambda t: tiers[t]["ms"]) if meeting else None
            rows.append(
                {
                    "scene": case.name,
                    "budget_db": budget,
                    "tiers": tiers,
                    "auto": choice.to_json(),
                    "decide_ms": decide_ms,
                    "optimum": cheapest,
                    "met": bool(tiers[choice.tier]["psnr_db"] >= budget),
                    "time_ratio": tiers[choice.tier]["ms"] / tiers[cheapest]["ms"] if cheapest else None,
                }
            )
    met = [row["met"] for row in rows]
    feasible = [row["met"] for row in rows if row["optimum"] is not None]
    ratios = [row["time_ratio"] for row in rows if row["time_ratio"] is not None]
    return {
        "rows": rows,
        "cases": len(rows),
        "met_share": sum(met) / len(met),
        "feasible_cases": len(feasible),
        "met_share_feasible": sum(feasible) / max(1, len(feasible)),
        "median_time_ratio": median(ratios) if ratios else None,
        "same_as_optimum": sum(row["auto"]["tier"] == row["optimum"] for row in rows) / len(rows),
    }


def auto_markdown(result: dict[str, Any]) -> str:
    """The table of auto's choices beside the exhaustive optimum, then the two ratios."""
    lines = [
        "| scene | budget | ndf dB / ms | vertex dB / ms | pixel dB / ms | optimum | auto | auto predicted | met |",
        "|---|---:|---:|---:|---:|---|---|---:|---|",
    ]
    for row in result["rows"]:
        cells = [f"{row['tiers'][t]['psnr_db']:.1f} / {row['tiers'][t]['ms']:.1f}" for t in GL_TIERS]
        auto = row["auto"]
        predicted = auto["predicted_db"].get(auto["tier"])
        shown = "—" if predicted is None else f"{predicted:.1f}"
        if auto["tier"] in auto["measured_db"]:
            shown += f" (measured {auto['measured_db'][auto['tier']]:.1f})"
        met = "yes" if row["met"] else "**no**"
        lines.append(
            f"| {row['scene']} | {row['budget_db']:g} | "
            + " | ".join(cells)
            + f" | {row['optimum'] or 'none'} | {auto['tier']} | {shown} | {met} |"
        )
    ratio = result["median_time_ratio"]
    lines += [
        "",
        f"auto met the budget in {result['met_share']:.1%} of {result['cases']} cases (target ≥ 95%; "
        f"{result['met_share_feasible']:.1%} of the {result['feasible_cases']} where some tier meets it); "
        f"chose the exhaustive optimum in {result['same_as_optimum']:.1%}; median time ratio to the cheapest "
        f"tier meeting the budget {ratio:.2f}× (target ≤ 1.1×)"
        if ratio is not None
        else "no tier met any budget",
    ]
    return "\n".join(lines) + "\n"
