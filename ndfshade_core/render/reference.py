"""The `reference` tier: the model of ndfshade_core/shading.py evaluated per pixel in float64.

Visibility and perspective-correct interpolation come from the exact ray-cast G-buffer
(`raster`); shading from `shading.radiance`; NDF and diffuse texture lookups are bilinear
like the GL samplers. Only tier-independent options apply (term switches, clamp_s). An
environment adds its radiance by the quadrature of `environment_quadrature` (its sparse texels
as area sources of sub-texel lights); uncovered pixels then show its background. One that adds
nothing (intensity 0, an all-zero map) is skipped, as the GL variants drop it.

A `checkpoint` callable, when given, is called between blocks of work: it raises to stop the render
(a worker's cancel). The scene's lights shade covered pixels in blocks sized to take about `BLOCK_S`
each, an environment's quadrature between its chunks (`environment_specular`). Blocks change no
pixel: each point is shaded alone.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Iterator

import numpy as np

from ..environment.lighting import Environment, quadrature_set, sparse_area_lights
from ..material import Material
from ..mesh.data import MeshData
from ..mesh.frame import axis_tangents, bitangents, t_or_axis, uv_tangents
from ..ndf import sample_bilinear
from ..ndf.sampling import sample_texture
from ..options import RenderOptions
from ..scene import Scene
from ..shading import normalize, radiance
from .camera import pixel_rays
from .environment_quadrature import environment_diffuse, environment_specular, sparse_subdivisions
from .raster import GBuffer, rasterize

BLOCK_S = 0.01  # seconds of shading by the scene's lights between checkpoints, where blocks allow
# points in a block: never fewer than MIN_BLOCK (one `radiance` call per block loops over every light
# in Python, and a sparse environment's area lights are hundreds), never more than MAX_BLOCK
MIN_BLOCK, MAX_BLOCK = 4096, 65536
Checkpoint = Callable[[], None]
"""Called between blocks of work; it raises to stop the work (cooperative cancellation)."""


def render_reference(
    scene: Scene,
    material: Material,
    options: RenderOptions,
    mesh: MeshData,
    environment: Environment | None = None,
    checkpoint: Checkpoint | None = None,
) -> np.ndarray:
    """Float32 H×W×4: linear RGB and coverage, row 0 at the top; `checkpoint`: module docstring."""
    gbuffer = rasterize(mesh.vertices, mesh.faces, scene.camera, scene.width, scene.height, checkpoint)
    if checkpoint is not None:
        checkpoint()
    covered = gbuffer.coverage
    image = np.zeros((scene.height, scene.width, 4))
    image[..., :3] = scene.background
    if environment is not None and not np.all(covered):
        rays = pixel_rays(scene.camera, scene.width, scene.height)[~covered]
        image[~covered, :3] = environment.background_radiance(rays, scene.background)
    if np.any(covered):
        image[covered, :3] = shade_covered(scene, material, options, mesh, gbuffer, environment, checkpoint)
        image[covered, 3] = 1.0
    return image.astype(np.float32)


@dataclass(frozen=True)
class SurfacePoints:
    """What the model needs at each covered pixel: normal, tangent frame and view, (N, 3) each; the
    diffuse colour, (3,) or (N, 3) with a texture; the (l, Li) pairs of the scene's lights there."""

    n: np.ndarray
    t: np.ndarray
    b: np.ndarray
    v: np.ndarray
    kd: np.ndarray
    lights: list[tuple[np.ndarray, np.ndarray]]


def shade_covered(
    scene: Scene,
    material: Material,
    options: RenderOptions,
    mesh: MeshData,
    gbuffer: GBuffer,
    environment: Environment | None = None,
    checkpoint: Checkpoint | None = None,
) -> np.ndarray:
    """Radiance at every covered pixel, shape (N, 3)."""
    points = surface_points(scene, material, mesh, gbuffer)
    if checkpoint is not None:
        checkpoint()
    return shade_points(
        points.n, points.t, points.b, points.v, points.kd, material, options, points.lights, environment, checkpoint
    )


def surface_points(scene: Scene, material: Material, mesh: MeshData, gbuffer: GBuffer) -> SurfacePoints:
    """The geometry, frame, diffuse colour and lights at every covered pixel (row-major order)."""
    faces = mesh.faces
    positions = gbuffer.interpolate(faces, mesh.vertices)
    n = normalize(gbuffer.interpolate(faces, mesh.normals))
    v = normalize(np.asarray(scene.camera.eye, dtype=np.float64) - positions)
    axis = np.asarray(material.tangent_axis, dtype=np.float64)
    if material.tangent_source == "uv":
        vertex_t = uv_tangents(mesh.vertices, faces, mesh.normals, mesh.uvs, axis)
        t = axis_tangents(n, t_or_axis(n, gbuffer.interpolate(faces, vertex_t), axis))
    else:
        t = axis_tangents(n, axis)
    b = bitangents(n, t)

    kd = np.asarray(material.kd, dtype=np.float64)
    texture = material.diffuse_texture_linear()
    if texture is not None and mesh.uvs is not None:
        uv = gbuffer.interpolate(faces, mesh.uvs)
        kd = kd * sample_texture(texture, uv[:, 0], 1.0 - uv[:, 1], repeat=True)  # v = 0: bottom row

    lights = [(light.directions(positions), light.radiance) for light in scene.lights]
    return SurfacePoints(n, t, b, v, kd, lights)


def shade_points(
    n: np.ndarray,
    t: np.ndarray,
    b: np.ndarray,
    v: np.ndarray,
    kd: np.ndarray,
    material: Material,
    options: RenderOptions,
    lights: list[tuple[np.ndarray, np.ndarray]],
    environment: Environment | None = None,
    checkpoint: Checkpoint | None = None,
) -> np.ndarray:
    """Radiance (N, 3) at points of normal n, frame (t, b), view v and diffuse colour kd, lit by
    `lights` ((l, Li) pairs, as `shading.radiance` takes them) and the environment, calling
    `checkpoint` between blocks of work (module docstring)."""
    ndf = material.normalized_ndf().data
    ks, f0, terms = np.asarray(material.ks), np.asarray(material.f0), options.terms(material)
    lights = list(lights)
    if environment is not None and environment.dark:
        environment = None  # it adds exactly 0: skip its quadrature, as the GL variants drop ENV
    if environment is not None:
        quadrature = quadrature_set(environment)
        subdivisions = sparse_subdivisions(ndf.shape[:2], environment.radiance.shape[:2])
        lights += [
            (np.broadcast_to(d, n.shape), li)
            for d, li in zip(*sparse_area_lights(environment, quadrature, subdivisions))
        ]
    out = np.empty(n.shape)
    for rows in _blocks(len(n), checkpoint):
        out[rows] = radiance(
            n[rows],
            t[rows],
            b[rows],
            v[rows],
            [(l[rows], li) for l, li in lights],
            np.asarray(material.ka),
            kd[rows] if kd.ndim == 2 else kd,
            ks,
            f0,
            lambda x, y: sample_bilinear(ndf, x, y),
            terms,
        )
    if environment is not None:
        out += environment_diffuse(n, quadrature, kd)
        out += environment_specular(n, t, b, v, environment, quadrature, ks, f0, ndf, terms, checkpoint)
    return out


def _blocks(count: int, checkpoint: Checkpoint | None) -> Iterator[slice]:
    """Slices covering range(count) in order: one without a checkpoint; else `checkpoint` called before
    each, each sized from the time the caller took over the last one to take about `BLOCK_S`, within
    [MIN_BLOCK, MAX_BLOCK] points (smaller blocks made a render under a sparse environment 8× slower)."""
    if checkpoint is None:
        yield slice(0, count)
        return
    start, size = 0, MIN_BLOCK
    while start < count:
        checkpoint()
        began = time.perf_counter()
        yield slice(start, start + size)
        start += size
        elapsed = max(time.perf_counter() - began, 1e-6)
        size = int(min(MAX_BLOCK, 4 * size, max(MIN_BLOCK, size * BLOCK_S / elapsed)))
