"""The display pass on GL: any float H×W×(3|4) linear image → 8-bit sRGB through display.glsl.

The server's PNGs (thumbnails, `ndfshade render --out`) are display values of a float render
of any tier, the reference's numpy output included. Running the editor's GLSL function here,
instead of a numpy twin, keeps one definition of every tone map. Uses this thread's EGL
context (`gl_context`); programs are linked once per tone map and kept, like the renderer.
"""

from __future__ import annotations

import threading

from .gl_context import make_current  # sets PYOPENGL_PLATFORM before OpenGL is imported

# isort: split

import numpy as np
from OpenGL import GL

from .display import DEFAULT_TONE_MAP, display_pass_sources
from .gl_pass import draw_fullscreen
from .gl_program import link_program, uniform_location

IMAGE_TEXTURE_UNIT = 10  # above pyrender's material textures and the NDF/diffuse units


def display_pixels(image: np.ndarray, exposure: float = 0.0, tone_map: str = DEFAULT_TONE_MAP) -> np.ndarray:
    """uint8 H×W×3 display values of linear RGB(A) `image` (row 0 at the top, kept)."""
    rgb = np.asarray(image, dtype=np.float32)[..., :3]
    if rgb.ndim != 3 or rgb.shape[0] < 1 or rgb.shape[1] < 1:
        raise ValueError(f"expected an H×W×3 or H×W×4 image, got shape {np.shape(image)}")
    platform = make_current()
    if getattr(_local, "platform", None) is not platform:  # first use, or a forked child's new context
        _local.platform, _local.passes = platform, {}
    passes = _local.passes
    program = passes.get(tone_map)
    if program is None:
        program = passes[tone_map] = _DisplayProgram(tone_map)
    return program.run(rgb, 2.0 ** float(exposure))


_local = threading.local()


class _DisplayProgram:
    """One tone map's linked display pass with an empty vertex array (corners from gl_VertexID)."""

    def __init__(self, tone_map: str) -> None:
        self.program = link_program(*display_pass_sources(tone_map))
        self.image_location = uniform_location(self.program, "u_image")
        self.gain_location = uniform_location(self.program, "u_display_gain")
        self.vao = GL.glGenVertexArrays(1)

    def run(self, rgb: np.ndarray, gain: float) -> np.ndarray:
        height, width = rgb.shape[:2]
        texels = np.ascontiguousarray(rgb)
        texture = GL.glGenTextures(1)
        try:
            GL.glActiveTexture(GL.GL_TEXTURE0 + IMAGE_TEXTURE_UNIT)
            GL.glBindTexture(GL.GL_TEXTURE_2D, texture)
            GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
            GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGB32F, width, height, 0, GL.GL_RGB, GL.GL_FLOAT, texels)
            for parameter in (GL.GL_TEXTURE_MIN_FILTER, GL.GL_TEXTURE_MAG_FILTER):
                GL.glTexParameteri(GL.GL_TEXTURE_2D, parameter, GL.GL_NEAREST)
            GL.glUseProgram(self.program)
            GL.glUniform1i(self.image_location, IMAGE_TEXTURE_UNIT)
            GL.glUniform1f(self.gain_location, gain)
            pixels = draw_fullscreen(self.vao, width, height, GL.GL_RGBA8, "display")
        finally:
            GL.glDeleteTextures([texture])
            GL.glActiveTexture(GL.GL_TEXTURE0)
        return pixels[..., :3].copy()
