"""Render and analysis routes: a float render in any tier, the auto tier's decision, masking tables and fits."""

from __future__ import annotations

import hashlib
from typing import Any

from fastapi import APIRouter
from fastapi.responses import JSONResponse, Response

from ndfshade_core.errors import InputError
from ndfshade_core.material import canonical_json
from ndfshade_core.scene import parse_scene

from ..cache.disk import CACHE_VERSION
from ..http import requests
from ..http.errors import responses
from ..http.jsonbody import LimitedJsonRoute
from ..http.models import AutoRequest, MaterialRequest, RenderRequest
from ..limits import Limits
from ..queue.jobs import nested
from ..services import Services, Shared
from .answers import OCTET

IMAGE_FORMAT = "ndfshade.image/1"

router = APIRouter(route_class=LimitedJsonRoute)


def check_render_size(scene: Any, limits: Limits) -> None:
    """A scene's image within the `render_pixels` limit, else a 400 naming `scene.width`."""
    if scene.width * scene.height > limits.render_pixels:
        raise InputError(
            f"image is {scene.width}×{scene.height}, above the limit of {limits.render_pixels} pixels", "scene.width"
        )


async def scene_environment_file(shared: Services, scene: Any) -> dict:
    """`queue.jobs.render`'s `environment_file` for a scene: the decoding limits and an uploaded environment's bytes."""
    environment_id = None if scene.environment is None else scene.environment.upload_id
    return {
        "decoding": shared.limits.environment_decoding(),
        "data": None
        if environment_id is None
        else await shared.stored_environment(environment_id, "scene.environment.image"),
    }


async def scene_mesh_file(shared: Services, scene: Any) -> dict[str, Any] | None:
    """`queue.jobs.render`'s `mesh_file` for a scene: an uploaded mesh's file, None for a builtin mesh."""
    return None if scene.mesh.mesh_id is None else await shared.stored_mesh(scene.mesh.mesh_id, "scene.mesh.id")


@router.post(
    "/api/render",
    tags=["render"],
    response_class=Response,
    responses={200: OCTET, **responses(400, 404, 413, 415, 503, 504)},
)
async def post_render(body: RenderRequest, shared: Shared) -> Response:
    """A float32 render (ndfshade.image/1: header + H×W×4 linear RGB + coverage) in any tier."""
    limits = shared.limits
    options = body.options()
    scene = nested("scene", parse_scene, body.scene)
    check_render_size(scene, limits)
    if (
        scene.environment is not None
        and options["tier"] == "reference"
        and scene.width * scene.height > limits.environment_render_pixels
    ):
        raise InputError(
            f"image is {scene.width}×{scene.height}, above the limit of "
            f"{limits.environment_render_pixels} pixels for a reference render with an environment",
            "scene.width",
        )
    requests.check_material_size(body.material, limits, "material.")
    uploaded = await scene_mesh_file(shared, scene)
    environment_file = await scene_environment_file(shared, scene)
    result = await shared.job(
        "render",
        "render",
        stoppable=options["tier"] in ("reference", "auto"),
        scene=body.scene,
        material=body.material,
        max_pixels=limits.image_pixels,
        mesh_file=uploaded,
        environment_file=environment_file,
        **options,
    )
    header = {
        "format": IMAGE_FORMAT,
        "width": result["width"],
        "height": result["height"],
        "channels": 4,
        "dtype": "float32",
        "tier": result["tier"],
        "render_ms": result["render_ms"],
        "variant": result["variant"],
    }
    if result["auto"] is not None:
        header["auto"] = result["auto"]
    head = canonical_json(header)
    return Response(len(head).to_bytes(4, "little") + head + result["pixels"], media_type="application/octet-stream")


@router.post(
    "/api/auto",
    tags=["render"],
    responses=responses(400, 404, 413, 415, 503, 504),
)
async def post_auto(body: AutoRequest, shared: Shared) -> Response:
    """The auto tier's decision for a scene, without the render: the cheapest GL tier meeting
    `budget_db`, every tier's predicted PSNR, the measured PSNR where confirmed, and why.

    The decision is a function of the request (meshes and environments are named by content
    id), so it is derived bytes like a thumbnail: cached under the digest of the request's
    canonical JSON, made once however many views of one material ask at once."""
    limits = shared.limits
    scene = nested("scene", parse_scene, body.scene)
    check_render_size(scene, limits)
    requests.check_material_size(body.material, limits, "material.")

    async def make() -> bytes:
        uploaded = await scene_mesh_file(shared, scene)
        decision = await shared.job(
            "render",
            "auto",
            stoppable=True,
            scene=body.scene,
            material=body.material,
            max_pixels=limits.image_pixels,
            mesh_file=uploaded,
            environment_file=await scene_environment_file(shared, scene),
            budget_db=body.budget_db,
            clamp_s=body.clamp_s,
        )
        return bytes(JSONResponse(decision).body)

    key = ("auto", CACHE_VERSION, hashlib.sha256(canonical_json(body.model_dump())).hexdigest())
    return Response(await shared.cached(key, make), media_type="application/json")


async def _material_job(body: MaterialRequest, shared: Services, kind: str) -> Response:
    """A render-pool job of one material (`{"material": ...}` bodies), answered as its JSON result.

    The answer is a function of the material alone, so it is cached like a thumbnail under the
    digest of the material's canonical JSON and made once however many ask at once; the job is
    stoppable, so one nobody waits for any more gives its worker back."""
    requests.check_material_size(body.material, shared.limits, "material.")

    async def make() -> bytes:
        result = await shared.job(
            "render", kind, stoppable=True, material=body.material, max_pixels=shared.limits.image_pixels
        )
        return bytes(JSONResponse(result).body)

    key = (kind, CACHE_VERSION, hashlib.sha256(canonical_json(body.material)).hexdigest())
    return Response(await shared.cached(key, make), media_type="application/json")


@router.post(
    "/api/masking",
    tags=["analysis"],
    responses=responses(400, 413, 415, 503, 504),
)
async def post_masking(body: MaterialRequest, shared: Shared) -> Response:
    """The G1 table `"shadowing": "ndf"` renders with: G1 of the material's NDF at θ = 0…90° (and by azimuth
    for an anisotropic NDF)."""
    return await _material_job(body, shared, "masking")


@router.post(
    "/api/fit",
    tags=["analysis"],
    responses=responses(400, 413, 415, 503, 504),
)
async def post_fit(body: MaterialRequest, shared: Shared) -> Response:
    """Least-squares anisotropic GGX and Beckmann fits (alpha_x, alpha_y, rotation) of a material's NDF,
    with the relative L2 error of p and the PSNR of a render of each fit against the painting."""
    return await _material_job(body, shared, "fit")
