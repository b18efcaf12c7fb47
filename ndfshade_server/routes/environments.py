"""Environment routes: the builtins and formats, upload one, its info, and the decoded radiance and a small
tone-mapped preview (the editor's environment strip) of either kind."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, File, Request, UploadFile
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel

from ndfshade_core.environment.cubemap import layout_warnings
from ndfshade_core.environment.load import FORMAT_NAMES as ENVIRONMENT_FORMATS
from ndfshade_core.environment.spec import BUILTIN_NAMES as ENVIRONMENT_BUILTINS
from ndfshade_core.render.environment_preview import PREVIEW_VERSION

from ..cache.disk import CACHE_VERSION
from ..http import caching, errors
from ..http.caching import etag, not_modified, validators
from ..http.errors import ApiError, responses
from ..services import Shared
from .answers import BUILTIN_CACHE, NOT_MODIFIED, OCTET, PNG, SHAREABLE, links
from .params import ContentId, EnvironmentName

router = APIRouter(tags=["environments"])


class EnvironmentInfo(BaseModel):
    """An uploaded environment: its id, format, radiance size, how a scene names it (`image`), and
    warnings for the uploader (an image read as a panorama that is not 2:1)."""

    id: str
    format: str
    width: int
    height: int
    image: str
    warnings: list[str] = []


@router.get("/api/environments")
async def list_environments(shared: Shared) -> dict[str, Any]:
    """The builtin environments (scene `{"builtin": name}`) and the formats an upload may have."""
    return {
        "builtins": list(ENVIRONMENT_BUILTINS),
        "formats": list(ENVIRONMENT_FORMATS),
        "max_bytes": shared.limits.environment_bytes,
        "max_pixels": shared.limits.environment_pixels,
    }


@router.post(
    "/api/environments",
    status_code=201,
    response_model=EnvironmentInfo,
    responses={
        201: {"links": links("environment_id", "get_environment", "get_environment_radiance")},
        200: {"model": EnvironmentInfo, "description": "Already stored under this id"},
        **responses(400, 413, 415, 503, 504, 507),
    },
)
async def post_environment(
    shared: Shared,
    file: Annotated[
        UploadFile,
        File(
            description=f"an equirectangular image: {', '.join(ENVIRONMENT_FORMATS)} (its bytes decide, not its name)"
        ),
    ],
) -> JSONResponse:
    """Upload an environment image; the id is the content id of its bytes. Scenes name it as
    ``{"environment": {"image": "env:<id>"}}``."""
    limits = shared.limits
    data = await file.read()
    if len(data) > limits.environment_bytes:
        raise ApiError(413, f"environment file is larger than the limit of {limits.environment_bytes} bytes", "file")
    info = await shared.job("ingest", "ingest_environment", data=data, decoding=limits.environment_decoding())
    created = await shared.durable(shared.store.put_environment, info["id"], info, data)
    return JSONResponse({**info, "image": f"env:{info['id']}"}, status_code=201 if created else 200)


@router.get("/api/environments/{environment_id}", response_model=EnvironmentInfo, responses=responses(400, 404))
async def get_environment(environment_id: ContentId, shared: Shared) -> JSONResponse:
    """What is stored under an environment id: format, radiance size, its scene name and warnings."""
    info = await run_in_threadpool(shared.store.environment_info, environment_id)
    if info is None:
        raise errors.not_found("environment")
    warnings = layout_warnings(info["width"], info["height"])
    return JSONResponse({**info, "image": f"env:{environment_id}", "warnings": warnings})


@router.get(
    "/api/environments/{environment_id}/radiance",
    response_class=Response,
    responses={200: OCTET, **responses(400, 404, 503, 504), **NOT_MODIFIED},
)
async def get_environment_radiance(environment_id: ContentId, request: Request, shared: Shared) -> Response:
    """The decoded linear radiance (ndfshade.image/1: header, then float32 H×W×3, row 0 at +Y), streamed
    from the cache in chunks (`http.streaming`: a client that stops reading is cut off, not buffered for)."""

    async def make() -> bytes:
        return await shared.job(
            "ingest",
            "environment_radiance",
            data=await shared.stored_environment(environment_id),
            decoding=shared.limits.environment_decoding(),
        )

    key = ("environment", CACHE_VERSION, environment_id)
    tag = etag(*key)
    if await shared.unchanged(request, tag, shared.store.has_environment, environment_id):
        return not_modified(tag)
    return await shared.streamed(key, make, "application/octet-stream", validators(tag))


@router.get(
    "/api/builtin-environments/{name}/radiance",
    response_class=Response,
    responses={200: OCTET, **responses(400, 503, 504), **NOT_MODIFIED},
)
async def get_builtin_environment_radiance(name: EnvironmentName, request: Request, shared: Shared) -> Response:
    """A builtin environment's radiance in the same format (generated by code, 512×256)."""

    async def make() -> bytes:
        return await shared.job(
            "ingest", "environment_radiance", builtin=name, decoding=shared.limits.environment_decoding()
        )

    key = ("builtin-environment", CACHE_VERSION, name)
    tag = etag(*key)
    if caching.matches(request, tag):
        return not_modified(tag, BUILTIN_CACHE)
    return await shared.streamed(key, make, "application/octet-stream", validators(tag, BUILTIN_CACHE))


@router.get(
    "/api/environments/{environment_id}/preview.png",
    response_class=Response,
    responses={200: PNG, **responses(400, 404, 503, 504), **NOT_MODIFIED},
)
async def get_environment_preview(environment_id: ContentId, request: Request, shared: Shared) -> Response:
    """The uploaded panorama shrunk to 128×64 and tone-mapped (Khronos PBR Neutral), a PNG cached on disk."""

    async def make() -> bytes:
        return await shared.job(
            "render",
            "environment_preview",
            data=await shared.stored_environment(environment_id),
            decoding=shared.limits.environment_decoding(),
        )

    key = ("environment-preview", CACHE_VERSION, PREVIEW_VERSION, environment_id)
    tag = etag(*key)
    if await shared.unchanged(request, tag, shared.store.has_environment, environment_id):
        return not_modified(tag)
    data = await shared.cached(key, make)
    return Response(data, media_type="image/png", headers={**validators(tag), **SHAREABLE})


@router.get(
    "/api/builtin-environments/{name}/preview.png",
    response_class=Response,
    responses={200: PNG, **responses(400, 503, 504), **NOT_MODIFIED},
)
async def get_builtin_environment_preview(name: EnvironmentName, request: Request, shared: Shared) -> Response:
    """A builtin environment's preview, as for an uploaded one."""

    async def make() -> bytes:
        return await shared.job(
            "render", "environment_preview", builtin=name, decoding=shared.limits.environment_decoding()
        )

    key = ("builtin-environment-preview", CACHE_VERSION, PREVIEW_VERSION, name)
    tag = etag(*key)
    if caching.matches(request, tag):
        return not_modified(tag, BUILTIN_CACHE)
    data = await shared.cached(key, make)
    return Response(data, media_type="image/png", headers={**validators(tag, BUILTIN_CACHE), **SHAREABLE})
