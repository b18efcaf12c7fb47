"""The `vertex` tier in float64 numpy, on the reference's exact G-buffer.

What docs/model.md ("Shading conventions") defines: `shading.specular_factor` per vertex per light (vertex normal,
per-vertex l and v), interpolated perspective-correctly; diffuse and p(h) per pixel, the
factor masked where the pixel's own specular term is undefined. With `vertex_ndf_coords`
the NDF coordinates of h are computed per vertex too, interpolated, and nothing is masked.
Built from the core's model functions (which the core tests check against an oracle), so
the GL tier is compared with the documented method, not with its own shader code.
"""

from __future__ import annotations

import numpy as np

from ndfshade_core.material import Material
from ndfshade_core.mesh.data import MeshData
from ndfshade_core.mesh.frame import axis_tangents, bitangents, t_or_axis, uv_tangents
from ndfshade_core.ndf import sample_bilinear
from ndfshade_core.render import RenderOptions
from ndfshade_core.render.raster import rasterize
from ndfshade_core.scene import Scene
from ndfshade_core.shading import diffuse, dot, half_vector, local_half_vector_xy, normalize, specular_factor


def tangent_frames(material: Material, mesh: MeshData, n: np.ndarray, t_vertex: np.ndarray | None):
    """(t, b) as the reference builds them, from normals n and (interpolated) UV tangents."""
    axis = np.asarray(material.tangent_axis, dtype=np.float64)
    t = axis_tangents(n, t_or_axis(n, t_vertex, axis) if t_vertex is not None else axis)
    return t, bitangents(n, t)


def render_vertex_tier(scene: Scene, material: Material, options: RenderOptions, mesh: MeshData) -> np.ndarray:
    """Float64 H×W×4 image of the vertex tier (anisotropic lookup, as the reference's frame)."""
    gbuffer = rasterize(mesh.vertices, mesh.faces, scene.camera, scene.width, scene.height)
    covered, faces = gbuffer.coverage, mesh.faces
    terms = options.terms(material)
    eye = np.asarray(scene.camera.eye, dtype=np.float64)
    ks, f0 = np.asarray(material.ks), np.asarray(material.f0)
    ndf = material.normalized_ndf().data
    uv_t = (
        uv_tangents(mesh.vertices, faces, mesh.normals, mesh.uvs, np.asarray(material.tangent_axis, float))
        if material.tangent_source == "uv"
        else None
    )

    position = gbuffer.interpolate(faces, mesh.vertices)
    n = normalize(gbuffer.interpolate(faces, mesh.normals))
    v = normalize(eye - position)
    t, b = tangent_frames(material, mesh, n, None if uv_t is None else gbuffer.interpolate(faces, uv_t))
    vertex_n, vertex_v = mesh.normals, normalize(eye - mesh.vertices)
    vertex_t, vertex_b = tangent_frames(material, mesh, vertex_n, uv_t)

    colour = np.broadcast_to(np.asarray(material.ka, float), n.shape).copy()
    for light in scene.lights:
        li = light.radiance
        l, vertex_l = light.directions(position), light.directions(mesh.vertices)
        colour += diffuse(n, l, li, np.asarray(material.kd))
        factor = gbuffer.interpolate(
            faces, specular_factor(vertex_n, vertex_l, vertex_v, li, f0, terms, vertex_t, vertex_b)
        )
        if options.vertex_ndf_coords:
            h_vertex, _ = half_vector(vertex_l, vertex_v)
            x, y = local_half_vector_xy(h_vertex, vertex_t, vertex_b)
            xy = gbuffer.interpolate(faces, np.stack([x, y], axis=-1))
            x, y = xy[:, 0], xy[:, 1]
        else:
            h, defined = half_vector(l, v)
            x, y = local_half_vector_xy(h, t, b)
            factor = np.where((defined & (dot(n, l) > 0) & (dot(n, v) > 0) & (dot(n, h) > 0))[:, None], factor, 0.0)
        colour += ks * factor * sample_bilinear(ndf, x, y)
    image = np.zeros((scene.height, scene.width, 4))
    image[..., :3] = scene.background
    image[covered, :3] = colour
    image[covered, 3] = 1.0
    return image
