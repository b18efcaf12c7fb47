"""The work a render worker process does: thumbnails, float renders, mesh ingest and packing.

These run only inside worker processes (see `workers`), so the server process never imports
pyrender or trimesh and untrusted mesh bytes are parsed where a crash costs one job, not the
server. Arguments and results are plain JSON-like values and bytes.
"""

from __future__ import annotations

import time
from typing import Any, Callable


def warm_up() -> None:
    """Import the heavy modules and create this process's one GL renderer, kept for its life."""
    import trimesh  # noqa: F401

    import ndfshade_core.mesh  # noqa: F401
    from ndfshade_core.render.gl import warm_renderer

    warm_renderer()


def thumbnail(material: dict, size: int, mesh: str, tier: str, max_pixels: int) -> bytes:
    """PNG bytes of the material on a builtin mesh, `size`² pixels, rendered in `tier`."""
    from ndfshade_core.material import parse_material

    parsed = parse_material(material, max_pixels=max_pixels)
    try:
        from ndfshade_core.thumbnails import render_thumbnail
    except ModuleNotFoundError:  # TEMPORARY until the GL helper's thumbnails module lands
        return _fallback_thumbnail(parsed, size, mesh, tier)
    return render_thumbnail(parsed, size, mesh, tier)


def _fallback_thumbnail(material: Any, size: int, mesh: str, tier: str) -> bytes:
    from ndfshade_core.colour import to_png8
    from ndfshade_core.imageio import encode_png8
    from ndfshade_core.render import RenderOptions
    from ndfshade_core.render import render as render_scene
    from ndfshade_core.scene import MeshSpec, Scene

    scene = Scene(mesh=MeshSpec(builtin=mesh, parameters=()), width=size, height=size)
    image = render_scene(scene, material, RenderOptions(tier=tier))
    return encode_png8(to_png8(image[..., :3], scene.exposure))


def render(scene: dict, material: dict, tier: str, clamp_s: bool, vertex_ndf_coords: bool,
           max_pixels: int, mesh_file: dict | None = None) -> dict:
    """A float32 H×W×4 render: ``{"width", "height", "render_ms", "pixels": bytes}``.

    `mesh_file` (``{"file_type", "data", "max_bytes", "max_triangles"}``) supplies the
    uploaded mesh a scene names by id.
    """
    import numpy as np

    from ndfshade_core.material import parse_material
    from ndfshade_core.render import RenderOptions
    from ndfshade_core.render import render as render_scene
    from ndfshade_core.scene import parse_scene

    parsed_scene = parse_scene(scene)
    parsed_material = parse_material(material, max_pixels=max_pixels)
    options = RenderOptions(tier=tier, clamp_s=clamp_s, vertex_ndf_coords=vertex_ndf_coords)
    mesh = None if mesh_file is None else _uploaded_mesh(mesh_file)
    began = time.perf_counter()
    image = render_scene(parsed_scene, parsed_material, options, mesh=mesh)
    elapsed_ms = (time.perf_counter() - began) * 1000.0
    pixels = np.ascontiguousarray(image, dtype="<f4")
    return {"width": int(pixels.shape[1]), "height": int(pixels.shape[0]), "render_ms": round(elapsed_ms, 3),
            "pixels": pixels.tobytes()}


def ingest_mesh(mesh_file: dict) -> dict:
    """Validate an uploaded mesh file: ``{"id", "vertex_count", "face_count"}``."""
    from ndfshade_core.mesh import mesh_id

    mesh = _uploaded_mesh(mesh_file)
    return {"id": mesh_id(mesh_file["data"], mesh_file["file_type"]), "vertex_count": int(len(mesh.vertices)),
            "face_count": int(len(mesh.faces))}


def pack_uploaded(mesh_file: dict, attributes: list[str], tangent_axis: list[float]) -> bytes:
    """Packed buffers (COMMON wire format) of an uploaded mesh."""
    from ndfshade_core.mesh import pack_mesh

    return pack_mesh(_uploaded_mesh(mesh_file), tuple(attributes), tangent_axis=tuple(tangent_axis))


def pack_builtin(mesh: dict, attributes: list[str], tangent_axis: list[float]) -> bytes:
    """Packed buffers of a builtin mesh; `mesh` is scene JSON's ``{"builtin": name, ...params}``."""
    from ndfshade_core.mesh import pack_mesh
    from ndfshade_core.scene import parse_scene

    built = parse_scene({"mesh": mesh}).mesh.build()
    return pack_mesh(built, tuple(attributes), tangent_axis=tuple(tangent_axis))


def _uploaded_mesh(mesh_file: dict) -> Any:
    """The MeshData of an upload under the server's limits, parsed once per worker (LRU by content id)."""
    from ndfshade_core.mesh import MeshLimits, load_mesh_cached

    limits = MeshLimits(max_bytes=mesh_file["max_bytes"], max_triangles=mesh_file["max_triangles"])
    return load_mesh_cached(mesh_file["data"], mesh_file["file_type"], limits)


JOBS: dict[str, Callable[..., Any]] = {
    "thumbnail": thumbnail,
    "render": render,
    "ingest_mesh": ingest_mesh,
    "pack_uploaded": pack_uploaded,
    "pack_builtin": pack_builtin,
}
