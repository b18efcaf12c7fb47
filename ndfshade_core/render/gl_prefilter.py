"""The `prefiltered` method's M on GL: env_prefilter.frag drawn into each layer of a 3D texture.

`env_prefiltered.prefiltered_map` is M's float64 definition; this pass draws the same sums, one
fragment per texel of each level, from the same lobe table (`map_lobes`) and texel frames
(`texel_tangents`), so a build costs W × W/2 × levels × MAP_SAMPLES texture fetches on the GPU
instead of seconds of numpy (tests/gl/test_prefilter_pass.py holds the two together). The texture
is what env.glsl reads as u_env_prefiltered: RGBA32F, LINEAR, u repeats, v and the level clamp.
"""

from __future__ import annotations

from . import gl_context  # noqa: F401  (selects EGL before OpenGL is first imported)

# isort: split

import numpy as np
from OpenGL import GL

from .display import PASS_CHUNKS
from .gl_environment import ENV_TEXTURE_UNIT, equirect_parameters, rgba, upload_samples
from .gl_program import link_program, uniform_location
from .shaders import PRECISION_BLOCK, VERSION_LINE, read_chunk

PREFILTER_CHUNKS = ("env_map.glsl", "env_prefilter.frag")
LOBE_TEXTURE_UNIT = ENV_TEXTURE_UNIT + 1
TANGENT_TEXTURE_UNIT = ENV_TEXTURE_UNIT + 2


def _sources() -> tuple[str, str]:
    def body(chunks: tuple[str, ...]) -> str:
        return "".join(f"// ---- {name}\n{read_chunk(name)}" for name in chunks)

    return (
        VERSION_LINE + PRECISION_BLOCK + body(PASS_CHUNKS["vertex"]),
        VERSION_LINE + PRECISION_BLOCK + body(PREFILTER_CHUNKS),
    )


def new_map_texture(width: int, levels: int) -> int:
    """An empty W × W/2 × levels RGBA32F 3D texture with M's sampling parameters."""
    texture = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_3D, texture)
    for parameter, value in equirect_parameters(GL.GL_LINEAR, 1) + ((GL.GL_TEXTURE_WRAP_R, GL.GL_CLAMP_TO_EDGE),):
        GL.glTexParameteri(GL.GL_TEXTURE_3D, parameter, value)
    GL.glTexImage3D(GL.GL_TEXTURE_3D, 0, GL.GL_RGBA32F, width, width // 2, levels, 0, GL.GL_RGBA, GL.GL_FLOAT, None)
    GL.glBindTexture(GL.GL_TEXTURE_3D, 0)
    return texture


class PrefilterPass:
    """The linked prefilter program (display_pass.vert + env_map.glsl env_prefilter.frag)."""

    NAMES = ("u_env", "u_prefilter_lobe", "u_prefilter_tangents", "u_prefilter_level", "u_env_texel_solid_angle")

    def __init__(self) -> None:
        self.program = link_program(*_sources())
        self.locations = {name: uniform_location(self.program, name) for name in self.NAMES}
        self.vao = GL.glGenVertexArrays(1)

    def build(self, smooth_map: int, texel_solid_angle: float, lobes: np.ndarray, tangents: np.ndarray) -> int:
        """M as a new 3D texture: `smooth_map` the mipmapped smooth environment texture,
        `texel_solid_angle` its level 0's 4π / (W H), `lobes` and `tangents` from `map_lobes` and
        `texel_tangents`. Needs a current GL context; leaves framebuffer 0 and no program bound."""
        levels, rows, height, width = lobes.shape[0], 2 * lobes.shape[0], *tangents.shape[:2]
        texture = new_map_texture(width, levels)
        lobe_texture = upload_samples(lobes.reshape(rows, lobes.shape[2], 4))
        tangent_texture = upload_samples(rgba(tangents))
        framebuffer = GL.glGenFramebuffers(1)
        try:
            GL.glUseProgram(self.program)
            u = self.locations
            for unit, name, bound in (
                (ENV_TEXTURE_UNIT, "u_env", smooth_map),
                (LOBE_TEXTURE_UNIT, "u_prefilter_lobe", lobe_texture),
                (TANGENT_TEXTURE_UNIT, "u_prefilter_tangents", tangent_texture),
            ):
                GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
                GL.glBindTexture(GL.GL_TEXTURE_2D, bound)
                GL.glUniform1i(u[name], unit)
            GL.glUniform1f(u["u_env_texel_solid_angle"], float(texel_solid_angle))
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, framebuffer)
            GL.glViewport(0, 0, width, height)
            for capability in (GL.GL_DEPTH_TEST, GL.GL_CULL_FACE, GL.GL_BLEND, GL.GL_SCISSOR_TEST):
                GL.glDisable(capability)
            GL.glBindVertexArray(self.vao)
            for level in range(levels):
                GL.glFramebufferTextureLayer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, texture, 0, level)
                status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
                if status != GL.GL_FRAMEBUFFER_COMPLETE:
                    raise RuntimeError(f"prefiltered map layer {width}x{height} is incomplete (status {status:#x})")
                GL.glUniform1i(u["u_prefilter_level"], level)
                GL.glDrawArrays(GL.GL_TRIANGLES, 0, 3)
            GL.glBindVertexArray(0)
        except BaseException:
            GL.glDeleteTextures([texture])
            raise
        finally:
            GL.glUseProgram(0)
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
            GL.glDeleteFramebuffers(1, [framebuffer])
            GL.glDeleteTextures([lobe_texture, tangent_texture])
            GL.glActiveTexture(GL.GL_TEXTURE0)
        return texture
