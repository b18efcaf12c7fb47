"""The model layer (shading, ndf/, material, scene, options) stands alone: importing it loads no
renderer, analysis or mesh code, no GL and no server (docs/architecture.md, "Layers"; `make lint`
checks the same statically). Each import runs in a fresh interpreter, so modules other tests loaded
do not count."""

import json
import subprocess
import sys

import pytest

MODEL = (
    "ndfshade_core.shading",
    "ndfshade_core.ndf",
    "ndfshade_core.material",
    "ndfshade_core.scene",
    "ndfshade_core.options",
)
ABOVE_THE_MODEL = (
    "ndfshade_core.render",
    "ndfshade_core.analysis",
    "ndfshade_core.mesh",
    "ndfshade_core.bench",
    "ndfshade_core.commands",
    "ndfshade_core.exchange",
    "ndfshade_server",
    "trimesh",
    "pyrender",
    "OpenGL",
)


def modules_loaded_by(module: str) -> list[str]:
    """Every module in sys.modules after `import module` in a fresh interpreter."""
    probe = f"import json, sys, {module}; print(json.dumps(sorted(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True)
    return json.loads(result.stdout)


@pytest.mark.parametrize("module", MODEL)
def test_importing_the_model_loads_nothing_above_it(module):
    loaded = modules_loaded_by(module)
    assert module in loaded
    above = [name for name in loaded if any(name == part or name.startswith(part + ".") for part in ABOVE_THE_MODEL)]
    assert above == []


def test_the_probe_sees_a_module_above_the_model():
    """The check can fail: importing the renderer loads `ndfshade_core.render` and the mesh code."""
    loaded = modules_loaded_by("ndfshade_core.render")
    assert "ndfshade_core.render" in loaded and "ndfshade_core.mesh.build" in loaded
