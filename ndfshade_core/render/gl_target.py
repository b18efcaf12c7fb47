"""A pyrender renderer that draws into a single-sample RGBA32F target and reads floats back.

pyrender only offers 8-bit RGBA renderbuffers (with 4× MSAA) read as GL_UNSIGNED_BYTE, which
clamps radiance to [0, 1] (pyrender 0.1.45; tests/gl/test_extremes.py reads 1000+ back). This
subclass replaces the main framebuffer's configure/read/delete steps: one sample per pixel (what
the tiers are compared at), float32 colour, unclamped read-back, row 0 at the top.
"""

from __future__ import annotations

from . import gl_context  # noqa: F401  (selects EGL before OpenGL is first imported)

# isort: split

import numpy as np
import pyrender
from OpenGL import GL


class FloatTargetRenderer(pyrender.renderer.Renderer):
    """pyrender's renderer with a float, single-sample main framebuffer."""

    # pyrender's own attributes (set in its __init__), as this subclass uses them
    _main_fb: int | None
    _main_cb: int | None
    _main_db: int | None
    _main_fb_dims: tuple[int, int] | tuple[None, None]

    def _configure_main_framebuffer(self) -> None:
        size = (self.viewport_width, self.viewport_height)
        if self._main_fb is not None and self._main_fb_dims != size:
            self._delete_main_framebuffer()
        if self._main_fb is not None:
            return
        self._main_cb, self._main_db = GL.glGenRenderbuffers(2)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, self._main_cb)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA32F, *size)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, self._main_db)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH_COMPONENT24, *size)
        self._main_fb = GL.glGenFramebuffers(1)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self._main_fb)
        GL.glFramebufferRenderbuffer(GL.GL_DRAW_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, self._main_cb)
        GL.glFramebufferRenderbuffer(GL.GL_DRAW_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, self._main_db)
        status = GL.glCheckFramebufferStatus(GL.GL_DRAW_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            raise RuntimeError(f"float render target {size[0]}x{size[1]} is incomplete (status {status:#x})")
        self._main_fb_ms = self._main_fb  # pyrender draws into `_main_fb_ms`; here it is the one target
        self._main_fb_dims = size

    def _delete_main_framebuffer(self) -> None:
        if self._main_fb is not None:
            GL.glDeleteFramebuffers(1, [self._main_fb])
            GL.glDeleteRenderbuffers(2, [self._main_cb, self._main_db])
        self._main_fb = self._main_cb = self._main_db = None
        self._main_fb_ms = self._main_cb_ms = self._main_db_ms = None
        self._main_fb_dims = (None, None)

    def _read_main_framebuffer(self, scene: pyrender.Scene, flags: int) -> np.ndarray:
        """The colour target as float32 H×W×4, row 0 at the top, values unclamped."""
        width, height = self._main_fb_dims
        if width is None or height is None:
            raise RuntimeError("the float render target was read before it was configured")
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 4)
        pixels = np.empty((height, width, 4), dtype=np.float32)
        GL.glReadPixels(0, 0, width, height, GL.GL_RGBA, GL.GL_FLOAT, pixels)
        return np.ascontiguousarray(pixels[::-1])
