"""Warm reuse: one renderer per thread for the process, caches that hit, threads that work."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.gl import MESH_CACHE_SIZE, warm_renderer

from .scenes import anisotropic_material, sphere_scene

pytestmark = pytest.mark.gl


def test_repeated_renders_reuse_renderer_meshes_and_programs():
    scene, material = sphere_scene(), anisotropic_material()
    first = render(scene, material, RenderOptions(tier="pixel"))  # the dispatcher rebuilds the mesh each call
    renderer = warm_renderer()
    nodes, programs = len(renderer.scene.mesh_nodes), len(renderer.programs._ndf_programs)
    second = render(scene, material, RenderOptions(tier="pixel"))
    assert warm_renderer() is renderer
    assert (len(renderer.scene.mesh_nodes), len(renderer.programs._ndf_programs)) == (nodes, programs)
    assert np.array_equal(first, second)


def test_mesh_cache_is_bounded_and_evicts_from_the_scene():
    material = anisotropic_material()
    for subdivisions in range(6):
        scene = sphere_scene(size=16, subdivisions=subdivisions % 4, lights=sphere_scene().lights)
        render(scene, material.with_terms(shadowing=subdivisions > 3), RenderOptions(tier="ndf"))
    renderer = warm_renderer()
    assert len(renderer.meshes) <= MESH_CACHE_SIZE
    assert len(renderer.scene.mesh_nodes) == len(renderer.meshes)


def test_another_thread_gets_its_own_working_renderer():
    scene, material = sphere_scene(), anisotropic_material()
    here = render(scene, material, RenderOptions(tier="vertex"))
    results: dict[str, object] = {}

    def work() -> None:
        try:
            results["image"], results["renderer"] = (
                render(scene, material, RenderOptions(tier="vertex")),
                warm_renderer(),
            )
        except Exception as exc:  # reported below, with the thread's error
            results["error"] = exc

    thread = threading.Thread(target=work)
    thread.start()
    thread.join()
    assert "error" not in results, results.get("error")
    assert results["renderer"] is not warm_renderer()
    assert np.array_equal(results["image"], here)
    assert np.array_equal(render(scene, material, RenderOptions(tier="vertex")), here)  # this thread still works
