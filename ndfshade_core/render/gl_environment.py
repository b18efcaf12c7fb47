"""The environment on GL: its textures (map with mips, irradiance, NDF samples) and the background pass.

Textures follow static/shaders/docs/environment.md ("Environment"): the smooth map (and the whole map,
for the background) as RGBA32F with the CPU-made mip chain of `environment.prefilter`
(desktop GL filters float32; u repeats, v clamps), LINEAR_MIPMAP_LINEAR, read with textureLod;
the irradiance map RGBA32F, LINEAR; the sparse texels and the NDF samples small RGBA32F tables
read with texelFetch. The background pass draws the map along
each pixel's view ray (env_background.frag) into a float target of the image's size.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import gl_context  # noqa: F401  (selects EGL before OpenGL is first imported)

# isort: split

import numpy as np
from OpenGL import GL

from ..environment.lighting import SPARSE_MAX
from ..environment.prefilter import irradiance_map, mip_chain, split_environment
from .display import PASS_CHUNKS
from .gl_pass import draw_fullscreen
from .gl_program import link_program, uniform_location
from .shaders import PRECISION_BLOCK, VERSION_LINE, read_chunk

ENV_TEXTURE_UNIT = 11  # above the NDF (8), diffuse (9) and display (10) units
ENV_IRRADIANCE_TEXTURE_UNIT = 12
ENV_SAMPLES_TEXTURE_UNIT = 13
ENV_SPARSE_TEXTURE_UNIT = 14
ENV_PREFILTERED_TEXTURE_UNIT = 13  # ENV_PREFILTERED replaces ENV_SAMPLES, so it takes that unit
ENV_DIRECTIONAL_TEXTURE_UNIT = 11  # and the map's: its program reads no u_env
BACKGROUND_CHUNKS = ("env_map.glsl", "env_background.frag")


@dataclass(frozen=True)
class EnvironmentTextures:
    """An uploaded environment (`prefilter.split_environment`): the smooth map (with mips) that
    lights the mesh (and `prefiltered`'s M is built from), its irradiance, the sparse texels
    (SPARSE_MAX × 2: directions, E Ω) and their count, the whole map (with mips) for the
    background, level-0 size and last level."""

    map: int
    irradiance: int
    sparse: int
    sparse_count: int
    background: int
    width: int
    height: int
    max_lod: int

    @property
    def texel_solid_angle(self) -> float:
        """4π / (W H): the mean solid angle of a level-0 texel."""
        return 4.0 * np.pi / (self.width * self.height)

    def delete(self) -> None:
        GL.glDeleteTextures(sorted({self.map, self.irradiance, self.sparse, self.background}))


def rgba(rgb: np.ndarray) -> np.ndarray:
    """Float32 RGBA texels (alpha 1) of an RGB array."""
    texels = np.ones(rgb.shape[:2] + (4,), dtype=np.float32)
    texels[..., :3] = rgb
    return texels


def _new_texture(parameters: tuple[tuple[int, int], ...]) -> int:
    texture = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, texture)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
    for parameter, value in parameters:
        GL.glTexParameteri(GL.GL_TEXTURE_2D, parameter, value)
    return texture


def equirect_parameters(filter_min: int, levels: int) -> tuple[tuple[int, int], ...]:
    """An equirectangular texture's parameters: u repeats, v clamps, `levels` mip levels."""
    return (
        (GL.GL_TEXTURE_MIN_FILTER, filter_min),
        (GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR),
        (GL.GL_TEXTURE_WRAP_S, GL.GL_REPEAT),
        (GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE),
        (GL.GL_TEXTURE_BASE_LEVEL, 0),
        (GL.GL_TEXTURE_MAX_LEVEL, levels - 1),
    )


def _upload_mipmapped(radiance: np.ndarray) -> tuple[int, int]:
    """An equirectangular RGBA32F texture with the `prefilter.mip_chain` levels, and its level count."""
    levels = mip_chain(radiance)
    texture = _new_texture(equirect_parameters(GL.GL_LINEAR_MIPMAP_LINEAR, len(levels)))
    for k, level in enumerate(levels):
        height, width = level.shape[:2]
        GL.glTexImage2D(GL.GL_TEXTURE_2D, k, GL.GL_RGBA32F, width, height, 0, GL.GL_RGBA, GL.GL_FLOAT, rgba(level))
    return texture, len(levels)


def upload_environment(radiance: np.ndarray) -> EnvironmentTextures:
    """Upload an H×W×3 radiance map (intensity not applied): split, mips, irradiance, background."""
    smooth, directions, power = split_environment(radiance)
    texture, levels = _upload_mipmapped(smooth)
    background = _upload_mipmapped(radiance)[0] if len(directions) else texture
    irradiance = irradiance_map(smooth)
    irradiance_texture = _new_texture(equirect_parameters(GL.GL_LINEAR, 1))
    height, width = irradiance.shape[:2]
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA32F, width, height, 0, GL.GL_RGBA, GL.GL_FLOAT, rgba(irradiance))
    sparse = np.zeros((2, SPARSE_MAX, 4), dtype=np.float32)
    sparse[0, : len(directions), :3] = directions
    sparse[1, : len(power), :3] = power
    sparse_texture = upload_samples(sparse)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    height, width = radiance.shape[:2]
    return EnvironmentTextures(
        texture, irradiance_texture, sparse_texture, len(directions), background, width, height, levels - 1
    )


def upload_directional(table: np.ndarray) -> int:
    """D of `render.env_prefiltered` (view angles × azimuths × 4 × 3) as a LINEAR RGBA32F table of three
    blocks, (A, the centroid's t), (B, its b) and (level, tap, 0, 0), each block's first column repeated
    after its last (so one bilinear fetch per block wraps the azimuth; env.glsl envDirectionalCoords; the
    centroid's n ≥ 0 is rebuilt from t and b). M is drawn on GL (`gl_prefilter`)."""
    wrapped = np.concatenate([table, table[:, :1]], axis=1)
    blocks = [np.concatenate([wrapped[:, :, k], wrapped[:, :, 2, k : k + 1]], axis=-1) for k in (0, 1)]
    blocks.append(np.concatenate([wrapped[:, :, 3], np.zeros(wrapped.shape[:2] + (1,))], axis=-1))
    return upload_samples(np.concatenate(blocks, axis=1), GL.GL_LINEAR)


def upload_samples(samples: np.ndarray, filtering: int = GL.GL_NEAREST) -> int:
    """A small float table as a clamped RGBA32F texture, nearest-filtered unless `filtering`: N×4 (one row) or R×N×4."""
    texels = np.ascontiguousarray(samples, dtype=np.float32).reshape(-1, np.shape(samples)[-2], 4)
    texture = _new_texture(
        (
            (GL.GL_TEXTURE_MIN_FILTER, filtering),
            (GL.GL_TEXTURE_MAG_FILTER, filtering),
            (GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE),
            (GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE),
            (GL.GL_TEXTURE_BASE_LEVEL, 0),
            (GL.GL_TEXTURE_MAX_LEVEL, 0),
        )
    )
    GL.glTexImage2D(
        GL.GL_TEXTURE_2D, 0, GL.GL_RGBA32F, texels.shape[1], texels.shape[0], 0, GL.GL_RGBA, GL.GL_FLOAT, texels
    )
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return texture


def bind_environment_map(
    program_locations: dict[str, int], texture: int, rotation_deg: float, intensity: float
) -> None:
    """Set env_map.glsl's uniforms of the bound program: u_env where it reads the map (the
    diffuse term alone reads only rotation and intensity), u_env_rotation, u_env_intensity."""
    angle = np.radians(rotation_deg)
    if "u_env" in program_locations:
        GL.glActiveTexture(GL.GL_TEXTURE0 + ENV_TEXTURE_UNIT)
        GL.glBindTexture(GL.GL_TEXTURE_2D, texture)
        GL.glUniform1i(program_locations["u_env"], ENV_TEXTURE_UNIT)
    GL.glUniform2f(program_locations["u_env_rotation"], float(np.cos(angle)), float(np.sin(angle)))
    GL.glUniform1f(program_locations["u_env_intensity"], float(intensity))


class BackgroundPass:
    """The linked background program (display_pass.vert + env_map.glsl env_background.frag)."""

    NAMES = (
        "u_env",
        "u_env_rotation",
        "u_env_intensity",
        "u_inverse_view_projection",
        "u_viewport",
        "u_eye",
        "u_env_background_lod",
    )

    def __init__(self) -> None:
        body = "".join(f"// ---- {name}\n{read_chunk(name)}" for name in BACKGROUND_CHUNKS)
        vertex = (
            VERSION_LINE
            + PRECISION_BLOCK
            + "".join(f"// ---- {name}\n{read_chunk(name)}" for name in PASS_CHUNKS["vertex"])
        )
        self.program = link_program(vertex, VERSION_LINE + PRECISION_BLOCK + body)
        self.locations = {name: uniform_location(self.program, name) for name in self.NAMES}
        self.vao = GL.glGenVertexArrays(1)

    def run(
        self,
        width: int,
        height: int,
        view_projection: np.ndarray,
        eye: np.ndarray,
        textures: EnvironmentTextures,
        rotation_deg: float,
        intensity: float,
        lod: float,
    ) -> np.ndarray:
        """Float32 H×W×3 radiance seen behind the mesh, row 0 at the top."""
        try:
            GL.glUseProgram(self.program)
            u = self.locations
            bind_environment_map(u, textures.background, rotation_deg, intensity)
            GL.glUniformMatrix4fv(
                u["u_inverse_view_projection"],
                1,
                GL.GL_TRUE,
                np.ascontiguousarray(np.linalg.inv(view_projection), dtype=np.float32),
            )
            GL.glUniform2f(u["u_viewport"], float(width), float(height))
            GL.glUniform3fv(u["u_eye"], 1, np.ascontiguousarray(eye, dtype=np.float32))
            GL.glUniform1f(u["u_env_background_lod"], float(lod))
            pixels = draw_fullscreen(self.vao, width, height, GL.GL_RGBA32F, "background")
        finally:
            GL.glActiveTexture(GL.GL_TEXTURE0)
        return np.ascontiguousarray(pixels[::-1, :, :3])
