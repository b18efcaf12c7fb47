"""A stored material drawn or exported: thumbnails and glTF files, derived bytes cached on disk.

The router is made per app (`router(limits)`): the thumbnail's size bounds are that server's
limits, and FastAPI takes a parameter's bounds, for validation and for OpenAPI, from its type
(evaluated, so this module keeps its annotations unpostponed).
"""

from typing import Annotated, Any

from fastapi import APIRouter, Query, Request
from fastapi.responses import Response

from ndfshade_core.errors import InputError
from ndfshade_core.mesh.builtin import BUILDERS
from ndfshade_core.options import DEFAULT_ENV_SAMPLES
from ndfshade_core.render.display import DEFAULT_TONE_MAP
from ndfshade_core.render.thumbnails import DEFAULT_THUMBNAIL_TIER, SCENE_VERSION, THUMBNAIL_BUDGET_DB, THUMBNAIL_MESHES
from ndfshade_core.render.thumbnails import MAX_ENV_SAMPLES as THUMBNAIL_ENV_SAMPLES

from ..cache.disk import CACHE_VERSION
from ..http import requests
from ..http.caching import etag, not_modified, validators
from ..http.errors import responses
from ..limits import Limits
from ..services import Shared
from .answers import GLB, NOT_MODIFIED, PNG, SHAREABLE
from .params import ContentId, ExportMesh, ThumbnailMesh, ThumbnailTier, ToneMap


def router(limits: Limits) -> APIRouter:
    """The thumbnail and export routes, the thumbnail's `size` within `limits`."""
    routes = APIRouter(tags=["materials"])
    size_type = Annotated[int, Query(ge=limits.thumbnail_min, le=limits.thumbnail_max)]

    @routes.get(
        "/api/materials/{material_id}/thumbnail.png",
        response_class=Response,
        responses={200: PNG, **responses(400, 404, 503, 504), **NOT_MODIFIED},
    )
    async def get_thumbnail(
        material_id: ContentId,
        request: Request,
        shared: Shared,
        size: size_type = 256,
        mesh: ThumbnailMesh = "sphere",
        tier: ThumbnailTier = DEFAULT_THUMBNAIL_TIER,
        tone_map: ToneMap = DEFAULT_TONE_MAP,
        env_samples: Annotated[int | None, Query(ge=1, le=THUMBNAIL_ENV_SAMPLES)] = None,
    ) -> Response:
        """A PNG of the material on a builtin or uploaded mesh under the rig and the studio environment,
        rendered by a GL worker, cached on disk.

        The default tier `auto` is keyed as ``auto@<budget>``: its choice (and the environment's N,
        unless `env_samples` is given) is a function of the key, and the PNG names it (iTXt
        ``ndfshade:tier``, ``ndfshade:env_samples``). The key holds the thumbnail scene's version."""

        async def make() -> bytes:
            uploaded = None if mesh in THUMBNAIL_MESHES else await shared.stored_mesh(mesh, "mesh")
            return await shared.job(
                "render",
                "thumbnail",
                material=await shared.stored_material(material_id),
                size=size,
                mesh=mesh,
                tier=tier,
                max_pixels=shared.limits.image_pixels,
                tone_map=tone_map,
                mesh_file=uploaded,
                env_samples=env_samples,
            )

        keyed_tier = f"auto@{THUMBNAIL_BUDGET_DB:g}" if tier == "auto" else tier
        keyed_samples = env_samples or ("auto" if tier == "auto" else DEFAULT_ENV_SAMPLES)
        key = ("thumbnail", CACHE_VERSION, SCENE_VERSION, material_id, size, mesh, keyed_tier, tone_map, keyed_samples)
        tag = etag(*key)
        if await shared.unchanged(request, tag, shared.store.has_material, material_id):
            return not_modified(tag)
        data = await shared.cached(key, make)
        return Response(data, media_type="image/png", headers={**validators(tag), **SHAREABLE})

    routes.add_api_route(
        "/api/materials/{material_id}/export.glb",
        get_export_glb,
        response_class=Response,
        responses={200: GLB, **responses(400, 404, 503, 504), **NOT_MODIFIED},
        openapi_extra={"parameters": requests.builtin_parameters_openapi()},
    )
    return routes


async def get_export_glb(
    material_id: ContentId, request: Request, shared: Shared, mesh: ExportMesh = "sphere"
) -> Response:
    """The material on a mesh as glTF 2.0 binary: normals, UVs, tangents, a PBR approximation
    (KHR_materials_specular, KHR_materials_anisotropy from the GGX fit of the NDF), and the whole
    ndfshade material in the material's extras (docs/export.md, "glTF export"). Cached on disk."""
    parameters = {key: value for key, value in request.query_params.items() if key != "mesh"}
    if mesh in BUILDERS:
        spec: dict[str, Any] | None = requests.builtin_spec(mesh, parameters)
    elif parameters:
        raise InputError("builtin mesh parameters do not apply to an uploaded mesh", next(iter(parameters)))
    else:
        spec = None

    async def make() -> bytes:
        uploaded = None if spec is not None else await shared.stored_mesh(mesh, "mesh")
        return await shared.job(
            "render",
            "export_glb",
            material=await shared.stored_material(material_id),
            max_pixels=shared.limits.image_pixels,
            max_triangles=shared.limits.triangles,
            mesh=spec,
            mesh_file=uploaded,
        )

    key = ("export.glb", CACHE_VERSION, material_id, mesh, tuple(sorted((spec or {}).items())))
    tag = etag(*key)
    if await shared.unchanged(request, tag, shared.store.has_material, material_id):
        return not_modified(tag)
    data = await shared.cached(key, make)
    return Response(
        data,
        media_type="model/gltf-binary",
        headers={**validators(tag), "content-disposition": f'attachment; filename="{material_id}.glb"'},
    )
