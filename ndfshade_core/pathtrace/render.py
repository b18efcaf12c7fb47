"""The `pathtraced` tier: the scene path traced by Mitsuba 3 with the painted BSDF, float output
like every tier (H×W×4 linear RGB and coverage, row 0 at the top).

Rays leave the eye through every pixel's centre (`render.camera.pixel_rays`, as the reference
samples), so the tiers see the same points; Mitsuba's `path` integrator (multiple importance
sampling of the emitters and the BSDF) estimates the radiance of covered pixels with `spp` paths
of at most `max_depth` vertices each (2: direct light only). Uncovered pixels show what the
reference shows (the background colour or the environment's background), without noise.

The samples are taken in chunks of at most `chunk_rays` paths, a whole number of samples per
pixel each; after every chunk `progress` is called, and it may raise to stop the render there
(the server's cooperative cancellation). The chunk layout depends only on `chunk_rays`, `spp` and
the covered pixel count, so for the same seed, spp and chunk_rays the image is the same whether or
not anyone watches.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..environment.lighting import Environment, resolve_environment
from ..errors import InputError
from ..material import Material
from ..mesh.build import build_mesh
from ..mesh.data import MeshData
from ..options import RenderOptions
from ..render.camera import pixel_rays
from ..render.radiance_bound import check_radiance_bound
from ..scene import Scene
from .bsdf import register
from .defaults import DEFAULT_MAX_DEPTH, DEFAULT_SPP, MAX_DEPTH, MAX_SPP
from .scene import resolve, scene_description, write_scene_files

CHUNK_RAYS = 1 << 18  # paths per chunk: about 8 samples per pixel of a 256² sphere, a few seconds each
Progress = Callable[[int, int], None]
"""Called after every chunk with (samples per pixel done, samples per pixel asked); may raise to stop."""


def render_pathtraced(
    scene: Scene,
    material: Material,
    options: RenderOptions = RenderOptions(),
    spp: int = DEFAULT_SPP,
    max_depth: int = DEFAULT_MAX_DEPTH,
    mesh: MeshData | None = None,
    environment: Environment | None = None,
    progress: Progress | None = None,
    seed: int = 0,
    chunk_rays: int = CHUNK_RAYS,
) -> np.ndarray:
    """Float32 H×W×4 (module docstring); `mesh` and `environment` as `render.render` takes them."""
    if not 1 <= spp <= MAX_SPP:
        raise InputError(f"must be from 1 to {MAX_SPP}", "spp")
    if not 1 <= max_depth <= MAX_DEPTH:
        raise InputError(f"must be from 1 to {MAX_DEPTH}", "max_depth")
    mesh = build_mesh(scene.mesh) if mesh is None else mesh
    if scene.environment is not None and environment is None:
        environment = resolve_environment(scene.environment)
    check_radiance_bound(scene, material, environment)
    variant = register()
    import mitsuba as mi

    rays = pixel_rays(scene.camera, scene.width, scene.height).reshape(-1, 3)
    eye = np.asarray(scene.camera.eye, dtype=np.float64)
    with tempfile.TemporaryDirectory(prefix="ndfshade-pathtrace-") as scratch:
        folder = Path(scratch)
        write_scene_files(folder, material, mesh, environment)
        description = scene_description(scene, material, options, mesh, environment)
        mitsuba_scene = mi.load_dict(resolve(description, folder))
        integrator = mi.load_dict({"type": "path", "max_depth": max_depth})
        trace = _trace_scalar if variant.startswith("scalar") else _trace_vectorised
        covered, radiance = trace(mitsuba_scene, integrator, eye, rays, spp, seed, progress, chunk_rays)
    image = np.zeros((scene.height * scene.width, 4))
    image[:, :3] = scene.background
    if environment is not None and not np.all(covered):
        image[~covered, :3] = environment.background_radiance(rays[~covered], scene.background)
    image[covered, :3] = radiance
    image[covered, 3] = 1.0
    return image.reshape(scene.height, scene.width, 4).astype(np.float32)


def _trace_vectorised(
    mitsuba_scene: Any,
    integrator: Any,
    eye: np.ndarray,
    rays: np.ndarray,
    spp: int,
    seed: int,
    progress: Progress | None,
    chunk_rays: int,
) -> tuple[np.ndarray, np.ndarray]:
    """(covered (P,), mean radiance (C, 3) of the covered pixels): whole wavefronts per chunk."""
    import mitsuba as mi

    def ray_batch(directions: np.ndarray) -> Any:
        origin = np.broadcast_to(eye, directions.shape).T.astype(np.float32)
        return mi.Ray3f(mi.Point3f(*origin), mi.Vector3f(*directions.T.astype(np.float32)))

    covered = np.asarray(mitsuba_scene.ray_test(ray_batch(rays)), dtype=bool).reshape(-1)
    hit = rays[covered]
    total = np.zeros((len(hit), 3))
    per_pass = max(1, min(spp, chunk_rays // max(1, len(hit))))
    sampler = mi.load_dict({"type": "independent"})
    done = 0
    while done < spp and len(hit):
        count = min(per_pass, spp - done)
        batch = np.repeat(hit, count, axis=0)
        sampler.seed(seed * MAX_SPP + done, len(batch))
        value, _, _ = integrator.sample(mitsuba_scene, sampler, ray_batch(batch))
        total += np.asarray(value, dtype=np.float64).reshape(3, -1).T.reshape(len(hit), count, 3).sum(axis=1)
        done += count
        if progress is not None:
            progress(done, spp)
    return covered, total / spp


def _trace_scalar(
    mitsuba_scene: Any,
    integrator: Any,
    eye: np.ndarray,
    rays: np.ndarray,
    spp: int,
    seed: int,
    progress: Progress | None,
    chunk_rays: int,
) -> tuple[np.ndarray, np.ndarray]:
    """The same in `scalar_rgb`: one path at a time, a chunk per sample (one sampler: `chunk_rays` changes nothing)."""
    del chunk_rays
    import mitsuba as mi

    origin = mi.Point3f(*eye)
    all_rays = [mi.Ray3f(origin, mi.Vector3f(*d)) for d in rays]
    covered = np.array([bool(mitsuba_scene.ray_test(ray)) for ray in all_rays])
    hit = [ray for ray, inside in zip(all_rays, covered) if inside]
    total = np.zeros((len(hit), 3))
    sampler = mi.load_dict({"type": "independent"})
    sampler.seed(seed)
    for done in range(1, spp + 1):
        for index, ray in enumerate(hit):
            value, _, _ = integrator.sample(mitsuba_scene, sampler, ray)
            total[index] += np.asarray(value, dtype=np.float64).reshape(3)
        if progress is not None:
            progress(done, spp)
    return covered, total / spp
