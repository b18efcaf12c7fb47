"""Our scene as a Mitsuba 3 scene description (a `load_dict` dictionary) and the files it names.

The description holds placeholders for what is not plain data (`File`, a file of the scene's
folder; `Turn`, `LookAt`, transforms): `resolve` makes them Mitsuba's objects, and their repr
is the Python that makes them, so `ndfshade export --mitsuba` writes the same dictionary as code.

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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..environment.lighting import Environment, bilinear_uv
from ..material import Material, data_uri_bytes
from ..mesh.data import MeshData
from ..mesh.frame import uv_tangents
from ..options import RenderOptions
from ..scene import Light, Scene
from .bsdf import PLUGIN

MESH_FILE, MATERIAL_FILE, NDF_FILE, ENVIRONMENT_FILE = "mesh.ply", "material.json", "ndf.png", "environment.exr"


@dataclass(frozen=True)
class File:
    """A file of the scene's folder (the exported code names the folder FOLDER)."""

    name: str

    def __repr__(self) -> str:
        return f"str(FOLDER / {self.name!r})"


@dataclass(frozen=True)
class Turn:
    """A turn about +Y by `degrees`, right-handed."""

    degrees: float

    def __repr__(self) -> str:
        return f"mi.ScalarTransform4f().rotate([0.0, 1.0, 0.0], {self.degrees!r})"


@dataclass(frozen=True)
class LookAt:
    """A camera placed at `eye` looking at `target`."""

    eye: tuple[float, ...]
    target: tuple[float, ...]
    up: tuple[float, ...]

    def __repr__(self) -> str:
        eye, target, up = (list(v) for v in (self.eye, self.target, self.up))
        return f"mi.ScalarTransform4f().look_at(origin={eye!r}, target={target!r}, up={up!r})"


def resolve(description: Any, folder: Path) -> Any:
    """The description with its placeholders made Mitsuba's (paths under `folder`, transforms)."""
    import mitsuba as mi

    if isinstance(description, dict):
        return {key: resolve(value, folder) for key, value in description.items()}
    if isinstance(description, File):
        return str(folder / description.name)
    if isinstance(description, Turn):
        return mi.ScalarTransform4f().rotate([0.0, 1.0, 0.0], description.degrees)
    if isinstance(description, LookAt):
        return mi.ScalarTransform4f().look_at(
            origin=list(description.eye), target=list(description.target), up=list(description.up)
        )
    return description


def write_ply(path: Path, mesh: MeshData, tangents: np.ndarray | None = None) -> None:
    """Binary little-endian PLY: float x y z nx ny nz (u v) (tangent_x tangent_y tangent_z), int
    triangles; Mitsuba's loader turns the tangent columns into the mesh attribute `vertex_tangent`."""
    columns = [mesh.vertices, mesh.normals] + ([mesh.uvs] if mesh.uvs is not None else [])
    names = ["x", "y", "z", "nx", "ny", "nz"] + (["u", "v"] if mesh.uvs is not None else [])
    if tangents is not None:
        columns.append(tangents)
        names += ["tangent_x", "tangent_y", "tangent_z"]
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


def write_scene_files(folder: Path, material: Material, mesh: MeshData, environment: Environment | None) -> None:
    """The files the description names: the mesh (PLY; with its per-vertex UV tangents, `mesh.frame`,
    for a material whose tangent comes from UVs), the material (JSON) with its NDF beside it (PNG),
    and the environment on Mitsuba's grid (OpenEXR, `environment_bitmap`)."""
    tangents = None
    if material.tangent_source == "uv":
        axis = np.asarray(material.tangent_axis, dtype=np.float64)
        tangents = uv_tangents(mesh.vertices, mesh.faces, mesh.normals, mesh.uvs, axis)
    write_ply(folder / MESH_FILE, mesh, tangents)
    document = material.to_json()
    (folder / NDF_FILE).write_bytes(data_uri_bytes(document["ndf"]["image"]))
    document["ndf"]["image"] = NDF_FILE
    (folder / MATERIAL_FILE).write_text(json.dumps(document, indent=1), encoding="utf-8")
    if environment is not None and not environment.dark:
        import mitsuba as mi

        mi.Bitmap(environment_bitmap(environment)).write(str(folder / ENVIRONMENT_FILE))


def environment_bitmap(environment: Environment) -> np.ndarray:
    """(2H + 1, W, 3) float32: E (intensity not applied) on Mitsuba's envmap grid (module docstring)."""
    height, width = environment.radiance.shape[:2]
    u = (np.arange(width) + 0.5) / width
    v = np.arange(2 * height + 1) / (2 * height)
    return bilinear_uv(environment.radiance, u[None, :], v[:, None]).astype(np.float32)


def environment_rotation(environment: Environment) -> float:
    """The envmap's turn about +Y in degrees: our rotation plus the 180° between the u origins."""
    return environment.rotation_deg + 180.0


def point_intensity(light: Light, mesh: MeshData) -> list[float]:
    """Li r² (RGB): a 1/r² point emitter that gives Li at the mesh's centre."""
    centre = (mesh.vertices.min(axis=0) + mesh.vertices.max(axis=0)) / 2.0
    return (light.radiance * float(np.sum((np.asarray(light.vector) - centre) ** 2))).tolist()


def scene_description(
    scene: Scene, material: Material, options: RenderOptions, mesh: MeshData, environment: Environment | None
) -> dict[str, Any]:
    """The scene's shape, BSDF and emitters over the files of `write_scene_files` (module docstring)."""
    bsdf: dict[str, Any] = {"type": PLUGIN, "material": File(MATERIAL_FILE)}
    for key in ("shadowing", "fresnel"):
        if getattr(options, key) is not None:
            bsdf[key] = bool(getattr(options, key))
    shape: dict[str, Any] = {"type": "ply", "filename": File(MESH_FILE), "bsdf": bsdf}
    if any(c > 0 for c in material.ka):
        shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": [float(c) for c in material.ka]}}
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
                "position": [float(c) for c in light.vector],
                "intensity": {"type": "rgb", "value": point_intensity(light, mesh)},
            }
    if environment is not None and not environment.dark:
        out["environment"] = environment_emitter(environment)
    return out


def environment_emitter(environment: Environment) -> dict[str, Any]:
    """The `envmap` of the environment (module docstring) over its file `ENVIRONMENT_FILE`."""
    return {
        "type": "envmap",
        "filename": File(ENVIRONMENT_FILE),
        "scale": float(environment.intensity),
        "to_world": Turn(environment_rotation(environment)),
    }


def sensor_description(scene: Scene, spp: int) -> dict[str, Any]:
    """Our camera as a `perspective` sensor with an HDR film of the scene's size (for export)."""
    camera = scene.camera
    return {
        "type": "perspective",
        "fov": float(camera.yfov_deg),
        "fov_axis": "y",
        "to_world": LookAt(tuple(camera.eye), tuple(camera.target), tuple(camera.up)),
        "film": {"type": "hdrfilm", "width": scene.width, "height": scene.height, "rfilter": {"type": "box"}},
        "sampler": {"type": "independent", "sample_count": spp},
    }
