"""Headless GL contexts: one EGL context per thread (and process), made once, never deleted.

PLATFORM-NOTES: an EGL context is bound to the thread that made it current, and deleting
*any* pyrender context terminates the process-wide EGL display under every other live one.
So each thread gets its own context on first use and keeps it for the life of the process;
a forked child makes its own instead of touching the parent's.
"""

from __future__ import annotations

import os
import threading

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

_local = threading.local()
_KEPT_ALIVE: list[object] = []  # every platform ever made; never collected, never deleted


def make_current() -> object:
    """Make this thread's EGL context current (creating it the first time); returns it."""
    platform = getattr(_local, "platform", None)
    if platform is None or getattr(_local, "pid", None) != os.getpid():
        from pyrender.platforms import egl

        platform = egl.EGLPlatform(1, 1, device=egl.get_device_by_index(int(os.environ.get("EGL_DEVICE_ID", "0"))))
        platform.init_context()
        _KEPT_ALIVE.append(platform)
        _local.platform, _local.pid = platform, os.getpid()
    platform.make_current()
    return platform
