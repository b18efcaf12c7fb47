"""HTML pages and embeds: the editor, share pages, the embeddable viewer, oEmbed, the gallery, examples, /docs."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Query, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, JSONResponse

from ndfshade_core.assets import three_dir

from ..http import errors
from ..http.errors import ApiError, responses
from ..pages import examples, oembed, templates
from ..pages.docs import docs_response
from ..services import Services, Shared
from .answers import HTML_404, NO_CACHE
from .params import ContentId

router = APIRouter()


def _reached(request: Request) -> str:
    """The base URL of the address this connection reached (the listening socket's, not the Host header)."""
    host, port = request.scope.get("server") or ("127.0.0.1", None)
    shown = f"[{host}]" if ":" in host else host
    default = {"http": 80, "https": 443}.get(request.url.scheme)
    return f"{request.url.scheme}://{shown}" + ("" if port in (None, default) else f":{port}")


async def lineage(shared: Services, material_id: str) -> dict[str, Any]:
    """The parent ({"id", "name"} or None) and remix count of a stored material."""
    store = shared.store
    info = await run_in_threadpool(store.material_info, material_id)
    parent = info and info["parent"] and await run_in_threadpool(store.material_info, info["parent"])
    count = (await run_in_threadpool(store.remix_counts, [material_id])).get(material_id, 0)
    return {"parent": {"id": parent["id"], "name": parent["name"]} if parent else None, "remixes": count}


@router.get(
    "/m/{material_id}", tags=["pages"], response_class=HTMLResponse, responses={**responses(400), 404: HTML_404}
)
async def share_page(material_id: ContentId, request: Request, shared: Shared) -> HTMLResponse:
    """The editor opened on a stored material, with Open Graph / Twitter card preview tags; an HTML
    404 page when no such material is stored."""
    config = shared.config
    document = await run_in_threadpool(shared.store.material_json, material_id)
    if document is None:
        return HTMLResponse(templates.missing_material_page(material_id), status_code=404, headers=NO_CACHE)
    template = await run_in_threadpool(templates.load_template, config.static_dir)
    return HTMLResponse(
        templates.editor_page(
            template, config.public_url or _reached(request), material_id, document, await lineage(shared, material_id)
        ),
        headers=NO_CACHE,
    )


@router.get(
    "/embed/{material_id}", tags=["pages"], response_class=HTMLResponse, responses={**responses(400), 404: HTML_404}
)
async def embed_page(material_id: ContentId, shared: Shared) -> HTMLResponse:
    """A minimal viewer of a stored material (orbit, no panels) for iframes on any site; the view of a
    share link rides in the same `#view=` fragment."""
    if not await run_in_threadpool(shared.store.has_material, material_id):
        return HTMLResponse(templates.missing_material_page(material_id), status_code=404, headers=NO_CACHE)
    template = await run_in_threadpool(templates.load_template, shared.config.static_dir, "embed.html")
    return HTMLResponse(templates.boot_page(template, {"material_id": material_id}), headers=NO_CACHE)


@router.get("/oembed", tags=["pages"], responses=responses(400, 404))
async def get_oembed(
    request: Request,
    shared: Shared,
    url: Annotated[str, Query(description="a share link of this server, `{base}/m/{id}`")],
    answer_format: Annotated[str, Query(alias="format", description="json (the only format served)")] = "json",
    maxwidth: Annotated[int | None, Query(ge=1)] = None,
    maxheight: Annotated[int | None, Query(ge=1)] = None,
) -> JSONResponse:
    """oEmbed 1.0 for a share link: a `rich` answer whose html is an iframe of `/embed/{id}`, at most
    maxwidth × maxheight, with a thumbnail."""
    if answer_format != "json":
        raise ApiError(400, "only format=json is served", "format")
    base = (shared.config.public_url or _reached(request)).rstrip("/")
    material_id, fragment = oembed.share_link_id(url, base)
    info = await run_in_threadpool(shared.store.material_info, material_id)
    if info is None:
        raise errors.not_found("material", "url")
    answer = oembed.rich_answer(
        base, material_id, fragment, info["name"], maxwidth, maxheight, shared.limits.thumbnail_min
    )
    return JSONResponse(answer, headers={"access-control-allow-origin": "*"})


@router.get("/gallery", tags=["pages"], response_class=HTMLResponse)
async def gallery_page(shared: Shared) -> HTMLResponse:
    """Shared materials newest first, with thumbnails and names, paged by `GET /api/materials`."""
    template = await run_in_threadpool(templates.load_template, shared.config.static_dir, "gallery.html")
    return HTMLResponse(template, headers=NO_CACHE)


@router.get("/", include_in_schema=False)
async def editor(shared: Shared) -> HTMLResponse:
    """The editor, on a fresh material."""
    template = await run_in_threadpool(templates.load_template, shared.config.static_dir)
    return HTMLResponse(templates.editor_page(template, "/"), headers=NO_CACHE)


@router.get("/examples/three.html", include_in_schema=False)
async def three_example(shared: Shared) -> HTMLResponse:
    """An ndfshade material (?m=<id or share link>) on a three.js scene, through NdfMaterial."""
    found = await run_in_threadpool(examples.three_example, shared.config.static_dir)
    if found is None or three_dir() is None:
        raise ApiError(404, "the three.js example needs three.js, which `make setup` installs (npm ci)")
    return HTMLResponse(found[0], headers={"cache-control": "no-cache", "content-security-policy": found[1]})


@router.get("/docs", include_in_schema=False)
async def docs() -> HTMLResponse:
    """Swagger UI on /openapi.json, its assets served locally."""
    return docs_response()
