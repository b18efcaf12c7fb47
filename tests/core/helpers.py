"""Builders of small materials and scenes for the core tests."""

from __future__ import annotations

import numpy as np

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.scene import Light, MeshSpec, Scene


def material_from_ndf(ndf: np.ndarray, **fields) -> Material:
    """A material whose NDF is `ndf` (any scale; stored as 16-bit PNG)."""
    return Material(ndf_image=encode_png16(ndf), **fields)


def sphere_scene(
    size: int = 64, subdivisions: int = 4, direction=(1.0, 1.0, 1.0), intensity: float = 2.0, **fields
) -> Scene:
    """A sphere lit by one directional light, seen from +z."""
    return Scene(
        mesh=MeshSpec(parameters=(("subdivisions", subdivisions),)),
        lights=(Light(vector=tuple(direction), intensity=intensity),),
        width=size,
        height=size,
        **fields,
    )
