"""The GL environment terms against float64 evaluations of the same formulas (docs/environment.md,
"Environment lighting in the GL tiers"): the specular estimator (1/N) Σ E S(n·l) p / density over the
one sample set, and the diffuse term's irradiance under a turned environment."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.environment.sampling import ndf_samples
from ndfshade_core.environment.spec import EnvironmentSpec
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.metrics import error_stats
from ndfshade_core.ndf.presets import PRESETS
from ndfshade_core.ndf.sampling import sample_bilinear
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.raster import rasterize
from ndfshade_core.shading import dot, specular_factor

from .scenes import sphere_scene
from .test_environment_gl import DARK, _uniform

pytestmark = pytest.mark.gl


def beckmann(**fields) -> Material:
    """A round Beckmann lobe (isotropic: the GL takes any frame around n), no ambient."""
    return Material(ndf_image=encode_png16(PRESETS["beckmann"](96, 0.25)), ka=(0.0, 0.0, 0.0), **fields)


def duff_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """env.glsl's envFrame (Duff et al. 2017): the frame the GL uses around n for an isotropic NDF."""
    s = np.where(n[:, 2] >= 0.0, 1.0, -1.0)
    a = -1.0 / (s + n[:, 2])
    c = n[:, 0] * n[:, 1] * a
    t = np.stack([1.0 + s * n[:, 0] ** 2 * a, s * c, -s * n[:, 0]], axis=1)
    b = np.stack([c, s + n[:, 1] ** 2 * a, -n[:, 1]], axis=1)
    return t, b


@pytest.mark.parametrize("count", [16, 64])
def test_the_specular_estimator_is_the_mean_over_the_sample_set(count):
    # E = 1 everywhere, so every mip level reads 1 and the pixel is exactly the estimator's value
    material = beckmann(kd=(0.0, 0.0, 0.0), f0=(0.3, 0.3, 0.3))
    scene = sphere_scene(48, subdivisions=4, lights=DARK, environment=_uniform())
    mesh = build_mesh(scene.mesh)
    gbuffer = rasterize(mesh.vertices, mesh.faces, scene.camera, scene.width, scene.height)
    position = gbuffer.interpolate(mesh.faces, mesh.vertices)
    n = gbuffer.interpolate(mesh.faces, mesh.normals)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    v = np.asarray(scene.camera.eye) - position
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    t, b = duff_frame(n)
    ndf = material.normalized_ndf().data
    samples = ndf_samples(ndf, count).astype(np.float64)
    total = np.zeros((len(n), 3))
    terms = RenderOptions().terms(material)
    for x, y, density, _ in samples:
        if density <= 0:
            continue
        nh = np.sqrt(max(1.0 - x * x - y * y, 0.0))
        h = x * t + y * b + nh * n
        hv = dot(h, v)
        l = 2.0 * hv[:, None] * h - v
        factor = specular_factor(n, l, v, np.ones(3), np.asarray(material.f0), terms)
        r = np.linalg.norm(np.cross(n, h), axis=1)
        p = sample_bilinear(ndf, r, np.zeros_like(r))
        lit = factor.max(axis=1) > 0
        total[lit] += factor[lit] * p[lit] / (density * nh / (4.0 * hv[lit, None]))
    expected = total / count
    image = render(scene, material, RenderOptions(tier="pixel", env_samples=count))
    got = image[gbuffer.coverage & (image[..., 3] > 0)][:, :3]
    expected = expected[(image[..., 3] > 0)[gbuffer.coverage]]
    relative = np.abs(got - expected) / np.maximum(expected, 1e-3 * expected.max())
    # float32 GL against float64 here, interpolated normals alike; a sum divided by N + 1 is 1/N off
    assert np.median(relative) < 1e-3 and np.percentile(relative, 90) < 0.3 / count


def test_the_diffuse_term_turns_with_the_environment():
    # kd = 1, nothing else: the irradiance map must be read in the environment's turned frame
    material = beckmann(kd=(1.0, 1.0, 1.0), ks=(0.0, 0.0, 0.0))
    scenes = [
        sphere_scene(
            48, lights=DARK, environment=EnvironmentSpec(builtin="studio", rotation_deg=rotation, background="colour")
        )
        for rotation in (0.0, 70.0)
    ]
    still, turned = (render(scene, material, RenderOptions(tier="pixel")) for scene in scenes)
    assert error_stats(still, turned)["psnr_db"] < 30.0  # the turn shows
    reference = render(scenes[1], material, RenderOptions(tier="reference"))
    assert error_stats(turned, reference)["psnr_db"] >= 40.0
