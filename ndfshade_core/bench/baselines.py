"""GL baselines for `ndfshade bench`, measured on the same mesh, resolution and machine.

* pyrender's default shader ("an ordinary lit mesh") into the tiers' own single-sample
  float target with float read-back: the like-for-like baseline of the vertex-tier target;
* the same shader as pyrender ships it (4× MSAA RGBA8 target, byte read-back), for context;
* an unlit draw that fetches the NDF texture once per pixel into the same float target:
  the floor under the ndf tier.
All cull back faces exactly when the tiers do (`gl_resources.may_cull`), like for like.
Each owns its pyrender scene and mesh (a mesh is bound to one renderer), in this thread's
context; the shipped renderer has its own context and is never deleted (`render.gl_context`).
"""

from __future__ import annotations

from typing import Any

from ..render import gl_context  # noqa: F401  (selects EGL before OpenGL is first imported)

# isort: split

import numpy as np
import pyrender
from OpenGL import GL
from pyrender.constants import RenderFlags
from pyrender.shader_program import ShaderProgramCache

from ..render.camera import clip_planes, projection_matrix, view_matrix
from ..render.camera import pose as camera_pose
from ..render.gl_context import make_current
from ..render.gl_program import link_program, uniform_location
from ..render.gl_programs import NDF_TEXTURE_UNIT
from ..render.gl_resources import is_closed_outward, may_cull, upload_ndf
from ..render.gl_target import FloatTargetRenderer
from .scenes import BenchScene

UNLIT_VERTEX = """#version 300 es
precision highp float;
layout(location = 0) in vec3 position;
layout(location = NORMAL_LOC) in vec3 normal;
uniform mat4 u_view_projection;
out vec2 v_st;
void main() {
    v_st = normal.xy * 0.5 + 0.5;
    gl_Position = u_view_projection * vec4(position, 1.0);
}
"""
UNLIT_FRAGMENT = """#version 300 es
precision highp float;
precision highp sampler2D;
uniform sampler2D u_ndf;
in vec2 v_st;
out vec4 fragColor;
void main() {
    fragColor = vec4(textureLod(u_ndf, v_st, 0.0).rgb, 1.0);
}
"""
_SHIPPED: list[pyrender.OffscreenRenderer] = []  # kept alive: deleting one breaks every context


def pyrender_scene(case: BenchScene) -> pyrender.Scene:
    """The case as an ordinary pyrender scene: its mesh, camera and directional lights."""
    mesh, camera = case.mesh, case.scene.camera
    centre, radius = mesh.bounding_sphere
    cull = may_cull(is_closed_outward(mesh), np.asarray(camera.eye), centre, radius)
    primitive = pyrender.Primitive(
        positions=mesh.vertices.astype(np.float32),
        normals=mesh.normals.astype(np.float32),
        indices=mesh.faces.astype(np.uint32),
        mode=pyrender.constants.GLTF.TRIANGLES,
        material=pyrender.MetallicRoughnessMaterial(doubleSided=not cull),
    )
    near, far = clip_planes(camera, centre, radius)
    scene = pyrender.Scene(bg_color=np.zeros(4), ambient_light=np.full(3, 0.02))
    scene.add(pyrender.Mesh(primitives=[primitive]))
    scene.add(
        pyrender.PerspectiveCamera(
            yfov=np.radians(camera.yfov_deg), znear=near, zfar=far, aspectRatio=case.scene.width / case.scene.height
        ),
        pose=camera_pose(camera),
    )
    for light in case.scene.lights:
        pose = np.eye(4)
        direction = np.asarray(light.vector, dtype=np.float64)  # towards the light; pyrender shines along −z
        pose[:3, :3] = _frame_with_z(direction / np.linalg.norm(direction))
        scene.add(pyrender.DirectionalLight(color=light.color, intensity=light.intensity), pose=pose)
    return scene


def _frame_with_z(z: np.ndarray) -> np.ndarray:
    helper = np.eye(3)[np.argmin(np.abs(z))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


class DefaultShaderFloat:
    """pyrender's default lit shader into the single-sample float target."""

    def __init__(self, case: BenchScene) -> None:
        make_current()
        self.scene = pyrender_scene(case)
        self.renderer = FloatTargetRenderer(case.scene.width, case.scene.height)

    def __call__(self) -> np.ndarray:
        make_current()
        return self.renderer.render(self.scene, RenderFlags.OFFSCREEN)


class DefaultShaderShipped:
    """pyrender's default lit shader exactly as shipped: OffscreenRenderer, 4× MSAA, RGBA8."""

    def __init__(self, case: BenchScene) -> None:
        self.scene = pyrender_scene(case)
        self.renderer = pyrender.OffscreenRenderer(case.scene.width, case.scene.height)
        _SHIPPED.append(self.renderer)

    def __call__(self) -> np.ndarray:
        return self.renderer.render(self.scene)[0]


class UnlitTextureDraw:
    """The floor: transform, one NDF texture fetch per pixel, write; same target and read-back."""

    def __init__(self, case: BenchScene) -> None:
        make_current()
        self.scene = pyrender_scene(case)
        self.renderer = FloatTargetRenderer(case.scene.width, case.scene.height)
        camera, mesh = case.scene.camera, case.mesh
        near, far = clip_planes(camera, *mesh.bounding_sphere)
        aspect = case.scene.width / case.scene.height
        view_projection = projection_matrix(camera, aspect, near, far) @ view_matrix(camera)
        texture, _ = upload_ndf(case.material.normalized_ndf())
        self.renderer._program_cache = _UnlitCache(view_projection, texture)

    def __call__(self) -> np.ndarray:
        make_current()
        return self.renderer.render(self.scene, RenderFlags.OFFSCREEN)


class _UnlitCache(ShaderProgramCache):
    """Answers pyrender's lit pass with the unlit program (pyrender's program protocol)."""

    def __init__(self, view_projection: np.ndarray, texture: int) -> None:
        super().__init__()
        self.view_projection = np.ascontiguousarray(view_projection, dtype=np.float32)
        self.texture = texture
        self.program_id: int | None = None

    def get_program(
        self,
        vertex_shader: str,
        fragment_shader: str,
        geometry_shader: str | None = None,
        defines: dict[str, str] | None = None,
    ) -> Any:
        if vertex_shader != "mesh.vert":
            return super().get_program(vertex_shader, fragment_shader, geometry_shader, defines)
        if self.program_id is None:
            source = UNLIT_VERTEX.replace("NORMAL_LOC", str(int((defines or {})["NORMAL_LOC"])))
            self.program_id = link_program(source, UNLIT_FRAGMENT)
            self.locations = {name: uniform_location(self.program_id, name) for name in ("u_view_projection", "u_ndf")}
        return self

    def _in_context(self) -> bool:
        return self.program_id is not None

    def _bind(self) -> None:
        GL.glUseProgram(self.program_id)
        GL.glUniformMatrix4fv(self.locations["u_view_projection"], 1, GL.GL_TRUE, self.view_projection)
        GL.glActiveTexture(GL.GL_TEXTURE0 + NDF_TEXTURE_UNIT)
        GL.glBindTexture(GL.GL_TEXTURE_2D, self.texture)
        GL.glUniform1i(self.locations["u_ndf"], NDF_TEXTURE_UNIT)
        GL.glActiveTexture(GL.GL_TEXTURE0)

    def _unbind(self) -> None:
        GL.glUseProgram(0)

    def set_uniform(self, name: str, value: object, unsigned: bool = False) -> None:
        """pyrender's uniforms do not apply to the unlit program."""
