"""The `ndfshade` BSDF as Mitsuba calls it equals the model (`shading.radiance` with one unit light,
less ambient) to float32 precision, and its fallback variant `scalar_rgb` renders what
`llvm_ad_rgb` does."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from ndfshade_core.material import load_material
from ndfshade_core.ndf import sample_bilinear
from ndfshade_core.options import RenderOptions
from ndfshade_core.pathtrace.bsdf import PLUGIN, register
from ndfshade_core.shading import normalize, radiance

from .test_bsdf_chi2 import NDFS, write_material


@pytest.mark.parametrize("name", ["anisotropic", "off-centre"])
def test_mitsubas_eval_of_the_bsdf_is_the_model(tmp_path, name):
    register()
    import drjit as dr
    import mitsuba as mi

    path = write_material(tmp_path, NDFS[name](), kd=(0.2, 0.3, 0.1))
    bsdf = mi.load_dict({"type": PLUGIN, "material": str(path)})
    material = load_material(path)
    rng = np.random.default_rng(5)
    v, l = (normalize(rng.normal(size=(4000, 3)) * [1, 1, 0] + [0, 0, 0.3]) for _ in range(2))
    l[:, 2], v[:, 2] = np.abs(l[:, 2]), np.abs(v[:, 2])
    v, l = normalize(v), normalize(l)
    si = dr.zeros(mi.SurfaceInteraction3f, len(v))  # no shading frame: local = world, t from the axis
    si.wi = mi.Vector3f(*v.T.astype(np.float32))
    theirs = np.asarray(bsdf.eval(mi.BSDFContext(), si, mi.Vector3f(*l.T.astype(np.float32))), dtype=np.float64)
    n = np.broadcast_to([0.0, 0.0, 1.0], v.shape)
    t = np.broadcast_to([-1.0, 0.0, 0.0], v.shape)  # the material's axis (−x) projected
    ndf, terms = material.normalized_ndf().data, RenderOptions(tier="reference").terms(material)
    ours = radiance(
        n, t, np.cross(n, t), v, [(l, np.ones(3))], np.zeros(3), np.asarray(material.kd), np.asarray(material.ks),
        np.asarray(material.f0), lambda x, y: sample_bilinear(ndf, x, y), terms,
    )  # fmt: skip
    np.testing.assert_allclose(theirs.reshape(3, -1).T, ours, rtol=2e-4, atol=1e-5)


SCRIPT = """
import json, sys, numpy as np
from ndfshade_core.material import load_material
from ndfshade_core.scene import parse_scene
from ndfshade_core.pathtrace.render import render_pathtraced
from ndfshade_core.pathtrace.variant import select_variant
image = render_pathtraced(parse_scene(json.loads(sys.argv[2])), load_material(sys.argv[1]), spp=32, max_depth=2)
np.save(sys.argv[3], image)
print(select_variant())
"""


def test_scalar_rgb_renders_what_llvm_ad_rgb_does(tmp_path):
    """The fallback's own loop (one ray at a time), on a 12² image, against the vectorised tier."""
    path = write_material(tmp_path, NDFS["isotropic"]())
    scene = {"mesh": {"builtin": "sphere", "subdivisions": 3}, "width": 12, "height": 12}
    images = {}
    for variant in ("scalar_rgb", "llvm_ad_rgb"):
        out = tmp_path / f"{variant}.npy"
        env = {**os.environ, "NDFSHADE_MITSUBA_VARIANT": variant}
        result = subprocess.run(
            [sys.executable, "-c", SCRIPT, str(path), json.dumps(scene), str(out)],
            env=env, capture_output=True, text=True, check=True,
        )  # fmt: skip
        assert result.stdout.split()[-1] == variant
        images[variant] = np.load(out)
    scalar, vectorised = images["scalar_rgb"], images["llvm_ad_rgb"]
    np.testing.assert_array_equal(scalar[..., 3], vectorised[..., 3])
    covered = scalar[..., 3] > 0
    relative = np.abs(scalar[covered, :3].mean() - vectorised[covered, :3].mean()) / vectorised[covered, :3].mean()
    print(f"\nscalar_rgb vs llvm_ad_rgb: mean radiance differs by {relative:.1e}")
    assert relative < 0.03
