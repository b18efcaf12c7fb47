"""pyrender's shader-program cache, hooked so its lit pass runs the shared NDF GLSL.

pyrender has no public custom-shader API; the hook that works (pyrender 0.1.45) replaces
`renderer._program_cache` with a cache that answers the lit pass (`mesh.vert`/`mesh.frag`)
with our program while a variant is selected and defers every other pass to pyrender.
Our program takes its attribute locations from pyrender's `*_LOC` defines (they shift with
the mesh's attributes), ignores pyrender's own uniforms, and on bind sets the render's
uniforms and textures, each checked to exist.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from . import gl_context  # noqa: F401  (selects EGL before OpenGL is first imported)

# isort: split

import numpy as np
from numpy.typing import ArrayLike
from OpenGL import GL
from pyrender.shader_program import ShaderProgramCache

from .gl_environment import (
    ENV_DIRECTIONAL_TEXTURE_UNIT,
    ENV_IRRADIANCE_TEXTURE_UNIT,
    ENV_PREFILTERED_TEXTURE_UNIT,
    ENV_SAMPLES_TEXTURE_UNIT,
    ENV_SPARSE_TEXTURE_UNIT,
    EnvironmentTextures,
    bind_environment_map,
)
from .gl_program import link_program, uniform_location
from .shaders import ShaderVariant, assemble

NDF_TEXTURE_UNIT = 8  # above pyrender's material textures (units 0, 1, …)
DIFFUSE_TEXTURE_UNIT = 9
MASKING_TEXTURE_UNIT = 15  # above the display (10) and environment (11–14) units
PYRENDER_LOCATIONS = {"normal": "NORMAL_LOC", "tangent": "TANGENT_LOC", "uv": "TEXCOORD_0_LOC"}


@dataclass
class FrameUniforms:
    """Everything one render binds: camera, lights, material, textures (float64 in, f32 out)."""

    view_projection: np.ndarray  # 4×4
    eye: np.ndarray  # (3,)
    light_vectors: np.ndarray  # (N, 4): (direction, 0) or (position, 1), the variant's lights
    light_radiance: np.ndarray  # (N, 3)
    ka: np.ndarray
    kd: np.ndarray
    ks: np.ndarray
    f0: np.ndarray
    tangent_axis: np.ndarray  # unit (3,)
    ndf_texture: int | None  # None when the variant has no specular term
    ndf_peak: float
    diffuse_texture: int | None = None
    masking: tuple[float, ...] | None = None  # G1 table of "shadowing": "ndf" (shading.MASKING_ANGLES_DEG)
    masking_texture: int | None = None  # with MASKING_BY_AZIMUTH: that table by azimuth (R32F)
    environment: EnvironmentTextures | None = None  # with ENV: the map, its mips and irradiance
    env_rotation_deg: float = 0.0
    env_intensity: float = 0.0
    env_samples: int | None = None  # with ENV_SAMPLES: the N×1 NDF sample texture
    env_prefiltered: tuple[int, int] | None = None  # with ENV_PREFILTERED: (M, D) textures


class NDFProgram:
    """One linked variant, speaking pyrender's program protocol (bind/unbind/set_uniform)."""

    def __init__(self, variant: ShaderVariant, locations: dict[str, int], cache: "NDFProgramCache") -> None:
        self.variant = variant
        self.locations = locations
        self._cache = cache
        self._program_id: int | None = None
        self._uniforms: dict[str, int] = {}

    def _in_context(self) -> bool:
        return self._program_id is not None

    def _add_to_context(self) -> None:
        self._program_id = link_program(
            assemble(self.variant, "vertex", self.locations), assemble(self.variant, "fragment")
        )
        variant = self.variant
        names = ["u_view_projection"] + ["u_light_vector", "u_light_radiance"] * (variant.diffuse or variant.specular)
        names += ["u_ka"] * variant.ambient + ["u_kd"] * variant.diffuse
        names += ["u_eye", "u_ks", "u_ndf", "u_ndf_peak"] * variant.specular
        names += ["u_f0"] * self.variant.fresnel + ["u_tangent_axis"] * self.variant.anisotropic
        names += ["u_diffuse_texture"] * self.variant.diffuse_texture
        names += ["u_g1"] * (variant.ndf_masking and not variant.masking_by_azimuth)
        names += ["u_g1_table"] * variant.masking_by_azimuth
        names += ["u_env_rotation", "u_env_intensity", "u_env_sparse", "u_env_sparse_count"] * variant.environment
        names += ["u_env_irradiance"] * (variant.environment and variant.diffuse)
        names += ["u_env", "u_env_samples", "u_env_texel_solid_angle", "u_env_max_lod"] * (variant.env_samples > 0)
        names += ["u_env_prefiltered", "u_env_directional"] * variant.env_prefiltered
        self._uniforms = {name: uniform_location(self._program_id, name) for name in names}

    def _bind(self) -> None:
        GL.glUseProgram(self._program_id)
        if self._cache.frame is None:
            raise RuntimeError("the program was bound before the frame's uniforms were set")
        self._set_uniforms(self._cache.frame)

    def _unbind(self) -> None:
        GL.glUseProgram(0)

    def set_uniform(self, name: str, value: object, unsigned: bool = False) -> None:
        """pyrender's own uniforms (M, V, P, its lights and material) are not ours: ignored."""

    def delete(self) -> None:
        if self._program_id is not None:
            GL.glDeleteProgram(self._program_id)
            self._program_id = None

    def _set_uniforms(self, frame: FrameUniforms) -> None:
        u = self._uniforms
        GL.glUniformMatrix4fv(u["u_view_projection"], 1, GL.GL_TRUE, _f32(frame.view_projection))
        if "u_eye" in u:
            GL.glUniform3fv(u["u_eye"], 1, _f32(frame.eye))
        count = self.variant.num_lights
        if "u_light_vector" in u:
            GL.glUniform4fv(u["u_light_vector"], count, _f32(frame.light_vectors))
            GL.glUniform3fv(u["u_light_radiance"], count, _f32(frame.light_radiance))
        for name, value in (("u_ka", frame.ka), ("u_kd", frame.kd), ("u_ks", frame.ks)):
            if name in u:
                GL.glUniform3fv(u[name], 1, _f32(value))
        if self.variant.fresnel:
            GL.glUniform3fv(u["u_f0"], 1, _f32(frame.f0))
        if self.variant.anisotropic:
            GL.glUniform3fv(u["u_tangent_axis"], 1, _f32(frame.tangent_axis))
        if self.variant.specular:
            GL.glUniform1f(u["u_ndf_peak"], float(frame.ndf_peak))
            _bind_texture(u["u_ndf"], NDF_TEXTURE_UNIT, frame.ndf_texture)
        if self.variant.diffuse_texture:
            _bind_texture(u["u_diffuse_texture"], DIFFUSE_TEXTURE_UNIT, frame.diffuse_texture)
        if self.variant.masking_by_azimuth:
            _bind_texture(u["u_g1_table"], MASKING_TEXTURE_UNIT, frame.masking_texture)
        elif self.variant.ndf_masking:
            if frame.masking is None:
                raise RuntimeError("the program reads a G1 table that was not given")
            GL.glUniform1fv(u["u_g1"], len(frame.masking), _f32(frame.masking))
        if self.variant.environment:
            environment = frame.environment
            if environment is None:
                raise RuntimeError("the program reads an environment that was not uploaded")
            bind_environment_map(u, environment.map, frame.env_rotation_deg, frame.env_intensity)
            _bind_texture(u["u_env_sparse"], ENV_SPARSE_TEXTURE_UNIT, environment.sparse)
            GL.glUniform1i(u["u_env_sparse_count"], environment.sparse_count)
            if "u_env_irradiance" in u:
                _bind_texture(u["u_env_irradiance"], ENV_IRRADIANCE_TEXTURE_UNIT, environment.irradiance)
        if self.variant.env_samples:
            if frame.environment is None:
                raise RuntimeError("the program samples an environment that was not uploaded")
            _bind_texture(u["u_env_samples"], ENV_SAMPLES_TEXTURE_UNIT, frame.env_samples)
            GL.glUniform1f(u["u_env_texel_solid_angle"], frame.environment.texel_solid_angle)
            GL.glUniform1f(u["u_env_max_lod"], float(frame.environment.max_lod))
        if self.variant.env_prefiltered:
            if frame.env_prefiltered is None:
                raise RuntimeError("the program reads a prefiltered environment that was not built")
            _bind_texture(
                u["u_env_prefiltered"], ENV_PREFILTERED_TEXTURE_UNIT, frame.env_prefiltered[0], GL.GL_TEXTURE_3D
            )
            _bind_texture(u["u_env_directional"], ENV_DIRECTIONAL_TEXTURE_UNIT, frame.env_prefiltered[1])
        GL.glActiveTexture(GL.GL_TEXTURE0)


def _f32(values: ArrayLike) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=np.float32)


def _bind_texture(location: int, unit: int, texture: int | None, target: int = GL.GL_TEXTURE_2D) -> None:
    if texture is None:
        raise RuntimeError("the program reads a texture that was not uploaded")
    GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
    GL.glBindTexture(target, texture)
    GL.glUniform1i(location, unit)


class NDFProgramCache(ShaderProgramCache):
    """pyrender's cache; while `variant` is set, the lit pass gets that variant's program."""

    def __init__(self) -> None:
        super().__init__()
        self.variant: ShaderVariant | None = None
        self.frame: FrameUniforms | None = None
        self._ndf_programs: dict[tuple, NDFProgram] = {}

    def get_program(
        self,
        vertex_shader: str,
        fragment_shader: str,
        geometry_shader: str | None = None,
        defines: dict[str, str] | None = None,
    ) -> Any:
        if self.variant is None or vertex_shader != "mesh.vert":
            return super().get_program(vertex_shader, fragment_shader, geometry_shader, defines)
        defines = defines or {}
        locations = {"position": 0}
        locations.update({name: int(defines[key]) for name, key in PYRENDER_LOCATIONS.items() if key in defines})
        key = (self.variant, tuple(sorted(locations.items())))
        if key not in self._ndf_programs:
            self._ndf_programs[key] = NDFProgram(self.variant, locations, self)
        return self._ndf_programs[key]

    def clear(self) -> None:
        for program in self._ndf_programs.values():
            program.delete()
        self._ndf_programs = {}
        super().clear()
