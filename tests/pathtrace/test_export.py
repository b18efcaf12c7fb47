"""`ndfshade export MATERIAL --mitsuba DIR --scene S.json`: the folder's own runner renders with
Mitsuba 3, and its image is the pathtraced tier's (same scene, same BSDF), not mirrored."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from ndfshade_core.colour import display_values
from ndfshade_core.material import load_material
from ndfshade_core.metrics import psnr
from ndfshade_core.pathtrace.bsdf import register
from ndfshade_core.pathtrace.render import render_pathtraced
from ndfshade_core.scene import load_scene

from .test_bsdf_chi2 import NDFS, write_material

SCENE = {
    "mesh": {"builtin": "sphere", "subdivisions": 4},
    "width": 48,
    "height": 48,
    "lights": [{"type": "directional", "direction": [1.0, 0.6, 0.8], "intensity": 2.0}],
}


def test_the_exported_runner_renders_what_the_pathtraced_tier_does(tmp_path):
    material_path = write_material(tmp_path, NDFS["anisotropic"]())
    scene_path = tmp_path / "scene.json"
    scene_path.write_text(json.dumps(SCENE))
    folder = tmp_path / "mitsuba"
    command = [sys.executable, "-m", "ndfshade_core.cli", "export", str(material_path), "--mitsuba", str(folder)]
    subprocess.run(command + ["--scene", str(scene_path), "--spp", "64"], check=True, capture_output=True)
    assert {"mesh.ply", "material.json", "ndf.png", "scene.py", "render.py"} <= {p.name for p in folder.iterdir()}
    subprocess.run([sys.executable, str(folder / "render.py")], check=True, capture_output=True, cwd=tmp_path)

    register()  # the variant before any Mitsuba type is used here
    import mitsuba as mi

    theirs = np.asarray(mi.Bitmap(str(folder / "render.exr")), dtype=np.float64)[..., :3]
    ours = render_pathtraced(load_scene(scene_path), load_material(material_path), spp=64)
    inside = ours[..., 3] > 0
    inside[1:-1, 1:-1] &= inside[:-2, 1:-1] & inside[2:, 1:-1] & inside[1:-1, :-2] & inside[1:-1, 2:]  # not the rim
    value = psnr(display_values(theirs[inside]), display_values(ours[inside, :3]))
    mirrored = psnr(display_values(theirs[:, ::-1][inside]), display_values(ours[inside, :3]))
    print(f"\nexported runner vs pathtraced tier: {value:.1f} dB (mirrored: {mirrored:.1f} dB)")
    assert value >= 30.0 and mirrored < value - 6.0
