"""A full-screen pass: the bound program's one triangle drawn into a fresh offscreen target and read back.

Shared by the display pass (`gl_display`, RGBA8) and the environment background (`gl_environment`,
RGBA32F). The caller has the program in use with its uniforms and textures bound; the target is
made, drawn, read and deleted here. Needs a current GL context.
"""

from __future__ import annotations

from . import gl_context  # noqa: F401  (selects EGL before OpenGL is first imported)

# isort: split

import numpy as np
from OpenGL import GL

_READ_TYPES = {GL.GL_RGBA8: (GL.GL_UNSIGNED_BYTE, np.uint8), GL.GL_RGBA32F: (GL.GL_FLOAT, np.float32)}


def draw_fullscreen(vao: int, width: int, height: int, storage: int, what: str) -> np.ndarray:
    """RGBA H×W×4 of the pass drawn into a width×height `storage` (GL_RGBA8 or GL_RGBA32F) target,
    rows as GL stores them (bottom first); `what` names the target in an incomplete-framebuffer error."""
    read_type, dtype = _READ_TYPES[storage]
    colour = GL.glGenRenderbuffers(1)
    framebuffer = GL.glGenFramebuffers(1)
    try:
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, colour)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, storage, width, height)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, framebuffer)
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, colour)
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"{what} target {width}x{height} is incomplete (status {status:#x})")
        GL.glViewport(0, 0, width, height)
        for capability in (GL.GL_DEPTH_TEST, GL.GL_CULL_FACE, GL.GL_BLEND, GL.GL_SCISSOR_TEST):
            GL.glDisable(capability)
        GL.glBindVertexArray(vao)
        GL.glDrawArrays(GL.GL_TRIANGLES, 0, 3)
        GL.glBindVertexArray(0)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        pixels = np.empty((height, width, 4), dtype=dtype)
        GL.glReadPixels(0, 0, width, height, GL.GL_RGBA, read_type, pixels)
        return pixels
    finally:
        GL.glUseProgram(0)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        GL.glDeleteFramebuffers(1, [framebuffer])
        GL.glDeleteRenderbuffers(1, [colour])
