"""Renderers by tier: `reference` (float64 numpy) here, `ndf`/`vertex`/`pixel` on GL.

Every renderer returns float32 H×W×4: linear RGB radiance and coverage alpha, row 0 at
the top, the scene's background where coverage is 0.
"""

from __future__ import annotations

import numpy as np

from ..environment.lighting import Environment, resolve_environment
from ..material import Material
from ..mesh.build import build_mesh
from ..mesh.data import MeshData
from ..options import RenderOptions
from ..scene import Scene
from .radiance_bound import check_radiance_bound
from .reference import Checkpoint, render_reference

__all__ = ["RenderOptions", "render"]


def render(
    scene: Scene,
    material: Material,
    options: RenderOptions = RenderOptions(),
    mesh: MeshData | None = None,
    environment: Environment | None = None,
    checkpoint: Checkpoint | None = None,
) -> np.ndarray:
    """Render a scene in the requested tier; `mesh` overrides `scene.mesh` (uploaded meshes) and
    `environment` the decoding of `scene.environment` (uploaded environments). A scene whose radiance
    times the material's ks and NDF peak could overflow float32 is refused (`radiance_bound`). The
    reference tier calls `checkpoint` between blocks of pixels (it raises to stop the render)."""
    mesh = build_mesh(scene.mesh) if mesh is None else mesh
    if scene.environment is not None and environment is None:
        environment = resolve_environment(scene.environment)
    check_radiance_bound(scene, material, environment)
    if options.tier == "reference":
        return render_reference(scene, material, options, mesh, environment, checkpoint)
    from .gl import render_gl  # imported at the first GL render: pyrender and OpenGL load only then

    return render_gl(scene, material, options, mesh, environment)
