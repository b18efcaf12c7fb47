"""Library routes: the editor's material library (ndfshade_core.library), read only — the entries, one
entry's complete material, its thumbnail (the gallery's studio scene, cached on disk like theirs).

The router is made per app (`router(limits)`), so the thumbnail's size bounds are that server's limits
(see material_renders; this module keeps its annotations unpostponed for FastAPI)."""

from typing import Annotated, Any

from fastapi import APIRouter, Path, Query, Request
from fastapi.responses import Response

from ndfshade_core.library import ENTRIES, ID_PATTERN, LIBRARY_THUMBNAIL_TIER, LIBRARY_VERSION, library_json
from ndfshade_core.material import canonical_json
from ndfshade_core.render.thumbnails import SCENE_VERSION

from ..cache.disk import CACHE_VERSION
from ..http import caching, errors
from ..http.caching import etag, not_modified, validators
from ..http.errors import responses
from ..http.shapes import MaterialShape
from ..limits import Limits
from ..services import Shared
from .answers import BUILTIN_CACHE, NOT_MODIFIED, PNG, SHAREABLE

DEFAULT_THUMBNAIL_SIZE = 128  # the editor's strip shows 64 CSS px: sharp at a device pixel ratio of 2
EntryId = Annotated[str, Path(pattern=ID_PATTERN, description="a library entry's id (GET /api/library lists them)")]


def router(limits: Limits) -> APIRouter:
    """The library routes, the thumbnail's `size` within `limits`."""
    routes = APIRouter(tags=["library"])
    size_type = Annotated[int, Query(ge=limits.thumbnail_min, le=limits.thumbnail_max)]
    default_size = min(max(DEFAULT_THUMBNAIL_SIZE, limits.thumbnail_min), limits.thumbnail_max)

    @routes.get("/api/library")
    async def list_library() -> dict[str, Any]:
        """The library: `{"version", "entries": [{"id", "name", "kind" ("example": the seed's examples;
        "lobe": an analytic NDF as a complete material), "description", "material_url", "thumbnail_url"}]}`."""
        return {
            "version": LIBRARY_VERSION,
            "entries": [
                {
                    "id": entry.id,
                    "name": entry.name,
                    "kind": entry.kind,
                    "description": entry.description,
                    "material_url": f"/api/library/{entry.id}",
                    "thumbnail_url": f"/api/library/{entry.id}/thumbnail.png",
                }
                for entry in ENTRIES.values()
            ],
        }

    @routes.get(
        "/api/library/{entry_id}",
        responses={200: {"model": MaterialShape}, **responses(400, 404), **NOT_MODIFIED},
    )
    async def get_library_material(entry_id: EntryId, request: Request) -> Response:
        """The entry's complete material (ndfshade.material/1: NDF, kd, ks, f0, switches, images as data URIs)."""
        _known(entry_id)
        tag = etag("library", LIBRARY_VERSION, entry_id)
        if caching.matches(request, tag):
            return not_modified(tag, BUILTIN_CACHE)
        body = canonical_json(library_json(entry_id))
        return Response(body, media_type="application/json", headers=validators(tag, BUILTIN_CACHE))

    @routes.get(
        "/api/library/{entry_id}/thumbnail.png",
        response_class=Response,
        responses={200: PNG, **responses(400, 404, 503, 504), **NOT_MODIFIED},
    )
    async def get_library_thumbnail(
        entry_id: EntryId, request: Request, shared: Shared, size: size_type = default_size
    ) -> Response:
        """A PNG of the entry on the sphere under the thumbnails' rig and studio (tier pixel), cached on disk."""
        _known(entry_id)
        key = (
            "library-thumbnail",
            CACHE_VERSION,
            SCENE_VERSION,
            LIBRARY_VERSION,
            LIBRARY_THUMBNAIL_TIER,
            entry_id,
            size,
        )
        tag = etag(*key)
        if caching.matches(request, tag):
            return not_modified(tag, BUILTIN_CACHE)

        async def make() -> bytes:
            return await shared.job("render", "library_thumbnail", entry_id=entry_id, size=size)

        data = await shared.cached(key, make)
        return Response(data, media_type="image/png", headers={**validators(tag, BUILTIN_CACHE), **SHAREABLE})

    return routes


def _known(entry_id: str) -> None:
    """404 naming `entry_id` unless the library has that entry."""
    if entry_id not in ENTRIES:
        raise errors.not_found("library entry", "entry_id")
