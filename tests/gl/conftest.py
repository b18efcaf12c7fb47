"""GL test fixtures: this thread's headless EGL context (Mesa llvmpipe is enough)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def gl_context():
    """Make this thread's EGL context current for raw GL calls."""
    from ndfshade_core.render.gl_context import make_current

    make_current()
    return None
