"""The GL tiers `ndf`, `vertex`, `pixel`: pyrender on headless EGL with the shared GLSL.

`render_gl` returns what every renderer returns (float32 H×W×4, linear RGB + coverage, row 0
at the top, background where coverage is 0). Each thread keeps one warm `GLRenderer` for the
life of the process (`gl_context`: deleting a renderer breaks every other one), with small
caches of uploaded meshes, NDF and diffuse textures and linked programs, so repeated renders
only set uniforms, draw and read back.
"""

from __future__ import annotations

import hashlib
import os
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Callable, Hashable, TypeVar, cast

from .gl_context import make_current  # sets PYOPENGL_PLATFORM before OpenGL is imported

# isort: split

import numpy as np
import pyrender
from pyrender.constants import RenderFlags

from ..environment.lighting import Environment, resolve_environment
from ..environment.mapping import rotate_about_y
from ..environment.prefilter import blurred_background_lod
from ..environment.sampling import ndf_samples
from ..material import Material
from ..mesh.build import build_mesh
from ..mesh.data import MeshData
from ..options import RenderOptions
from ..scene import Light, Scene
from .camera import clip_planes, projection_matrix, view_matrix
from .env_prefiltered import directional_table, map_lobes, texel_tangents
from .gl_environment import BackgroundPass, EnvironmentTextures, upload_directional, upload_environment, upload_samples
from .gl_prefilter import PrefilterPass
from .gl_programs import FrameUniforms, NDFProgramCache
from .gl_resources import (
    build_gl_mesh,
    delete_texture,
    is_closed_outward,
    may_cull,
    upload_diffuse,
    upload_masking_table,
    upload_ndf,
)
from .gl_target import FloatTargetRenderer
from .shaders import ShaderVariant, select_variant

MESH_CACHE_SIZE = 4
TEXTURE_CACHE_SIZE = 8
ENVIRONMENT_CACHE_SIZE = 3
RENDER_FLAGS = RenderFlags.OFFSCREEN  # culling is per mesh: `gl_resources.may_cull`
K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


def render_gl(
    scene: Scene,
    material: Material,
    options: RenderOptions,
    mesh: MeshData | None = None,
    environment: Environment | None = None,
) -> np.ndarray:
    """Render in tier ndf, vertex or pixel with this thread's warm renderer.

    `environment` is `scene.environment` resolved (`environment.lighting.resolve_environment`,
    done here when not given).
    """
    if scene.environment is not None and environment is None:
        environment = resolve_environment(scene.environment)
    return warm_renderer().render(
        scene, material, options, build_mesh(scene.mesh) if mesh is None else mesh, environment
    )


def warm_renderer() -> "GLRenderer":
    """This thread's renderer, created on first use and kept for the life of the process."""
    renderer = getattr(_local, "renderer", None)
    if renderer is None or renderer.pid != os.getpid():
        renderer = _local.renderer = GLRenderer()
        _KEPT_ALIVE.append(renderer)
    return renderer


_local = threading.local()
# Renderers of finished threads are kept too: pyrender.Renderer.__del__ deletes its GL objects
# in whatever context is current when the garbage collector runs, and object names are
# per context, so collecting a dead thread's renderer could delete another thread's VAOs.
_KEPT_ALIVE: list["GLRenderer"] = []


class LRU(OrderedDict[Hashable, V]):
    """A small least-recently-used map that calls `evict(value)` on what it drops."""

    def __init__(self, size: int, evict: Callable[[V], None]) -> None:
        super().__init__()
        self.size, self.evict = size, evict

    def get_or_make(self, key: K, make: Callable[[], V]) -> V:
        if key in self:
            self.move_to_end(key)
            return self[key]
        while len(self) >= self.size:
            _, value = self.popitem(last=False)
            self.evict(value)
        value = self[key] = make()
        return value


@dataclass
class _MeshEntry:
    mesh: MeshData  # kept so its id() stays unique while cached
    node: pyrender.Node
    centre: np.ndarray
    radius: float
    closed_outward: bool


AzimuthTable = tuple[tuple[float, ...], ...]
PolarTable = tuple[float, ...]
"""`Material.masking_table`'s two shapes: the variant's MASKING_BY_AZIMUTH says which one it is."""


def _present(value: V | None, what: str) -> V:
    """`value`, which the shader variant reads and so the material must have."""
    if value is None:
        raise RuntimeError(f"the shader variant reads {what} that the material does not have")
    return value


def _delete_pair(textures: tuple[int, int]) -> None:
    for texture in textures:
        delete_texture(texture)


class GLRenderer:
    """One EGL context's pyrender renderer with the NDF programs and resource caches."""

    def __init__(self) -> None:
        make_current()
        self.pid = os.getpid()
        self.programs = NDFProgramCache()
        self.renderer = FloatTargetRenderer(1, 1)
        self.renderer._program_cache = self.programs
        self.scene = pyrender.Scene(bg_color=np.zeros(4), ambient_light=np.zeros(3))
        self.camera_node = self.scene.add(pyrender.PerspectiveCamera(yfov=0.5, znear=0.1, zfar=10.0))
        self.meshes: LRU[_MeshEntry] = LRU(MESH_CACHE_SIZE, lambda entry: self.scene.remove_node(entry.node))
        self.ndf_textures: LRU[tuple[int, float]] = LRU(TEXTURE_CACHE_SIZE, lambda item: delete_texture(item[0]))
        self.diffuse_textures: LRU[int] = LRU(TEXTURE_CACHE_SIZE, delete_texture)
        self.environments: LRU[EnvironmentTextures] = LRU(ENVIRONMENT_CACHE_SIZE, lambda textures: textures.delete())
        self.env_samples: LRU[int] = LRU(TEXTURE_CACHE_SIZE, delete_texture)
        self.env_prefiltered: LRU[tuple[int, int]] = LRU(TEXTURE_CACHE_SIZE, _delete_pair)
        self.masking_tables: LRU[int] = LRU(TEXTURE_CACHE_SIZE, delete_texture)
        self._background: BackgroundPass | None = None
        self._prefilter: PrefilterPass | None = None
        self._digests: dict[int, tuple[MeshData, str]] = {}

    def render(
        self,
        scene: Scene,
        material: Material,
        options: RenderOptions,
        mesh: MeshData,
        environment: Environment | None = None,
    ) -> np.ndarray:
        """Float32 H×W×4 image of `mesh` with `material` under `scene`'s camera, lights and environment."""
        make_current()
        env_textures, env_key = None, None
        if environment is not None:
            radiance = np.ascontiguousarray(environment.radiance, dtype=np.float32)
            key = env_key = (radiance.shape, hashlib.blake2b(radiance.tobytes(), digest_size=16).hexdigest())
            env_textures = self.environments.get_or_make(key, lambda: upload_environment(radiance))
        selection = select_variant(scene, material, options, mesh)
        variant = selection.variant
        entry = self._mesh_entry(mesh, variant, material.tangent_axis)
        for cached in self.meshes.values():
            cached.node.mesh.is_visible = cached is entry
        cull = may_cull(entry.closed_outward, np.asarray(scene.camera.eye), entry.centre, entry.radius)
        for primitive in entry.node.mesh.primitives:
            primitive.material.doubleSided = not cull
        self.programs.variant = variant
        frame = self.programs.frame = self._frame_uniforms(scene, material, variant, entry, selection.lights)
        if variant.environment and environment is not None:  # else the program's bind says what is missing
            frame.environment = env_textures
            frame.env_rotation_deg, frame.env_intensity = environment.rotation_deg, environment.intensity
        if variant.env_samples:
            count = variant.env_samples
            ndf_key = (material.ndf_image, material.ndf_encoding, material.ndf_normalize, count)
            frame.env_samples = self.env_samples.get_or_make(
                ndf_key, lambda: upload_samples(ndf_samples(material.normalized_ndf().data, count))
            )
        if variant.env_prefiltered and environment is not None and env_key is not None and env_textures is not None:
            frame.env_prefiltered = self._prefiltered(material, options, variant, environment, env_key, env_textures)
        self.renderer.viewport_width, self.renderer.viewport_height = scene.width, scene.height
        try:
            image = self.renderer.render(self.scene, RENDER_FLAGS)
        finally:
            self.programs.variant = self.programs.frame = None
        empty = image[..., 3] == 0
        if environment is not None and env_textures is not None and environment.background != "colour":
            image[empty, :3] = self._background_image(scene, environment, frame, env_textures)[empty]
        else:
            image[empty, :3] = scene.background
        return image

    def _prefiltered(
        self,
        material: Material,
        options: RenderOptions,
        variant: ShaderVariant,
        environment: Environment,
        env_key: tuple,
        textures: EnvironmentTextures,
    ) -> tuple[int, int]:
        """The (M, D) textures of `render.env_prefiltered` for this NDF, environment and terms, cached.

        An anisotropic lobe is laid out by the tangent axis in the environment's frame, so M
        depends on the turn there; D on the terms (G, masking, S convention, tier) but not E.
        """
        axis = None
        if variant.anisotropic:
            axis = tuple(rotate_about_y(np.asarray(material.tangent_axis, dtype=np.float64), -environment.rotation_deg))
        terms = options.terms(material)
        key = (
            material.ndf_image,
            material.ndf_encoding,
            material.ndf_normalize,
            env_key,
            axis,
            variant.anisotropic,
            terms,
        )

        def build() -> tuple[int, int]:
            ndf = material.normalized_ndf().data
            width, lobes = map_lobes(ndf)
            if self._prefilter is None:
                self._prefilter = PrefilterPass()
            mean = self._prefilter.build(
                textures.map,
                textures.texel_solid_angle,
                lobes,
                texel_tangents(width, None if axis is None else np.asarray(axis)),
            )
            return mean, upload_directional(directional_table(ndf, terms, variant.anisotropic))

        return self.env_prefiltered.get_or_make(key, build)

    def _background_image(
        self, scene: Scene, environment: Environment, frame: FrameUniforms, textures: EnvironmentTextures
    ) -> np.ndarray:
        """What the environment shows behind the mesh: the map itself, or a blurred mip level of it."""
        if self._background is None:
            self._background = BackgroundPass()
        lod = (
            0.0
            if environment.background == "environment"
            else min(blurred_background_lod(textures.width), textures.max_lod)
        )
        return self._background.run(
            scene.width,
            scene.height,
            frame.view_projection,
            frame.eye,
            textures,
            environment.rotation_deg,
            environment.intensity,
            lod,
        )

    def _mesh_entry(self, mesh: MeshData, variant: ShaderVariant, axis: tuple[float, float, float]) -> _MeshEntry:
        attributes = variant.attributes
        key = (self._mesh_key(mesh), attributes, axis if "tangent" in attributes else None)

        def make() -> _MeshEntry:
            node = self.scene.add(build_gl_mesh(mesh, attributes, axis))
            centre, radius = mesh.bounding_sphere
            return _MeshEntry(mesh, node, centre, radius, is_closed_outward(mesh))

        return self.meshes.get_or_make(key, make)

    def _frame_uniforms(
        self, scene: Scene, material: Material, variant: ShaderVariant, entry: _MeshEntry, kept: tuple[int, ...]
    ) -> FrameUniforms:
        camera = scene.camera
        near, far = clip_planes(camera, entry.centre, entry.radius)
        view_projection = projection_matrix(camera, scene.width / scene.height, near, far) @ view_matrix(camera)
        lights = [scene.lights[i] for i in kept if i < len(scene.lights)]
        if not lights:  # an environment alone: the one placeholder light is dark
            lights = [Light(intensity=0.0)]
        light_vectors = np.zeros((len(lights), 4))
        for row, light in zip(light_vectors, lights):
            vector = np.asarray(light.vector, dtype=np.float64)
            row[:3], row[3] = (vector / np.linalg.norm(vector), 0.0) if light.type == "directional" else (vector, 1.0)
        ndf_texture, peak = None, 0.0
        if variant.specular:
            ndf_key = (material.ndf_image, material.ndf_encoding, material.ndf_normalize)
            ndf_texture, peak = self.ndf_textures.get_or_make(ndf_key, lambda: upload_ndf(material.normalized_ndf()))
        diffuse = None
        if variant.diffuse_texture:
            diffuse = self.diffuse_textures.get_or_make(
                material.diffuse_texture,
                lambda: upload_diffuse(_present(material.diffuse_texture_linear(), "a diffuse texture")),
            )
        masking, masking_texture = None, None
        if variant.masking_by_azimuth:
            ndf_key = (material.ndf_image, material.ndf_encoding, material.ndf_normalize)
            masking_texture = self.masking_tables.get_or_make(
                ndf_key, lambda: upload_masking_table(cast(AzimuthTable, material.masking_table()))
            )
        elif variant.ndf_masking:
            masking = cast(PolarTable, material.masking_table())
        axis = np.asarray(material.tangent_axis, dtype=np.float64)
        return FrameUniforms(
            view_projection=view_projection,
            eye=np.asarray(camera.eye, dtype=np.float64),
            light_vectors=light_vectors,
            light_radiance=np.array([light.radiance for light in lights]),
            ka=np.asarray(material.ka),
            kd=np.asarray(material.kd),
            ks=np.asarray(material.ks),
            f0=np.asarray(material.f0),
            tangent_axis=axis / np.linalg.norm(axis),
            ndf_texture=ndf_texture,
            ndf_peak=peak,
            diffuse_texture=diffuse,
            masking=masking,
            masking_texture=masking_texture,
        )

    def _mesh_key(self, mesh: MeshData) -> str:
        """`mesh_digest`, remembered for the last few mesh objects (kept alive so ids stay unique)."""
        cached = self._digests.get(id(mesh))
        if cached is not None and cached[0] is mesh:
            return cached[1]
        digest = mesh_digest(mesh)
        if len(self._digests) >= MESH_CACHE_SIZE * 4:
            self._digests.pop(next(iter(self._digests)))
        self._digests[id(mesh)] = (mesh, digest)
        return digest


def mesh_digest(mesh: MeshData) -> str:
    """Content digest of a mesh, so a rebuilt but identical mesh reuses its GPU buffers."""
    digest = hashlib.blake2b(digest_size=16)
    for array in (mesh.vertices, mesh.faces, mesh.normals, mesh.uvs):
        if array is not None:
            digest.update(str(array.shape).encode())
            digest.update(np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()
