"""`ndfshade render --tier pathtraced --spp N --max-depth D`: float output like every tier, and
`--max-depth 1` shows only what the eye sees directly (ambient as the surface's emission)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from .test_bsdf_chi2 import NDFS, write_material


def render(tmp_path, material, *options: str) -> np.ndarray:
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"mesh": {"builtin": "sphere", "subdivisions": 3}, "width": 24, "height": 16}))
    raw = tmp_path / "out.npy"
    command = [sys.executable, "-m", "ndfshade_core.cli", "render", "--scene", str(scene), "--material", str(material)]
    command += ["--tier", "pathtraced", *options, "--out", str(tmp_path / "out.png"), "--raw", str(raw)]
    result = subprocess.run(command, capture_output=True, text=True, check=True)
    assert "pathtraced" in result.stderr
    return np.load(raw)


def test_the_pathtraced_tier_writes_float_rgba(tmp_path):
    material = write_material(tmp_path, NDFS["isotropic"]())
    image = render(tmp_path, material, "--spp", "4", "--max-depth", "2")
    assert image.shape == (16, 24, 4) and image.dtype == np.float32
    covered = image[..., 3] > 0
    assert 0 < covered.sum() < covered.size and np.all(np.isfinite(image))
    assert image[covered, :3].max() > 0 and np.all(image[~covered, :3] == 0)


def test_depth_one_shows_ambient_alone(tmp_path):
    material = write_material(tmp_path, NDFS["isotropic"]())
    document = json.loads(material.read_text())
    material.write_text(json.dumps({**document, "ka": [0.25, 0.5, 0.125]}))
    image = render(tmp_path, material, "--spp", "2", "--max-depth", "1")
    seen = image[image[..., 3] > 0, :3]
    np.testing.assert_allclose(seen, np.broadcast_to([0.25, 0.5, 0.125], seen.shape), rtol=1e-6)
