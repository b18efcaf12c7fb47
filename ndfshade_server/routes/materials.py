"""Material routes: store one, page through them and their remixes, read one back and its NDF image."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Body, Query, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel

from ndfshade_core.material import canonical_json

from ..http import errors, requests
from ..http.caching import etag, not_modified, validators
from ..http.errors import responses
from ..http.jsonbody import LimitedJsonRoute
from ..http.shapes import MaterialShape
from ..pages import gallery
from ..services import Services, Shared
from .answers import NO_CACHE, NOT_MODIFIED, PNG, SHAREABLE, links
from .params import ID_PATTERN, ContentId, Cursor, PageLimit

router = APIRouter(tags=["materials"], route_class=LimitedJsonRoute)


class Created(BaseModel):
    """Answer to a material store request: the content id and the share URL."""

    id: str
    url: str


@router.post(
    "/api/materials",
    status_code=201,
    response_model=Created,
    responses={
        201: {"links": links("material_id", "get_material", "get_ndf_png", "get_thumbnail", "share_page")},
        200: {
            "model": Created,
            "description": "Already stored under this id",
            "links": links("material_id", "get_material"),
        },
        **responses(400, 404, 413, 415, 503, 507),
    },
)
async def post_material(
    material: Annotated[MaterialShape, Body()],
    shared: Shared,
    parent: Annotated[
        str | None,
        Query(
            pattern=ID_PATTERN,
            description="the stored material this one was remixed from (kept only when this "
            "material is new: a material keeps its first parent)",
        ),
    ] = None,
) -> JSONResponse:
    """Store a material (images as PNG data URIs); 201 when new, 200 when already stored."""
    limits, store = shared.limits, shared.store
    if parent is not None and not await run_in_threadpool(store.has_material, parent):
        raise errors.not_found("material", "parent")
    requests.check_material_size(material, limits)
    ingested = await shared.job("ingest", "ingest_material", material=material, max_pixels=limits.image_pixels)
    material_id = ingested["id"]
    created = await shared.durable(store.put_material, material_id, ingested["document"], parent)
    return JSONResponse({"id": material_id, "url": f"/m/{material_id}"}, status_code=201 if created else 200)


async def material_page(shared: Services, cursor: str | None, limit: int, parent: str | None = None) -> dict[str, Any]:
    """One keyset page of materials newest first (only `parent`'s remixes when given)."""
    store = shared.store
    before = None if cursor is None else gallery.decode_cursor(cursor, await run_in_threadpool(store.newest_key))
    items = await run_in_threadpool(store.materials_page, before, limit + 1, parent)
    return gallery.page_answer(items, limit)


@router.get("/api/materials", responses=responses(400))
async def list_materials(
    shared: Shared, cursor: Cursor = None, limit: PageLimit = gallery.DEFAULT_LIMIT
) -> JSONResponse:
    """Shared materials newest first, a page at a time: `{"materials": [{"id", "name", "created", "parent"
    ({"id", "name"} or null), "remixes", "url", "thumbnail_url"}], "next_cursor"}` (null on the last page).
    Paging on with `next_cursor` never repeats or skips a material, whatever is stored meanwhile."""
    return JSONResponse(await material_page(shared, cursor, limit), headers=NO_CACHE)


@router.get("/api/materials/{material_id}/remixes", responses=responses(400, 404))
async def list_remixes(
    material_id: ContentId, shared: Shared, cursor: Cursor = None, limit: PageLimit = gallery.DEFAULT_LIMIT
) -> JSONResponse:
    """The materials remixed from this one (those whose parent it is): `{"id", "count", "materials",
    "next_cursor"}`, paged like `GET /api/materials`."""
    if not await run_in_threadpool(shared.store.has_material, material_id):
        raise errors.not_found("material")
    answer = await material_page(shared, cursor, limit, material_id)
    count = (await run_in_threadpool(shared.store.remix_counts, [material_id])).get(material_id, 0)
    return JSONResponse({"id": material_id, "count": count, **answer}, headers=NO_CACHE)


@router.get(
    "/api/materials/{material_id}",
    responses={
        200: {"model": MaterialShape},
        **responses(400, 404),
        **NOT_MODIFIED,
    },
)
async def get_material(material_id: ContentId, request: Request, shared: Shared) -> Response:
    """The stored material JSON, exactly as stored (canonical, images as data URIs)."""
    tag = etag("material", material_id)
    if await shared.unchanged(request, tag, shared.store.has_material, material_id):
        return not_modified(tag)
    document = await shared.stored_material(material_id)
    return Response(canonical_json(document), media_type="application/json", headers=validators(tag))


@router.get(
    "/api/materials/{material_id}/ndf.png",
    response_class=Response,
    responses={200: PNG, **responses(400, 404), **NOT_MODIFIED},
)
async def get_ndf_png(material_id: ContentId, request: Request, shared: Shared) -> Response:
    """The material's NDF image, byte for byte as uploaded."""
    tag = etag("ndf.png", material_id)
    if await shared.unchanged(request, tag, shared.store.has_material, material_id):
        return not_modified(tag)
    data = await run_in_threadpool(shared.store.material_image, material_id)
    if data is None:
        raise errors.not_found("material")
    return Response(data, media_type="image/png", headers={**validators(tag), **SHAREABLE})
