"""POST /api/infer: paint by example over HTTP, the NDF that explains a target image of a scene
(docs/model.md, "Paint by example"), solved in the render pool."""

from __future__ import annotations

import base64
import binascii
from typing import Annotated, Any

from fastapi import APIRouter, File, Form, UploadFile
from fastapi.responses import JSONResponse

from ndfshade_core.errors import InputError
from ndfshade_core.fields import read_int
from ndfshade_core.infer.merl import FILE_BYTES as MERL_FILE_BYTES
from ndfshade_core.scene import parse_scene

from ..http import requests
from ..http.errors import ApiError, responses
from ..http.jsonbody import LimitedJsonRoute
from ..http.models import DEFAULT_INFER_SIZE, MIN_INFER_SIZE, TARGET_TYPES, InferRequest
from ..limits import Limits
from ..queue.jobs import nested
from ..services import Shared

router = APIRouter(route_class=LimitedJsonRoute)


@router.post(
    "/api/infer",
    tags=["analysis"],
    responses=responses(400, 413, 415, 503, 504),
)
async def post_infer(body: InferRequest, shared: Shared) -> JSONResponse:
    """The material whose NDF makes the reference tier reproduce `image` of `scene` (`ndfshade infer`):
    `{"material", "report": {"pixels_used", "pixels_clipped", "relative_residual", "smooth",
    "disk_fraction_constrained", "texels_filled", "psnr_db"}}`. Builtin meshes, no environment."""
    payload = infer_payload(body, shared.limits)
    return JSONResponse(await shared.job("render", "infer", stoppable=True, **payload))


def infer_payload(body: InferRequest, limits: Limits) -> dict[str, Any]:
    """The `queue.jobs.infer` arguments of a POST /api/infer body, checked against `limits` (also the
    /api/jobs/infer job's)."""
    scene = nested("scene", parse_scene, body.scene)
    if scene.mesh.builtin is None:
        raise InputError("infer takes a builtin mesh", "scene.mesh")
    if scene.width * scene.height > limits.infer_pixels:
        raise InputError(
            f"image is {scene.width}×{scene.height}, above the limit of {limits.infer_pixels} pixels", "scene.width"
        )
    requests.check_material_size(body.material, limits, "material.")
    if body.size > limits.infer_ndf_size:
        raise InputError(f"must be in [{MIN_INFER_SIZE}, {limits.infer_ndf_size}], got {body.size}", "size")
    return dict(
        scene=body.scene,
        material=body.material,
        image=_data_uri(body.image, "image"),
        mask=None if body.mask is None else _data_uri(body.mask, "mask"),
        size=body.size,
        smooth=body.smooth,
        sphere=body.sphere,
        max_pixels=limits.image_pixels,
        max_target_pixels=limits.infer_pixels,
    )


@router.post("/api/infer/merl", tags=["analysis"], responses=responses(400, 413, 415, 503, 504))
async def post_infer_merl(
    shared: Shared,
    file: Annotated[UploadFile, File(description=f"a MERL isotropic BRDF (.binary, {MERL_FILE_BYTES} bytes)")],
    size: Annotated[int, Form(description=f"side of the recovered NDF; default {DEFAULT_INFER_SIZE}")] = (
        DEFAULT_INFER_SIZE
    ),
    shadowing: Annotated[bool, Form(description="fit with the model's V-groove G (default) or G = 1")] = True,
) -> JSONResponse:
    """`ndfshade infer --merl`: kd, ks and the isotropic NDF of a MERL measurement fitted with the model's
    S (microfacet convention, V-groove G or none, Schlick F with f0 0.04): `{"material", "report": {"samples",
    "relative_residual", "alpha": {"ggx", "beckmann"}}}`."""
    data = await file.read()
    if len(data) > MERL_FILE_BYTES:
        raise ApiError(413, f"file is larger than a MERL BRDF's {MERL_FILE_BYTES} bytes", "file")
    checked = read_int(size, "size", MIN_INFER_SIZE, shared.limits.infer_ndf_size)
    return JSONResponse(
        await shared.job("render", "infer_merl", stoppable=True, data=data, size=checked, shadowing=shadowing)
    )


def _data_uri(value: str, field: str) -> bytes:
    """The bytes of a base64 data URI (its media type is not trusted: the decoder reads the magic)."""
    if not value.startswith("data:"):
        raise InputError(f"must be a base64 data URI ({TARGET_TYPES})", field)
    head, sep, payload = value.partition(",")
    if not sep or not head.endswith(";base64"):
        raise InputError("a data: URI must be base64 (data:<type>;base64,...)", field)
    try:
        return base64.b64decode(payload, validate=True)
    except (binascii.Error, ValueError):
        raise InputError("is not valid base64", field) from None
