"""Renderers by tier: `reference` (float64 numpy) here, `ndf`/`vertex`/`pixel` on GL.

Every renderer returns float32 H×W×4: linear RGB radiance and coverage alpha, row 0 at
the top, the scene's background where coverage is 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..material import Material
from ..meshdata import MeshData
from ..scene import Scene
from ..shading import TIERS, Terms


@dataclass(frozen=True)
class RenderOptions:
    """What to render beyond scene and material: tier, term overrides, seed-faithful options.

    shadowing/fresnel None keep the material's switches. clamp_s clamps S to [0, 1];
    vertex_ndf_coords computes the NDF lookup coordinates per vertex (vertex tier only).
    """

    tier: str = "pixel"
    shadowing: bool | None = None
    fresnel: bool | None = None
    clamp_s: bool = False
    vertex_ndf_coords: bool = False

    def __post_init__(self) -> None:
        if self.tier not in TIERS:
            raise InputError(f"unknown tier {self.tier!r} (use one of {', '.join(TIERS)})", "tier")

    def terms(self, material: Material) -> Terms:
        """The model terms this render evaluates."""
        return Terms(shadowing=material.shadowing if self.shadowing is None else self.shadowing,
                     fresnel=material.fresnel if self.fresnel is None else self.fresnel,
                     drop_s=self.tier == "ndf", clamp_s=self.clamp_s)


def render(scene: Scene, material: Material, options: RenderOptions = RenderOptions(),
           mesh: MeshData | None = None) -> np.ndarray:
    """Render a scene in the requested tier; `mesh` overrides `scene.mesh` (uploaded meshes)."""
    mesh = scene.mesh.build() if mesh is None else mesh
    if options.tier == "reference":
        from .reference import render_reference

        return render_reference(scene, material, options, mesh)
    from .gl import render_gl

    return render_gl(scene, material, options, mesh)
