"""The painted material as a Mitsuba 3 BSDF plugin, `ndfshade`, registered by `register()`.

Parameters: `material`, the path of a material JSON file; `shadowing` and `fresnel` (booleans,
optional) override the material's G and F switches as `ndfshade render --shadowing/--fresnel`
do. The plugin is glue: it turns Mitsuba's arrays into numpy, asks `lobes.PaintedLobes` (the
model's own functions) for values, densities and samples, and hands the results back. The
tangent t is the material's axis projected into the shading frame (`mesh.frame`), or for a
material whose tangent comes from UVs the mesh's interpolated `vertex_tangent` attribute (the
per-vertex UV tangents `scene.write_ply` stores), with the axis where it is unusable, as the
reference does.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from ..material import load_material
from ..mesh.frame import axis_tangents, bitangents, t_or_axis
from ..options import RenderOptions
from .lobes import NORMAL, PaintedLobes
from .variant import select_variant

PLUGIN = "ndfshade"
TANGENT_ATTRIBUTE = "vertex_tangent"  # scene.write_ply's tangent_x/y/z columns, as Mitsuba names them


def register() -> str:
    """Select the Mitsuba variant and register the `ndfshade` BSDF in it; returns the variant."""
    variant = select_variant()
    _register(variant)
    return variant


@functools.cache
def _register(variant: str) -> None:
    import mitsuba as mi

    plugin = _plugin_class(variant)
    mi.register_bsdf(PLUGIN, lambda props: plugin(props))


def _vectors(value: Any, count: int, size: int = 3) -> np.ndarray:
    """A Mitsuba vector (array) as (count, size) float64; a literal (width 1) is broadcast."""
    return np.broadcast_to(np.asarray(value, dtype=np.float64).reshape(size, -1).T, (count, size))


def _floats(value: Any, count: int) -> np.ndarray:
    """A Mitsuba float (array) as (count,) float64; a literal is broadcast."""
    return np.broadcast_to(np.asarray(value, dtype=np.float64).reshape(-1), (count,))


def _plugin_class(variant: str) -> type:
    """The BSDF class, made for the active variant (Mitsuba's base class differs per variant)."""
    import drjit as dr
    import mitsuba as mi

    scalar = variant.startswith("scalar")

    def floats(values: np.ndarray) -> Any:
        return float(values[0]) if scalar else mi.Float(values.astype(np.float32))

    def colours(values: np.ndarray) -> Any:
        return mi.Color3f(*(floats(np.ascontiguousarray(channel)) for channel in values.T))

    class NdfShadeBSDF(mi.BSDF):
        """The model of ndfshade_core/shading.py with the painted NDF (module docstring)."""

        def __init__(self, props: Any) -> None:
            mi.BSDF.__init__(self, props)
            self.material = load_material(props["material"])
            options = RenderOptions(
                tier="reference",
                shadowing=props["shadowing"] if "shadowing" in props else None,
                fresnel=props["fresnel"] if "fresnel" in props else None,
            )
            self.lobes = PaintedLobes(self.material, options.terms(self.material))
            self.axis = np.asarray(self.material.tangent_axis, dtype=np.float64)
            glossy = mi.BSDFFlags.GlossyReflection | mi.BSDFFlags.FrontSide
            matte = mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.FrontSide
            self.m_components = [glossy, matte]
            self.m_flags = glossy | matte

        def _frame(self, si: Any, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
            """The material's t and b in the shading frame, (N, 3) each, and the uvs (N, 2) where used."""
            frame = [_vectors(axis, count) for axis in (si.sh_frame.s, si.sh_frame.t, si.sh_frame.n)]
            bare = ~np.any(frame[2] != 0, axis=-1)  # no shading frame (a bare interaction, as BSDF tests build)
            if np.any(bare):
                frame = [np.where(bare[:, None], np.eye(3)[k], frame[k]) for k in range(3)]
            n = np.broadcast_to(NORMAL, (count, 3))
            axis = np.stack([frame[k] @ self.axis for k in range(3)], axis=-1)
            if self.material.tangent_source == "uv" and si.shape is not None:
                world = _vectors(si.shape.eval_attribute_3(TANGENT_ATTRIBUTE, si), count)
                axis = t_or_axis(n, np.stack([np.sum(frame[k] * world, axis=-1) for k in range(3)], axis=-1), axis)
            t = axis_tangents(n, axis)
            uv = _vectors(si.uv, count, 2) if self.lobes.texture is not None else None
            return t, bitangents(n, t), uv

        def _directions(
            self, si: Any, wo: Any
        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
            """v, l, t, b (N, 3) in the shading frame and the uvs."""
            count = 1 if scalar else max(dr.width(si), dr.width(wo))
            t, b, uv = self._frame(si, count)
            return _vectors(si.wi, count), _vectors(wo, count), t, b, uv

        def eval(self, ctx: Any, si: Any, wo: Any, active: Any = True) -> Any:
            v, l, t, b, uv = self._directions(si, wo)
            return colours(self.lobes.value(v, l, t, b, uv))

        def pdf(self, ctx: Any, si: Any, wo: Any, active: Any = True) -> Any:
            v, l, t, b, _ = self._directions(si, wo)
            return floats(self.lobes.pdf(v, l, t, b))

        def eval_pdf(self, ctx: Any, si: Any, wo: Any, active: Any = True) -> tuple[Any, Any]:
            v, l, t, b, uv = self._directions(si, wo)
            return colours(self.lobes.value(v, l, t, b, uv)), floats(self.lobes.pdf(v, l, t, b))

        def sample(self, ctx: Any, si: Any, sample1: Any, sample2: Any, active: Any = True) -> tuple[Any, Any]:
            count = 1 if scalar else max(dr.width(si), dr.width(sample1), dr.width(sample2))
            t, b, uv = self._frame(si, count)
            v = _vectors(si.wi, count)
            pick = _floats(sample1, count)
            l = self.lobes.sample(v, t, b, pick, _vectors(sample2, count, 2))
            pdf = self.lobes.pdf(v, l, t, b)
            value = self.lobes.value(v, l, t, b, uv)
            weight = np.where((pdf > 0)[:, None], value / np.where(pdf > 0, pdf, 1.0)[:, None], 0.0)
            specular = pick < self.lobes.specular_weight
            sample: Any = mi.BSDFSample3f() if scalar else dr.zeros(mi.BSDFSample3f, count)
            sample.wo = mi.Vector3f(*(floats(np.ascontiguousarray(c)) for c in l.T))
            sample.pdf = floats(pdf)
            sample.eta = 1.0
            kinds = np.where(specular, int(self.m_components[0]), int(self.m_components[1])).astype(np.uint32)
            sample.sampled_type = int(kinds[0]) if scalar else mi.UInt32(kinds)
            component = np.where(specular, 0, 1).astype(np.uint32)
            sample.sampled_component = int(component[0]) if scalar else mi.UInt32(component)
            return sample, colours(weight)

        def traverse(self, callback: Any) -> None:
            """Nothing differentiable: the material is read from its file."""

        def to_string(self) -> str:
            return f"NdfShadeBSDF[material={self.material.name!r}]"

    return NdfShadeBSDF
