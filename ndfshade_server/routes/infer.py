"""POST /api/infer: paint by example over HTTP, the NDF that explains a target image of a scene
(docs/model.md, "Paint by example"), solved in the render pool."""

from __future__ import annotations

import base64
import binascii
from typing import Annotated, Any

from fastapi import APIRouter, File, Form, Request, UploadFile
from fastapi.responses import JSONResponse

from ndfshade_core.errors import InputError
from ndfshade_core.fields import read_int, read_number, require_object
from ndfshade_core.infer.merl import FILE_BYTES as MERL_FILE_BYTES
from ndfshade_core.infer.solve import DEFAULT_SMOOTH
from ndfshade_core.scene import parse_scene

from ..http import requests
from ..http.errors import ApiError, responses
from ..http.jsonbody import parse_json
from ..http.schemas import MATERIAL_SCHEMA, SCENE_SCHEMA
from ..limits import Limits
from ..queue.jobs import nested
from ..services import Shared

DEFAULT_SIZE = 64
FIELDS = {"scene", "material", "image", "mask", "size", "smooth", "sphere"}
TARGET_TYPES = "data:image/png, data:image/jpeg, data:image/x-exr, data:image/vnd.radiance or data:application/x-npy"

INFER_REQUEST_SCHEMA = {
    "type": "object",
    "required": ["scene", "material", "image"],
    "additionalProperties": False,
    "properties": {
        "scene": SCENE_SCHEMA,
        "material": MATERIAL_SCHEMA,
        "image": {
            "type": "string",
            "description": f"the target as a base64 data URI ({TARGET_TYPES}; the bytes' magic decides), "
            "of the scene's size, at most `infer_pixels` pixels (docs: Limits)",
        },
        "mask": {"type": "string", "description": "a base64 data URI (PNG or .npy): white pixels are used"},
        "size": {"type": "integer", "minimum": 8, "description": f"default {DEFAULT_SIZE}, at most `infer_ndf_size`"},
        "smooth": {"type": "number", "minimum": 0, "maximum": 1000, "description": f"default {DEFAULT_SMOOTH}"},
        "sphere": {
            "type": "array",
            "items": {"type": "number"},
            "minItems": 3,
            "maxItems": 3,
            "description": "[cx, cy, r]: the image is a photo of a sphere inside this circle (pixels from the top "
            "left), lit by the scene's directional lights in view space; the scene's mesh and camera are not used",
        },
    },
}

router = APIRouter()


@router.post(
    "/api/infer",
    tags=["analysis"],
    responses=responses(400, 413, 415, 503, 504),
    openapi_extra={
        "requestBody": {"required": True, "content": {"application/json": {"schema": INFER_REQUEST_SCHEMA}}}
    },
)
async def post_infer(request: Request, shared: Shared) -> JSONResponse:
    """The material whose NDF makes the reference tier reproduce `image` of `scene` (`ndfshade infer`):
    `{"material", "report": {"pixels_used", "pixels_clipped", "relative_residual", "smooth",
    "disk_fraction_constrained", "texels_filled", "psnr_db"}}`. Builtin meshes, no environment."""
    payload = infer_payload(parse_json(await request.body(), shared.limits), shared.limits)
    return JSONResponse(await shared.job("render", "infer", stoppable=True, **payload))


def infer_payload(obj: Any, limits: Limits) -> dict[str, Any]:
    """The `queue.jobs.infer` arguments of a POST /api/infer body, checked (also the /api/jobs/infer job's)."""
    require_object(obj, "", FIELDS, required={"scene", "material", "image"})
    scene = nested("scene", parse_scene, obj["scene"])
    if scene.mesh.builtin is None:
        raise InputError("infer takes a builtin mesh", "scene.mesh")
    if scene.width * scene.height > limits.infer_pixels:
        raise InputError(
            f"image is {scene.width}×{scene.height}, above the limit of {limits.infer_pixels} pixels", "scene.width"
        )
    requests.check_material_size(obj["material"], limits, "material.")
    sphere = None if obj.get("sphere") is None else _circle(obj["sphere"])
    return dict(
        scene=obj["scene"],
        material=obj["material"],
        image=_data_uri(obj["image"], "image"),
        mask=None if obj.get("mask") is None else _data_uri(obj["mask"], "mask"),
        size=read_int(obj.get("size", DEFAULT_SIZE), "size", 8, limits.infer_ndf_size),
        smooth=read_number(obj.get("smooth", DEFAULT_SMOOTH), "smooth", 0.0, 1000.0),
        sphere=sphere,
        max_pixels=limits.image_pixels,
        max_target_pixels=limits.infer_pixels,
    )


@router.post("/api/infer/merl", tags=["analysis"], responses=responses(400, 413, 415, 503, 504))
async def post_infer_merl(
    shared: Shared,
    file: Annotated[UploadFile, File(description=f"a MERL isotropic BRDF (.binary, {MERL_FILE_BYTES} bytes)")],
    size: Annotated[int, Form(description=f"side of the recovered NDF; default {DEFAULT_SIZE}")] = DEFAULT_SIZE,
    shadowing: Annotated[bool, Form(description="fit with the model's V-groove G (default) or G = 1")] = True,
) -> JSONResponse:
    """`ndfshade infer --merl`: kd, ks and the isotropic NDF of a MERL measurement fitted with the model's
    S (microfacet convention, V-groove G or none, Schlick F with f0 0.04): `{"material", "report": {"samples",
    "relative_residual", "alpha": {"ggx", "beckmann"}}}`."""
    data = await file.read()
    if len(data) > MERL_FILE_BYTES:
        raise ApiError(413, f"file is larger than a MERL BRDF's {MERL_FILE_BYTES} bytes", "file")
    checked = read_int(size, "size", 8, shared.limits.infer_ndf_size)
    return JSONResponse(
        await shared.job("render", "infer_merl", stoppable=True, data=data, size=checked, shadowing=shadowing)
    )


def _circle(value: Any) -> list[float]:
    """[cx, cy, r], three finite numbers with r > 0."""
    if not isinstance(value, list) or len(value) != 3:
        raise InputError("must be [cx, cy, r]", "sphere")
    circle = [read_number(v, f"sphere[{i}]", -1e6, 1e6) for i, v in enumerate(value)]
    if circle[2] <= 0:
        raise InputError("must be positive", "sphere[2]")
    return circle


def _data_uri(value: Any, field: str) -> bytes:
    """The bytes of a base64 data URI (its media type is not trusted: the decoder reads the magic)."""
    if not isinstance(value, str) or not value.startswith("data:"):
        raise InputError(f"must be a base64 data URI ({TARGET_TYPES})", field)
    head, sep, payload = value.partition(",")
    if not sep or not head.endswith(";base64"):
        raise InputError("a data: URI must be base64 (data:<type>;base64,...)", field)
    try:
        return base64.b64decode(payload, validate=True)
    except (binascii.Error, ValueError):
        raise InputError("is not valid base64", field) from None
