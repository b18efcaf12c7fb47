"""Back-face culling only where it cannot change the image (closed outward mesh, eye outside)."""

from __future__ import annotations

import numpy as np
import pytest

from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.mesh.builtin import cloth, sphere, torus
from ndfshade_core.mesh.data import MeshData
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render import gl as gl_module
from ndfshade_core.render.gl_resources import is_closed_outward, may_cull
from ndfshade_core.scene import Camera

from .scenes import anisotropic_material, sphere_scene

pytestmark = pytest.mark.gl


def test_closedness_rule():
    ball = sphere(2)
    assert is_closed_outward(ball)
    assert not is_closed_outward(MeshData(ball.vertices, ball.faces[:, ::-1].copy(), ball.normals))  # inward
    assert not is_closed_outward(MeshData(ball.vertices, ball.faces[1:], ball.normals))  # a hole
    assert not is_closed_outward(cloth(resolution=8))
    assert not is_closed_outward(torus(segments=8, rings=6))  # seam vertices duplicated: not closed by index
    centre, radius = ball.bounding_sphere
    assert may_cull(True, np.array([0.0, 0.0, 4.0]), centre, radius)
    assert not may_cull(True, np.array([0.0, 0.0, 0.5]), centre, radius)


@pytest.mark.parametrize("tier", ["ndf", "vertex", "pixel"])
def test_culled_image_equals_the_unculled_one(monkeypatch, tier):
    scene, material = sphere_scene(), anisotropic_material()
    mesh = build_mesh(scene.mesh)
    culled = render(scene, material, RenderOptions(tier=tier), mesh)
    entry = next(reversed(gl_module.warm_renderer().meshes.values()))  # the mesh just drawn
    assert not any(primitive.material.doubleSided for primitive in entry.node.mesh.primitives)
    monkeypatch.setattr(gl_module, "may_cull", lambda *args: False)
    assert np.array_equal(render(scene, material, RenderOptions(tier=tier), mesh), culled)


def test_inside_a_closed_mesh_nothing_is_culled():
    scene = sphere_scene(camera=Camera(eye=(0.0, 0.0, 0.3), target=(0.0, 0.0, -1.0), yfov_deg=90.0))
    image = render(scene, anisotropic_material(), RenderOptions(tier="pixel"))
    assert np.all(image[..., 3] == 1.0)  # the inside (back faces) covers every pixel
