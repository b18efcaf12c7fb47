"""Where the editor and the shared GLSL live: the checkout's `static/`, installed as the
data-only package `ndfshade_static` (pyproject.toml), so wheels and editable installs agree;
and where three.js lives: the npm package `make setup` installs into the checkout."""

from __future__ import annotations

import functools
import importlib.util
import os
from pathlib import Path


@functools.cache
def static_dir() -> Path:
    """The folder holding index.html, js/, css/ and shaders/."""
    spec = importlib.util.find_spec("ndfshade_static")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("the ndfshade_static package is not installed (pip install ndfshade)")
    return Path(next(iter(spec.submodule_search_locations))).resolve()


def three_dir() -> Path | None:
    """The npm package `three` (its build/ and examples/jsm/): ``NDFSHADE_THREE_DIR`` when set, else
    the checkout's node_modules/three beside static/ (package.json, `make setup`); None when absent
    (a wheel installed elsewhere), and then the server serves no three.js."""
    configured = os.environ.get("NDFSHADE_THREE_DIR")
    candidate = Path(configured) if configured else static_dir().parent / "node_modules" / "three"
    return candidate.resolve() if (candidate / "build" / "three.module.js").is_file() else None
