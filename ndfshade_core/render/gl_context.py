"""Headless GL contexts: one EGL context per thread (and process), made once, never deleted.

With pyrender 0.1.45 on Mesa's EGL, a context is bound to the thread that made it current, and deleting
*any* pyrender context terminates the process-wide EGL display under every other live one.
So each thread gets its own context on first use and keeps it for the life of the process;
a forked child makes its own instead of touching the parent's.
"""

from __future__ import annotations

import os
import threading

from ..errors import UnavailableError

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

_local = threading.local()
_KEPT_ALIVE: list[object] = []  # every platform ever made; never collected, never deleted


class GLUnavailableError(UnavailableError):
    """No EGL context could be made on this machine."""


def make_current() -> object:
    """Make this thread's EGL context current (creating it the first time); returns it."""
    platform = getattr(_local, "platform", None)
    if platform is None or getattr(_local, "pid", None) != os.getpid():
        try:
            from pyrender.platforms import egl

            device = egl.get_device_by_index(int(os.environ.get("EGL_DEVICE_ID", "0")))
            platform = egl.EGLPlatform(1, 1, device=device)
            platform.init_context()
        except Exception as exc:
            raise GLUnavailableError(
                f"headless OpenGL (EGL) is not available ({type(exc).__name__}: {exc}); the GL tiers need "
                "Mesa's EGL (Debian: libegl1 libgl1-mesa-dri) with PYOPENGL_PLATFORM=egl, or use --tier reference"
            ) from exc
        _KEPT_ALIVE.append(platform)
        _local.platform, _local.pid = platform, os.getpid()
    platform.make_current()
    return platform
