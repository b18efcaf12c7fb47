"""Our scene as a Mitsuba 3 scene description (a `load_dict` dictionary), file by file.

* The mesh is written as binary PLY (positions, the mesh's own normals, UVs), so Mitsuba
  interpolates exactly the normals the reference does.
* The material is the `ndfshade` BSDF (`bsdf`) reading a material JSON file; ambient ka is the
  surface's emission (an `area` emitter of radiance ka): added once where the eye (or a path)
  meets the surface, as the model adds it once per shaded point.
* A directional light is a `directional` emitter whose irradiance is Li (the model's
  Li (n·l) is irradiance). A point light is a `point` emitter: Mitsuba's falls off as 1/r², the
  model's does not, so its intensity is Li r² at the distance r from the light to the mesh's centre
  (exact there, approximate elsewhere).
* The environment is an `envmap` whose bitmap is our bilinear E resampled onto Mitsuba's grid:
  Mitsuba's rows lie at v = i/(H'−1) (ours at texel centres), so 2H + 1 rows at v = i/(2H) carry E
  exactly (the odd rows are our texel centres, the even ones their midpoints, where E is the mean
  of the two: linear between both ways); its columns are ours with u shifted by ½, which turning
  the map by 180° about +Y undoes; our rotation α is then added (`environment.mapping`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..environment.lighting import Environment, bilinear_uv
from ..material import Material
from ..mesh.data import MeshData
from ..options import RenderOptions
from ..scene import Light, Scene
from .bsdf import PLUGIN

MESH_FILE, MATERIAL_FILE = "mesh.ply", "material.json"


def write_ply(path: Path, mesh: MeshData) -> None:
    """Binary little-endian PLY: float x y z nx ny nz (u v), int triangles."""
    columns = [mesh.vertices, mesh.normals] + ([mesh.uvs] if mesh.uvs is not None else [])
    names = ["x", "y", "z", "nx", "ny", "nz"] + (["u", "v"] if mesh.uvs is not None else [])
    header = [
        "ply",
        "format binary_little_endian 1.0",
        f"element vertex {len(mesh.vertices)}",
        *(f"property float {name}" for name in names),
        f"element face {len(mesh.faces)}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    vertices = np.concatenate([np.asarray(c, dtype="<f4") for c in columns], axis=1)
    faces = np.zeros(len(mesh.faces), dtype=[("count", "u1"), ("indices", "<i4", 3)])
    faces["count"], faces["indices"] = 3, mesh.faces
    path.write_bytes(("\n".join(header) + "\n").encode("ascii") + vertices.tobytes() + faces.tobytes())


def write_scene_files(folder: Path, material: Material, mesh: MeshData) -> None:
    """The mesh (PLY) and the material (JSON, images embedded) the scene description names."""
    write_ply(folder / MESH_FILE, mesh)
    (folder / MATERIAL_FILE).write_text(json.dumps(material.to_json()), encoding="utf-8")


def environment_bitmap(environment: Environment) -> np.ndarray:
    """(2H + 1, W, 3) float32: E (intensity not applied) on Mitsuba's envmap grid (module docstring)."""
    height, width = environment.radiance.shape[:2]
    u = (np.arange(width) + 0.5) / width
    v = np.arange(2 * height + 1) / (2 * height)
    return bilinear_uv(environment.radiance, u[None, :], v[:, None]).astype(np.float32)


def environment_rotation(environment: Environment) -> float:
    """The envmap's turn about +Y in degrees: our rotation plus the 180° between the u origins."""
    return environment.rotation_deg + 180.0


def point_intensity(light: Light, mesh: MeshData) -> np.ndarray:
    """Li r² (RGB): a 1/r² point emitter that gives Li at the mesh's centre."""
    centre = (mesh.vertices.min(axis=0) + mesh.vertices.max(axis=0)) / 2.0
    return light.radiance * float(np.sum((np.asarray(light.vector) - centre) ** 2))


def scene_description(
    folder: Path,
    scene: Scene,
    material: Material,
    options: RenderOptions,
    mesh: MeshData,
    environment: Environment | None,
    bitmap: Any = None,
) -> dict[str, Any]:
    """The `load_dict` dictionary of the files in `folder` (`write_scene_files`); `bitmap` is the
    environment's `environment_bitmap` as a Mitsuba Bitmap."""
    bsdf: dict[str, Any] = {"type": PLUGIN, "material": str(folder / MATERIAL_FILE)}
    for key in ("shadowing", "fresnel"):
        if getattr(options, key) is not None:
            bsdf[key] = bool(getattr(options, key))
    shape: dict[str, Any] = {"type": "ply", "filename": str(folder / MESH_FILE), "bsdf": bsdf}
    if any(c > 0 for c in material.ka):
        shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": list(material.ka)}}
    out: dict[str, Any] = {"type": "scene", "mesh": shape}
    for index, light in enumerate(scene.lights):
        if light.type == "directional":
            direction = -np.asarray(light.vector, dtype=np.float64) / np.linalg.norm(light.vector)
            out[f"light{index}"] = {
                "type": "directional",
                "direction": direction.tolist(),
                "irradiance": {"type": "rgb", "value": light.radiance.tolist()},
            }
        else:
            out[f"light{index}"] = {
                "type": "point",
                "position": list(light.vector),
                "intensity": {"type": "rgb", "value": point_intensity(light, mesh).tolist()},
            }
    if environment is not None and not environment.dark:
        out["environment"] = environment_emitter(environment, bitmap)
    return out


def environment_emitter(environment: Environment, bitmap: Any) -> dict[str, Any]:
    """The `envmap` of the environment (module docstring) from its `environment_bitmap` as a Mitsuba Bitmap."""
    import mitsuba as mi

    return {
        "type": "envmap",
        "bitmap": bitmap,
        "scale": float(environment.intensity),
        "to_world": mi.ScalarTransform4f().rotate([0.0, 1.0, 0.0], environment_rotation(environment)),
    }
