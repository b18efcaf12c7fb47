"""Scene JSON (docs/formats.md, "Formats"): mesh, camera, lights, environment, image size, background, exposure.

`direction` of a directional light points from the surface towards the light. Point lights
have no distance falloff (the seed's local-illumination setting); their radiance is
color × intensity wherever they shine.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .environment.spec import EnvironmentSpec, environment_to_json, parse_environment
from .errors import InputError
from .fields import read_int, read_number, read_str, read_vec3, require_object
from .material import read_json_file
from .shading import normalize

MAX_LIGHTS = 4
MAX_IMAGE_SIDE = 4096
MAX_INTENSITY = 1e6
LIGHT_TYPES = ("directional", "point")
MESH_PARAMETERS: dict[str, dict[str, tuple[type, float, float]]] = {
    "sphere": {"subdivisions": (int, 0, 7), "radius": (float, 1e-3, 1e3)},
    "torus": {
        "major_radius": (float, 1e-3, 1e3),
        "minor_radius": (float, 1e-3, 1e3),
        "segments": (int, 3, 1024),
        "rings": (int, 3, 1024),
    },
    "plane": {"size": (float, 1e-3, 1e3), "segments": (int, 1, 1024)},
    "cloth": {"resolution": (int, 2, 1024), "size": (float, 1e-3, 1e3)},
}


@dataclass(frozen=True)
class Camera:
    """Look-at perspective camera with vertical field of view in degrees (its matrices and pixel
    rays: `render.camera`)."""

    eye: tuple[float, float, float] = (0.0, 0.0, 4.0)
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    yfov_deg: float = 30.0


@dataclass(frozen=True)
class Light:
    """A directional (vector = direction to the light) or point (vector = position) light."""

    type: str = "directional"
    vector: tuple[float, float, float] = (0.0, 0.0, 1.0)
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0

    @property
    def radiance(self) -> np.ndarray:
        """Li as RGB: color × intensity."""
        return np.asarray(self.color, dtype=np.float64) * self.intensity

    def directions(self, positions: np.ndarray) -> np.ndarray:
        """Unit vectors from each surface position towards the light."""
        if self.type == "directional":
            d = np.asarray(self.vector, dtype=np.float64)
            return np.broadcast_to(d / np.linalg.norm(d), positions.shape)
        return normalize(np.asarray(self.vector, dtype=np.float64) - positions)


@dataclass(frozen=True)
class MeshSpec:
    """A builtin mesh with parameters, a mesh file path, or the id of an uploaded mesh
    (`mesh.build.build_mesh` makes the mesh)."""

    builtin: str | None = "sphere"
    parameters: tuple[tuple[str, Any], ...] = (("subdivisions", 5),)
    path: Path | None = None
    mesh_id: str | None = None


@dataclass(frozen=True)
class Scene:
    """Everything but the material: geometry, view, lights and output size."""

    mesh: MeshSpec = field(default_factory=MeshSpec)
    camera: Camera = field(default_factory=Camera)
    lights: tuple[Light, ...] = (Light(vector=(1.0, 1.0, 1.0), intensity=2.0),)
    width: int = 256
    height: int = 256
    background: tuple[float, float, float] = (0.0, 0.0, 0.0)
    exposure: float = 0.0
    environment: EnvironmentSpec | None = None


def parse_scene(obj: Any, base_dir: Path | None = None) -> Scene:
    """Validate scene JSON; `base_dir=None` refuses mesh and environment paths (server use)."""
    require_object(obj, "", {"mesh", "camera", "lights", "width", "height", "background", "exposure", "environment"})
    defaults = Scene()
    lights = obj.get("lights", None)
    environment = parse_environment(obj.get("environment"), base_dir)
    fewest = 0 if environment is not None else 1  # an environment can light the scene alone
    if lights is None:
        parsed_lights = defaults.lights
    else:
        if not isinstance(lights, list) or not fewest <= len(lights) <= MAX_LIGHTS:
            raise InputError(f"must be a list of {fewest} to {MAX_LIGHTS} lights", "lights")
        parsed_lights = tuple(_light(light, f"lights[{i}]") for i, light in enumerate(lights))
    return Scene(
        mesh=_mesh(obj.get("mesh"), base_dir) if "mesh" in obj else defaults.mesh,
        camera=_camera(obj.get("camera", {})),
        lights=parsed_lights,
        width=read_int(obj.get("width", defaults.width), "width", 1, MAX_IMAGE_SIDE),
        height=read_int(obj.get("height", defaults.height), "height", 1, MAX_IMAGE_SIDE),
        background=read_vec3(obj.get("background", list(defaults.background)), "background", 0.0, 1e6),
        exposure=read_number(obj.get("exposure", defaults.exposure), "exposure", -20.0, 20.0),
        environment=environment,
    )


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file; a mesh path resolves against its folder."""
    path = Path(path)
    return parse_scene(read_json_file(path, "scene"), base_dir=path.parent)


def scene_to_json(scene: Scene) -> dict[str, Any]:
    """The scene as JSON (mesh paths as given; builtin parameters inline; no environment: no key)."""
    spec = scene.mesh
    mesh: dict[str, Any] = (
        {"builtin": spec.builtin, **dict(spec.parameters)}
        if spec.builtin
        else {"id": spec.mesh_id}
        if spec.mesh_id
        else {"path": str(spec.path)}
    )
    camera = scene.camera
    out: dict[str, Any] = {
        "mesh": mesh,
        "camera": {
            "eye": list(camera.eye),
            "target": list(camera.target),
            "up": list(camera.up),
            "yfov_deg": camera.yfov_deg,
        },
        "lights": [
            {
                "type": light.type,
                ("direction" if light.type == "directional" else "position"): list(light.vector),
                "color": list(light.color),
                "intensity": light.intensity,
            }
            for light in scene.lights
        ],
        "width": scene.width,
        "height": scene.height,
        "background": list(scene.background),
        "exposure": scene.exposure,
    }
    if scene.environment is not None:
        out["environment"] = environment_to_json(scene.environment)
    return out


def _mesh(value: Any, base_dir: Path | None) -> MeshSpec:
    if not isinstance(value, dict):
        raise InputError("must be an object with `builtin`, `path` or `id`", "mesh")
    if "id" in value:
        require_object(value, "mesh", {"id"})
        mesh_id = read_str(value["id"], "mesh.id", 32)
        if len(mesh_id) != 32 or any(c not in "0123456789abcdef" for c in mesh_id):
            raise InputError("must be a 32-digit lowercase hex mesh id", "mesh.id")
        return MeshSpec(builtin=None, parameters=(), mesh_id=mesh_id)
    if "path" in value:
        require_object(value, "mesh", {"path"})
        if base_dir is None:
            raise InputError("mesh files must be uploaded, not referenced by path", "mesh.path")
        return MeshSpec(builtin=None, parameters=(), path=base_dir / read_str(value["path"], "mesh.path", 1000))
    name = read_str(value.get("builtin"), "mesh.builtin", 20, tuple(MESH_PARAMETERS))
    allowed = MESH_PARAMETERS[name]
    require_object(value, "mesh", {"builtin", *allowed})
    parameters: list[tuple[str, float]] = []
    for key, (kind, low, high) in allowed.items():
        if key in value:
            number = (
                read_int(value[key], f"mesh.{key}", int(low), int(high))
                if kind is int
                else read_number(value[key], f"mesh.{key}", low, high)
            )
            parameters.append((key, number))
    return MeshSpec(builtin=name, parameters=tuple(parameters))


def _camera(value: Any) -> Camera:
    require_object(value, "camera", {"eye", "target", "up", "yfov_deg"})
    d = Camera()
    camera = Camera(
        eye=read_vec3(value.get("eye", list(d.eye)), "camera.eye", -1e6, 1e6),
        target=read_vec3(value.get("target", list(d.target)), "camera.target", -1e6, 1e6),
        up=read_vec3(value.get("up", list(d.up)), "camera.up", -1e6, 1e6),
        yfov_deg=read_number(value.get("yfov_deg", d.yfov_deg), "camera.yfov_deg", 1.0, 170.0),
    )
    forward = np.subtract(camera.target, camera.eye)
    if np.linalg.norm(forward) < 1e-9:
        raise InputError("eye and target must differ", "camera.target")
    if np.linalg.norm(np.cross(forward, camera.up)) < 1e-9 * np.linalg.norm(forward):
        raise InputError("must not be parallel to the viewing direction", "camera.up")
    return camera


def _light(value: Any, field_name: str) -> Light:
    kind = value.get("type", "directional") if isinstance(value, dict) else None
    key = "direction" if kind == "directional" else "position"
    require_object(value, field_name, {"type", key, "color", "intensity"})
    kind = read_str(kind, f"{field_name}.type", 20, LIGHT_TYPES)
    vector = read_vec3(value.get(key, [0.0, 0.0, 1.0]), f"{field_name}.{key}", -1e6, 1e6)
    if kind == "directional" and sum(c * c for c in vector) < 1e-18:
        raise InputError("must not be the zero vector", f"{field_name}.direction")
    return Light(
        type=kind,
        vector=vector,
        color=read_vec3(value.get("color", [1.0, 1.0, 1.0]), f"{field_name}.color", 0.0, 1e6),
        intensity=read_number(value.get("intensity", 1.0), f"{field_name}.intensity", 0.0, MAX_INTENSITY),
    )
