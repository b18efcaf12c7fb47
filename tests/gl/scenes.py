"""Small materials and scenes for the GL tests (64-96 px, coarse spheres: seconds, not minutes)."""

from __future__ import annotations

import numpy as np

from ndfshade_core.analysis.albedo import specular_albedo
from ndfshade_core.imageio import encode_png8, encode_png16
from ndfshade_core.material import Material
from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.ndf.disk import view_direction
from ndfshade_core.ndf.presets import PRESETS
from ndfshade_core.ndf.projection import pixel_centres
from ndfshade_core.options import RenderOptions
from ndfshade_core.render.raster import rasterize
from ndfshade_core.scene import Light, MeshSpec, Scene

TWO_LIGHTS = (
    Light(vector=(1.0, 1.0, 1.0), intensity=2.0),
    Light(type="point", vector=(-3.0, 1.0, 3.0), color=(0.9, 0.8, 1.0), intensity=1.5),
)


def anisotropic_material(**fields) -> Material:
    """A tinted-metal GGX lobe stretched along t (anisotropic, so tangents matter)."""
    values = dict(ka=(0.01, 0.01, 0.02), kd=(0.3, 0.2, 0.1), ks=(1.0, 1.0, 1.0), f0=(1.0, 0.57, 0.57))
    values.update(fields)
    return Material(ndf_image=encode_png16(PRESETS["ggx"](96, 0.35, 0.12)), **values)


def asymmetric_material(**fields) -> Material:
    """The GGX lobe of `anisotropic_material` skewed by (1 + 0.5x + 0.35y): mirror-symmetric
    in neither x nor y, so a flipped row or column, or b = t × n, changes the image."""
    x, y = pixel_centres(96, 96)
    ndf = PRESETS["ggx"](96, 0.35, 0.12) * (1.0 + 0.5 * x + 0.35 * y)[..., None]
    # f0 from a metal's red to a dielectric's blue: Fresnel's shape shows in every channel
    values = dict(ka=(0.01, 0.01, 0.02), kd=(0.3, 0.2, 0.1), ks=(1.0, 1.0, 1.0), f0=(0.95, 0.6, 0.04))
    values.update(fields)
    return Material(ndf_image=encode_png16(ndf), **values)


RELATIVE_PERCENTILE = 99.5


def linear_relative_error(image: np.ndarray, expected: np.ndarray) -> float:
    """The 99.5th percentile over common pixels of |a − b| / max(|b|, 1e-3 · max b), linear RGB.

    Unlike PSNR of display values it sees the highlight cores above 1 and the dim pixels
    alike; float32 GL against the float64 method stays near 1e-5. The percentile leaves
    out the few pixels on a light's terminator (n·l ≈ EPSILON) or the silhouette where,
    without G, S is ill-conditioned (1 % from float32 positions alone); every term of the
    model changes far more pixels than that.
    """
    both = common_coverage(image, expected)
    a = np.asarray(image, np.float64)[both, :3]
    b = np.asarray(expected, np.float64)[both, :3]
    return float(np.percentile(np.abs(a - b) / np.maximum(np.abs(b), 1e-3 * b.max()), RELATIVE_PERCENTILE))


def isotropic_material(**fields) -> Material:
    """A round Beckmann lobe: `ndf.symmetry.is_isotropic` holds, so no tangents are needed."""
    return Material(ndf_image=encode_png16(PRESETS["beckmann"](96, 0.25)), kd=(0.2, 0.25, 0.3), **fields)


def checker_png(size: int = 8) -> bytes:
    """An sRGB 8-bit checkerboard for the diffuse texture path."""
    i, j = np.mgrid[0:size, 0:size]
    board = np.where(((i + j) % 2 == 0)[..., None], [230, 120, 40], [40, 90, 200]).astype(np.uint8)
    return encode_png8(board)


def sphere_scene(size: int = 64, subdivisions: int = 3, lights=TWO_LIGHTS, **fields) -> Scene:
    """A unit icosphere seen from +z."""
    return Scene(
        mesh=MeshSpec(parameters=(("subdivisions", subdivisions),)),
        lights=tuple(lights),
        width=size,
        height=size,
        **fields,
    )


def common_coverage(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pixels both images cover (silhouette pixels may differ by GL's fixed-point edges)."""
    return (a[..., 3] > 0) & (b[..., 3] > 0)


def furnace_albedo(scene: Scene, material: Material) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(coverage mask, θv in degrees, specular albedo A(θv)) of a white-furnace scene's covered pixels:
    the ray-cast view angle of each and `analysis.albedo` (an independent quadrature over the NDF's
    disk) interpolated from whole degrees, what E = 1 with kd = 0, G = F = 1 must render."""
    mesh = build_mesh(scene.mesh)
    gbuffer = rasterize(mesh.vertices, mesh.faces, scene.camera, scene.width, scene.height)
    position = gbuffer.interpolate(mesh.faces, mesh.vertices)
    normal = position / np.linalg.norm(position, axis=1, keepdims=True)
    view = np.asarray(scene.camera.eye) - position
    view /= np.linalg.norm(view, axis=1, keepdims=True)
    theta = np.degrees(np.arccos(np.clip(np.sum(normal * view, axis=1), -1.0, 1.0)))
    angles = np.arange(0.0, 90.0)
    terms = RenderOptions().terms(material)
    albedo = [
        specular_albedo(material.normalized_ndf().data, view_direction(a), np.ones(3), np.ones(3), terms)[0]
        for a in angles
    ]
    return gbuffer.coverage, theta, np.interp(theta, angles, albedo)
