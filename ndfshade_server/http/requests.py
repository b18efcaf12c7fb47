"""Reading request parts the core has no parser for: query strings, upload names, size pre-checks
(JSON bodies are `models`').

Each function raises `InputError` naming the field; none decodes an image or a mesh.
"""

from __future__ import annotations

from typing import Any, Mapping

from ndfshade_core.errors import InputError
from ndfshade_core.fields import read_vec3
from ndfshade_core.infer.merl import FILE_BYTES as MERL_FILE_BYTES
from ndfshade_core.material import DATA_URI_PREFIX, JPEG_URI_PREFIX
from ndfshade_core.mesh.packing import packed_header
from ndfshade_core.mesh.upload import MeshUpload, from_parts, parse_options
from ndfshade_core.scene import MESH_PARAMETERS, parse_scene

from ..limits import Limits
from .bodies import BodyRule
from .shapes import builtin_parameters

MESH_ATTRIBUTES = ("normal", "uv", "tangent")
MESH_QUERY = ("attributes", "tangent_axis")
MULTIPART_OVERHEAD = 64 * 1024
DEFAULT_AXIS = (0.0, 1.0, 0.0)
IMAGE_URI_PREFIXES = (DATA_URI_PREFIX, JPEG_URI_PREFIX)


def body_rules(limits: Limits) -> dict[str, BodyRule]:
    """The routes that read a request body: byte limit and accepted media types (`bodies.BodyGate`)."""
    json_body = BodyRule(limits.json_bytes, ("application/json",), "json")
    return {
        "/api/materials": json_body,
        "/api/render": json_body,
        "/api/fit": json_body,
        "/api/auto": json_body,
        "/api/masking": json_body,
        "/api/infer": json_body,
        "/api/jobs/pathtraced": json_body,
        "/api/jobs/infer": json_body,
        "/api/infer/merl": BodyRule(MERL_FILE_BYTES + MULTIPART_OVERHEAD, ("multipart/form-data",)),
        "/api/meshes": BodyRule(limits.mesh_bytes + MULTIPART_OVERHEAD, ("multipart/form-data",)),
        "/api/environments": BodyRule(limits.environment_bytes + MULTIPART_OVERHEAD, ("multipart/form-data",)),
    }


def check_material_size(obj: Mapping[str, Any], limits: Limits, prefix: str = "") -> None:
    """Name length and embedded image sizes (`Limits`, set at run time), from the JSON alone (before any
    image is decoded); the material's shape is its model's to check (`shapes.MaterialShape`)."""
    name = obj.get("name")
    if isinstance(name, str) and len(name) > limits.name_length:
        raise InputError(f"is longer than {limits.name_length} characters", f"{prefix}name")
    ndf = obj.get("ndf")
    images = {
        "ndf.image": ndf.get("image") if isinstance(ndf, dict) else None,
        "diffuse_texture": obj.get("diffuse_texture"),
    }
    for field_name, uri in images.items():
        if isinstance(uri, str) and uri.startswith(IMAGE_URI_PREFIXES):
            decoded = (len(uri) - uri.index(",") - 1) * 3 // 4
            if decoded > limits.image_bytes:
                raise InputError(
                    f"image is about {decoded} bytes, above the limit of {limits.image_bytes}", f"{prefix}{field_name}"
                )


def mesh_upload(parts: list[tuple[str | None, bytes]], fields: Mapping[str, str | None]) -> MeshUpload:
    """The upload from the form's `file` parts (file name, bytes) and its option fields."""
    return from_parts(parts, parse_options(fields))


def absent_attributes(packed: bytes, wanted: tuple[str, ...]) -> list[str]:
    """Those of `wanted` that a packed mesh body does not carry (its header lists what it has)."""
    present = packed_header(packed)[0]["attributes"]
    return [name for name in wanted if name not in present]


def attributes(text: str) -> tuple[str, ...]:
    """`attributes=normal,uv` → the extra vertex attributes, in the wire format's fixed order."""
    names = {part.strip() for part in text.split(",") if part.strip()}
    unknown = sorted(names - set(MESH_ATTRIBUTES))
    if unknown:
        raise InputError(f"unknown attribute {unknown[0]!r} (use {', '.join(MESH_ATTRIBUTES)})", "attributes")
    return tuple(name for name in MESH_ATTRIBUTES if name in names)


def tangent_axis(text: str, wanted: tuple[str, ...]) -> tuple[float, float, float]:
    """`tangent_axis=x,y,z`, read only when tangents are asked for (else the default, for cache keys)."""
    if "tangent" not in wanted:
        return DEFAULT_AXIS
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise InputError("must be three comma-separated numbers", "tangent_axis") from None
    axis = read_vec3(values, "tangent_axis", -1e6, 1e6)
    if sum(c * c for c in axis) < 1e-12:
        raise InputError("must not be the zero vector", "tangent_axis")
    return axis


def builtin_spec(name: str, query: Mapping[str, str]) -> dict[str, Any]:
    """Scene JSON's ``{"builtin": name, ...}`` from query parameters, validated like scene JSON."""
    allowed = MESH_PARAMETERS[name]
    spec: dict[str, Any] = {"builtin": name}
    for key, text in query.items():
        if key in MESH_QUERY:
            continue
        if key not in allowed:
            raise InputError(f"unknown parameter for {name} (allowed: {', '.join(allowed)})", key)
        kind = allowed[key][0]
        try:
            spec[key] = kind(text)
        except ValueError:
            raise InputError(f"must be {'an integer' if kind is int else 'a number'}", key) from None
    parse_scene({"mesh": spec})
    return spec


def builtin_parameters_openapi() -> list[dict[str, Any]]:
    """OpenAPI query parameters for every builtin mesh parameter, each naming the meshes it applies to."""
    return [
        {
            "name": key,
            "in": "query",
            "required": False,
            "schema": {"type": "integer" if kind is int else "number"},
            "description": f"parameter of: {', '.join(names)}",
        }
        for key, (kind, names) in builtin_parameters().items()
    ]
