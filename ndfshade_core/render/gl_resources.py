"""GPU resources for the GL tiers: float textures and meshes holding only the attributes read.

The NDF goes up as p / peak in RGBA32F (linear filtering of float32 is core on desktop GL),
so the same texels would also fit a half-float texture (tests/core/test_ndf_normalize.py: a single texel of a 512²
image normalizes to 65536 > 65504); the shader multiplies by the peak uniform. Textures are
uploaded row 0 first, LINEAR, no mipmaps: the filtering `ndf.sample_bilinear` and the
reference's diffuse lookup reproduce.
"""

from __future__ import annotations

from . import gl_context  # noqa: F401  (selects EGL before OpenGL is first imported)

# isort: split

import numpy as np
import pyrender
from OpenGL import GL

from ..mesh.data import MeshData
from ..mesh.frame import uv_tangents
from ..ndf import NormalizedNDF

SMALLEST_PEAK = 1e-30


def upload_texture(rgb: np.ndarray, wrap: int) -> int:
    """An RGBA32F texture of H×W×3 values, row 0 first, LINEAR, no mipmaps."""
    height, width = rgb.shape[:2]
    texels = np.ones((height, width, 4), dtype=np.float32)
    texels[..., :3] = rgb
    texture = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, texture)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA32F, width, height, 0, GL.GL_RGBA, GL.GL_FLOAT, texels)
    for parameter, value in (
        (GL.GL_TEXTURE_MIN_FILTER, GL.GL_LINEAR),
        (GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR),
        (GL.GL_TEXTURE_WRAP_S, wrap),
        (GL.GL_TEXTURE_WRAP_T, wrap),
        (GL.GL_TEXTURE_BASE_LEVEL, 0),
        (GL.GL_TEXTURE_MAX_LEVEL, 0),
    ):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, parameter, value)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return texture


def upload_ndf(ndf: NormalizedNDF) -> tuple[int, float]:
    """The NDF texture (texels p / peak, clamped to edge) and its peak."""
    peak = max(ndf.peak, SMALLEST_PEAK)
    return upload_texture(ndf.data / peak, GL.GL_CLAMP_TO_EDGE), peak


def upload_diffuse(linear_rgb: np.ndarray) -> int:
    """The diffuse texture (linear RGB, repeat wrap)."""
    return upload_texture(linear_rgb, GL.GL_REPEAT)


def upload_masking_table(table: tuple[tuple[float, ...], ...]) -> int:
    """The G1 table by azimuth (`shading.ndf_masking`) as an R32F texture: row i θ = i°, column j
    φ = 360° j / width; NEAREST, since the shader interpolates from `texelFetch`es itself."""
    texels = np.ascontiguousarray(table, dtype=np.float32)
    texture = GL.glGenTextures(1)
    GL.glBindTexture(GL.GL_TEXTURE_2D, texture)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 4)
    GL.glTexImage2D(
        GL.GL_TEXTURE_2D, 0, GL.GL_R32F, texels.shape[1], texels.shape[0], 0, GL.GL_RED, GL.GL_FLOAT, texels
    )
    for parameter, value in (
        (GL.GL_TEXTURE_MIN_FILTER, GL.GL_NEAREST),
        (GL.GL_TEXTURE_MAG_FILTER, GL.GL_NEAREST),
        (GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE),
        (GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE),
        (GL.GL_TEXTURE_BASE_LEVEL, 0),
        (GL.GL_TEXTURE_MAX_LEVEL, 0),
    ):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, parameter, value)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return texture


def delete_texture(texture: int) -> None:
    """Free a texture made here."""
    GL.glDeleteTextures([texture])


def build_gl_mesh(
    mesh: MeshData, attributes: tuple[str, ...], tangent_axis: tuple[float, float, float]
) -> pyrender.Mesh:
    """A pyrender mesh with exactly `attributes` (position, normal, tangent, uv) in float32.

    Tangents are `frame.uv_tangents` (with the material's axis as fallback), sent as pyrender's
    vec4 with w = 1; the shader reads xyz. Starts double-sided (no culling); see `may_cull`.
    """
    tangents = texcoords = None
    if "tangent" in attributes:
        t = uv_tangents(mesh.vertices, mesh.faces, mesh.normals, mesh.uvs, np.asarray(tangent_axis, dtype=np.float64))
        tangents = np.concatenate([t, np.ones((len(t), 1))], axis=1).astype(np.float32)
    if "uv" in attributes:
        if mesh.uvs is None:
            raise ValueError("this shader variant reads UVs but the mesh has none")
        texcoords = mesh.uvs.astype(np.float32)
    primitive = pyrender.Primitive(
        positions=mesh.vertices.astype(np.float32),
        normals=mesh.normals.astype(np.float32),
        tangents=tangents,
        texcoord_0=texcoords,
        indices=mesh.faces.astype(np.uint32),
        material=pyrender.MetallicRoughnessMaterial(doubleSided=True),
        mode=pyrender.constants.GLTF.TRIANGLES,
    )
    return pyrender.Mesh(primitives=[primitive])


def is_closed_outward(mesh: MeshData) -> bool:
    """True for a closed, consistently wound, outward-facing triangle mesh.

    Every directed edge a→b occurs exactly once and its reverse b→a occurs too (watertight
    and consistently wound), and the signed volume is positive (counter-clockwise seen
    from outside, GL's front face).
    """
    faces = mesh.faces
    if len(faces) == 0:
        return False
    count = np.int64(len(mesh.vertices))
    edges = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2).astype(np.int64)
    forward = edges[:, 0] * count + edges[:, 1]
    if len(np.unique(forward)) != len(forward):
        return False
    if not np.all(np.isin(edges[:, 1] * count + edges[:, 0], forward)):
        return False
    v0, v1, v2 = (mesh.vertices[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->", v0, np.cross(v1, v2))) > 0.0


def may_cull(closed_outward: bool, eye: np.ndarray, centre: np.ndarray, radius: float) -> bool:
    """Whether culling back faces leaves the image unchanged: for a closed outward mesh seen
    from outside its bounding sphere, the nearest surface along every ray faces the eye, so
    the reference's no-culling image equals the culled one (and saves the hidden half)."""
    return closed_outward and float(np.linalg.norm(np.asarray(eye, dtype=np.float64) - centre)) > radius
