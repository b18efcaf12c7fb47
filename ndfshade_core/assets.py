"""Where the editor and the shared GLSL live: the checkout's `static/`, installed as the
data-only package `ndfshade_static` (pyproject.toml), so wheels and editable installs agree."""

from __future__ import annotations

import functools
import importlib.util
from pathlib import Path


@functools.cache
def static_dir() -> Path:
    """The folder holding index.html, js/, css/ and shaders/."""
    spec = importlib.util.find_spec("ndfshade_static")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("the ndfshade_static package is not installed (pip install ndfshade)")
    return Path(next(iter(spec.submodule_search_locations))).resolve()
