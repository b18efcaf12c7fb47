"""`ndfshade render --tier ndf|vertex|pixel --raw`: unclamped float32 linear RGB + coverage."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ndfshade_core.cli import main

pytestmark = pytest.mark.gl


@pytest.mark.parametrize("tier", ["ndf", "vertex", "pixel"])
def test_raw_output_is_float_and_unclamped(tmp_path, repo_root, tier):
    scene = json.loads((repo_root / "examples" / "ggx" / "scene.json").read_text())
    scene.update(width=40, height=32, mesh={"builtin": "sphere", "subdivisions": 3})
    scene["lights"][0]["intensity"] = 500.0
    scene_path = tmp_path / "scene.json"
    scene_path.write_text(json.dumps(scene))
    raw = tmp_path / "image.npy"
    status = main(["render", "--scene", str(scene_path), "--material", str(repo_root / "examples" / "ggx" / "material.json"),
                   "--tier", tier, "--out", str(tmp_path / "image.png"), "--raw", str(raw)])
    assert status == 0
    image = np.load(raw)
    assert image.dtype == np.float32 and image.shape == (32, 40, 4)
    assert image[..., :3].max() > 100.0 and set(np.unique(image[..., 3])) == {0.0, 1.0}
    assert np.all(image[image[..., 3] == 0, :3] == np.float32(scene["background"]))
