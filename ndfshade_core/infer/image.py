"""`infer --image`: the NDF bitmap that makes the reference tier reproduce a target image of a known scene.

Geometry, lights and every term but p come from the scene and the material; the texels follow from
the bounded least squares of `solve`. The solved texels carry the material's ks units, so the
written material's ks is scaled by what normalization takes out of them (ks · p is what the image
fixes). With `"shadowing": "ndf"` G depends on p itself: the solve is repeated with G from the
previous solution (MASKING_ROUNDS in all, the first with the given material's NDF).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..colour import display_values
from ..errors import InputError
from ..imageio import encode_png16
from ..material import MAX_COEFFICIENT, MAX_NAME_LENGTH, Material
from ..mesh.build import build_mesh
from ..metrics import psnr
from ..ndf.weights import disk_weights
from ..options import RenderOptions
from ..render import render
from ..render.raster import rasterize
from ..render.reference import SurfacePoints, shade_points, surface_points
from ..scene import Scene
from .photo import sphere_points
from .solve import DEFAULT_SMOOTH, Progress, Solution, solve
from .system import LinearSystem, build_system
from .target import Target

MASKING_ROUNDS = 3
SOLVE_SHARE = 0.9  # of the progress the solve takes; the re-render the rest
HIGHLIGHT_FRACTION = 0.01
"""The specular part left after ambient and diffuse must sum to more than this fraction of the lit
pixels' radiance, or the image holds no highlight to solve from."""
REFERENCE = RenderOptions(tier="reference")


@dataclass(frozen=True)
class ImageInference:
    """The recovered material, its raw texels (size×size×3, in the given material's ks units), the
    solve, and how well the re-render matches: PSNR (dB, display values) over the used pixels."""

    material: Material
    raw: np.ndarray
    solution: Solution
    used_pixels: int
    clipped_pixels: int
    disk_fraction: float
    filled_texels: int
    psnr_db: float
    rerender: np.ndarray


def infer_from_image(
    scene: Scene,
    material: Material,
    target: Target,
    mask: np.ndarray | None = None,
    size: int = 128,
    smooth: float = DEFAULT_SMOOTH,
    sphere: tuple[float, float, float] | None = None,
    progress: Progress | None = None,
) -> ImageInference:
    """Solve for the NDF (module docstring); errors name the field at fault. With `sphere` (centre x,
    y and radius in the target's pixels) the target is a photo of a sphere (`photo`) under the scene's
    lights, and the scene's mesh and camera are not used. `progress(fraction, phrase)` hears of each
    step of the solve (building the system, each active-set round, the re-render); it may raise to stop."""

    def report(fraction: float, phrase: str) -> None:
        if progress is not None:
            progress(fraction, phrase)

    if scene.environment is not None:
        raise InputError("infer solves under the scene's lights only; remove the environment", "scene.environment")
    if sphere is None:
        mesh = build_mesh(scene.mesh)
        gbuffer = rasterize(mesh.vertices, mesh.faces, scene.camera, scene.width, scene.height)
        covered, points = gbuffer.coverage, surface_points(scene, material, mesh, gbuffer)
    else:
        covered, points = sphere_points(scene, material, sphere, target.radiance.shape[:2])
    if mask is not None and not np.any(mask & covered):
        raise InputError("selects no pixel of the mesh (white selects; the mesh must be under it)", "mask")
    used = covered & target.usable
    if mask is not None:
        used &= mask
    if not np.any(used):
        raise InputError("no usable pixel on the mesh (alpha 0 or clipped everywhere under the mask)", "image")
    points = _subset(points, used[covered])
    radiance = target.radiance[used]
    current = material
    passes = MASKING_ROUNDS if material.shadowing and material.masking == "ndf" else 1
    for number in range(passes):
        step = f"masking pass {number + 1} of {passes}: " if passes > 1 else ""
        report(SOLVE_SHARE * number / passes, f"{step}building the linear system")
        system = build_system(points, radiance, material, REFERENCE.terms(current), size)
        _check_highlight(system, radiance)

        def solving(fraction: float, phrase: str, number: int = number, step: str = step) -> None:
            report(SOLVE_SHARE * (number + fraction) / passes, step + phrase)

        solution = solve(system, smooth, solving)
        raw = np.zeros((size, size, 3))
        raw[system.unknowns] = solution.texels.T
        current = _material_of(material, raw)
    report(SOLVE_SHARE, "re-rendering the result to measure its PSNR")
    if sphere is None:
        rerender = render(scene, current, REFERENCE, mesh=mesh)
    else:
        rerender = np.zeros(target.radiance.shape[:2] + (4,), dtype=np.float32)
        rerender[used, :3] = shade_points(
            points.n, points.t, points.b, points.v, points.kd, current, REFERENCE, points.lights
        )
        rerender[used, 3] = 1.0
    shown = [display_values(image[used][:, :3], scene.exposure) for image in (rerender, target.radiance)]
    weights = disk_weights(size, size)[system.unknowns]
    return ImageInference(
        material=current,
        raw=raw,
        solution=solution,
        used_pixels=int(np.count_nonzero(used)),
        clipped_pixels=target.clipped,
        disk_fraction=float(weights[solution.constrained].sum() / weights.sum()),
        filled_texels=int(np.count_nonzero(~solution.constrained)),
        psnr_db=psnr(*shown),
        rerender=rerender,
    )


def _subset(points: SurfacePoints, keep: np.ndarray) -> SurfacePoints:
    kd = points.kd[keep] if np.ndim(points.kd) == 2 else points.kd
    lights = [(l[keep], li) for l, li in points.lights]
    return SurfacePoints(points.n[keep], points.t[keep], points.b[keep], points.v[keep], kd, lights)


def _check_highlight(system: LinearSystem, radiance: np.ndarray) -> None:
    """Refuse an image whose lit pixels the ambient and diffuse terms already explain."""
    lit = system.lit_rows
    specular = float(system.rhs[:, lit].sum())
    if not np.any(lit) or specular <= HIGHLIGHT_FRACTION * float(radiance[lit].sum()):
        raise InputError(
            "has no highlight: ambient and diffuse explain the lit pixels (check ks, kd and the lights)", "image"
        )


def _material_of(material: Material, raw: np.ndarray) -> Material:
    """`material` with the solved NDF (16-bit PNG) and ks scaled so that ks · p is what was solved."""
    if not np.any(raw > 0):
        raise InputError("has no highlight the model can explain with a non-negative NDF", "image")
    candidate = replace(material, ndf_image=encode_png16(raw), name=(material.name + " (inferred)")[:MAX_NAME_LENGTH])
    data = candidate.normalized_ndf().data
    ratio = raw.reshape(-1, 3).sum(axis=0) / np.maximum(data.reshape(-1, 3).sum(axis=0), 1e-300)
    ks = tuple(float(min(k * r, MAX_COEFFICIENT)) for k, r in zip(material.ks, ratio))
    return replace(candidate, ks=ks)  # type: ignore[arg-type]
