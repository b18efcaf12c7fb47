"""The `reference` tier: the model of DESIGN §1 evaluated per pixel in float64.

Visibility and perspective-correct interpolation come from the exact ray-cast G-buffer
(`raster`); shading from `shading.radiance`; NDF and diffuse texture lookups are bilinear
like the GL samplers. Only tier-independent options apply (term switches, clamp_s).
"""

from __future__ import annotations

import numpy as np

from ..frame import axis_tangents, bitangents, t_or_axis, uv_tangents
from ..material import Material
from ..meshdata import MeshData
from ..ndf import sample_bilinear
from ..raster import rasterize
from ..scene import Scene
from ..shading import normalize, radiance
from . import RenderOptions


def render_reference(scene: Scene, material: Material, options: RenderOptions, mesh: MeshData) -> np.ndarray:
    """Float32 H×W×4: linear RGB and coverage, row 0 at the top."""
    gbuffer = rasterize(mesh.vertices, mesh.faces, scene.camera, scene.width, scene.height)
    covered = gbuffer.coverage
    image = np.zeros((scene.height, scene.width, 4))
    image[..., :3] = scene.background
    if np.any(covered):
        image[covered, :3] = shade_covered(scene, material, options, mesh, gbuffer)
        image[covered, 3] = 1.0
    return image.astype(np.float32)


def shade_covered(scene: Scene, material: Material, options: RenderOptions, mesh: MeshData, gbuffer) -> np.ndarray:
    """Radiance at every covered pixel, shape (N, 3)."""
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
        kd = kd * sample_repeat(texture, gbuffer.interpolate(faces, mesh.uvs))

    ndf = material.normalized_ndf().data
    lights = [(light.directions(positions), light.radiance) for light in scene.lights]
    return radiance(n, t, b, v, lights, np.asarray(material.ka), kd, np.asarray(material.ks),
                    np.asarray(material.f0), lambda x, y: sample_bilinear(ndf, x, y),
                    options.terms(material))


def sample_repeat(texture: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear lookup with GL REPEAT wrapping at (u, v); v = 0 is the image's bottom row."""
    height, width = texture.shape[:2]
    px = uv[:, 0] * width - 0.5
    py = (1.0 - uv[:, 1]) * height - 0.5
    x0, y0 = np.floor(px), np.floor(py)
    fx, fy = (px - x0)[:, None], (py - y0)[:, None]
    c0, c1 = x0.astype(np.int64) % width, (x0.astype(np.int64) + 1) % width
    r0, r1 = y0.astype(np.int64) % height, (y0.astype(np.int64) + 1) % height
    top = texture[r0, c0] * (1 - fx) + texture[r0, c1] * fx
    bottom = texture[r1, c0] * (1 - fx) + texture[r1, c1] * fx
    return top * (1 - fy) + bottom * fy
