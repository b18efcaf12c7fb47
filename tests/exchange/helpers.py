"""Shared by the export tests: the seed's example materials and the Khronos validator run by node."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted(ROOT.glob("examples/*/material.json"))
VALIDATOR_SCRIPT = Path(__file__).with_name("validate_glb.mjs")


def validate(paths: list[Path]) -> list[dict]:
    """The Khronos glTF-Validator's report of each file (node, npm gltf-validator from `make setup`)."""
    node = shutil.which("node")
    assert node is not None, "node is missing (make setup installs it)"
    assert (ROOT / "node_modules" / "gltf-validator").is_dir(), "npm gltf-validator is missing: run make setup"
    result = subprocess.run(
        [node, str(VALIDATOR_SCRIPT), *map(str, paths)], capture_output=True, text=True, timeout=300, cwd=ROOT
    )
    assert result.returncode == 0, result.stderr
    return [json.loads(line) for line in result.stdout.splitlines()]


def material_from_ndf(ndf, **fields) -> Material:
    """A material whose NDF is `ndf` (any scale; stored as 16-bit PNG)."""
    return Material(ndf_image=encode_png16(ndf), **fields)
