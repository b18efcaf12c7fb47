"""The FastAPI application: the routes of README.md ("HTTP API") over the store, the disk cache and two worker pools.

`create_app(config)` builds an app whose state all lives under ``config.data_dir``:
``store.sqlite3`` (materials, images, meshes; or the PostgreSQL database named by
``NDFSHADE_DATABASE_URL``, see store.py) and ``cache/`` (thumbnails and packed meshes,
rebuildable, bounded). Untrusted or heavy work runs in worker processes: the *ingest* pool
decodes uploads and packs meshes, the *render* pool draws; on PostgreSQL both go instead to
`ndfshade worker` processes through the job queue (`queue_client`), and derived bytes are shared
with the other app servers (`shared_cache`). The server process validates shapes and sizes,
stores, caches and serves.
"""

import hashlib
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, AsyncIterator, Awaitable, Callable, Literal

from fastapi import FastAPI, File, Form, Query, Request, UploadFile
from fastapi import Path as PathParam
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, JSONResponse, Response
from pydantic import BaseModel

from ndfshade_core.mesh.builtin import BUILDERS
from ndfshade_core.assets import static_dir, three_dir
from ndfshade_core.environment.load import FORMAT_NAMES as ENVIRONMENT_FORMATS
from ndfshade_core.environment.spec import BUILTIN_NAMES as ENVIRONMENT_BUILTINS
from ndfshade_core.errors import InputError
from ndfshade_core.fields import require_object
from ndfshade_core.material import canonical_json
from ndfshade_core.mesh.limits import FORMATS as MESH_FORMATS
from ndfshade_core.scene import parse_scene
from ndfshade_core.shading import TIERS
from ndfshade_core.render.display import DEFAULT_TONE_MAP, TONE_MAPS
from ndfshade_core.options import DEFAULT_ENV_SAMPLES
from ndfshade_core.render.thumbnails import DEFAULT_THUMBNAIL_TIER, SCENE_VERSION, THUMBNAIL_BUDGET_DB, THUMBNAIL_MESHES
from ndfshade_core.render.thumbnails import MAX_ENV_SAMPLES as THUMBNAIL_ENV_SAMPLES

from . import errors, examples, gallery, httpcache, oembed, page, requests
from .bodies import BodyGate
from .cache import DiskCache, key_digest
from .docs import ASSETS_DIR, ASSETS_URL, docs_response
from .errors import ApiError, responses
from .flights import SingleFlight
from .httpcache import RevalidatedStaticFiles, etag, not_modified, validators
from .jobs import nested
from .jsonbody import parse_json
from .limits import Limits
from .middleware import HeadAsGet, SecurityHeaders
from .schemas import AUTO_REQUEST_SCHEMA, FIT_REQUEST_SCHEMA, MATERIAL_SCHEMA, RENDER_REQUEST_SCHEMA
from .store import Store, StoreFull, store_url
from .workers import WorkerPool

STATIC_DIR = static_dir()
GL_TIERS = tuple(tier for tier in TIERS if tier != "reference")
CACHE_VERSION = 1
IMAGE_FORMAT = "ndfshade.image/1"
ID_PATTERN = "^[0-9a-f]{32}$"

ContentId = Annotated[str, PathParam(pattern=ID_PATTERN, description="content id: 32 lowercase hex digits")]
Cursor = Annotated[str | None, Query(description="the `next_cursor` of the previous page (opaque); absent: the newest")]
PageLimit = Annotated[int, Query(ge=1, le=gallery.MAX_LIMIT, description="materials per page")]
MeshName = Literal[tuple(BUILDERS)]  # type: ignore[valid-type]
EnvironmentName = Literal[ENVIRONMENT_BUILTINS]  # type: ignore[valid-type]
ThumbnailMesh = Annotated[str, Query(pattern=f"^({'|'.join(THUMBNAIL_MESHES)}|[0-9a-f]{{32}})$",
                                    description=f"a builtin mesh ({', '.join(THUMBNAIL_MESHES)}) or the id of an "
                                                "uploaded mesh")]
ExportMesh = Annotated[str, Query(pattern=f"^({'|'.join(BUILDERS)}|[0-9a-f]{{32}})$",
                                  description=f"a builtin mesh ({', '.join(BUILDERS)}), its parameters as more query "
                                              "parameters, or the id of an uploaded mesh")]
GLTier = Literal[GL_TIERS]  # type: ignore[valid-type]
ThumbnailTier = Literal[("auto", *GL_TIERS)]  # type: ignore[valid-type]
ToneMap = Literal[TONE_MAPS]  # type: ignore[valid-type]
Attributes = Annotated[str, Query(description="comma list of extra vertex attributes: normal, uv, tangent "
                                              "(position and indices always)")]
TangentAxis = Annotated[str, Query(description="axis the tangents follow where UVs cannot give them: x,y,z")]
_OCTET = {"content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}}}
_GLB = {"content": {"model/gltf-binary": {"schema": {"type": "string", "format": "binary"}}}}
_PNG = {"content": {"image/png": {"schema": {"type": "string", "format": "binary"}}}}
_FORM = {"up_axis": "the file's up axis: y (default) or z (rotated to Y-up)",
         "recenter": "true: move the mesh's centre to the origin and scale it to radius 1 (default false)",
         "smooth_angle_deg": "0 to 180: recompute normals, smooth across edges bending less than this many degrees, "
                             "split vertices at sharper ones (default: keep the file's normals)",
         "flip_normals": "true: reverse the winding and the normals, for inside-out files (default false)"}
_SHAREABLE = {"cross-origin-resource-policy": "cross-origin"}  # images other sites may embed (previews)
_BUILTIN_CACHE = "public, max-age=3600"
_NOT_MODIFIED = {304: {"description": "Not modified: If-None-Match named this answer's ETag"}}


@dataclass(frozen=True)
class ServerConfig:
    """Where the server keeps its state, which editor it serves, its limits, and its public base URL.

    `public_url` (``NDFSHADE_PUBLIC_URL``) is what share pages name in og:url and og:image; when
    unset they name the address the connection reached, never the client's Host header.
    """

    data_dir: Path
    limits: Limits = field(default_factory=Limits)
    static_dir: Path = STATIC_DIR
    public_url: str | None = None


class Created(BaseModel):
    """Answer to a material store request: the content id and the share URL."""

    id: str
    url: str


class MeshCreated(BaseModel):
    """Answer to a mesh upload: `resources` are the uploaded files the mesh file uses, `ignored` the others."""

    id: str
    vertex_count: int
    face_count: int
    resources: list[str]
    ignored: list[str]


class EnvironmentInfo(BaseModel):
    """An uploaded environment: its id, what its header says, and how a scene names it (`image`)."""

    id: str
    format: str
    width: int
    height: int
    image: str


def create_app(config: ServerConfig) -> FastAPI:
    """The application; the worker pools start and stop with its lifespan."""
    limits = config.limits
    store = Store(config.data_dir)
    cache = DiskCache(config.data_dir / "cache", limits.cache_bytes, limits.disk_reserve_bytes)
    url = store_url()
    # PostgreSQL: jobs on the shared queue and derived bytes in the shared table (README.md, "Deployment");
    # SQLite: the embedded worker pools, and the disk cache alone
    queue, shared = _shared_services(url, limits) if url else (None, None)
    pools = {} if queue else {
        "render": WorkerPool("render", limits.workers, limits.queue, limits.job_timeout_s("render"),
                             limits.worker_memory_bytes),
        "ingest": WorkerPool("ingest", limits.ingest_workers, limits.queue, limits.job_timeout_s("ingest"),
                             limits.worker_memory_bytes)}
    flights = SingleFlight()

    @asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        for pool in pools.values():
            pool.start()
        if queue:
            await queue.start()
            await shared.open()
        try:
            yield
        finally:
            for pool in pools.values():
                await run_in_threadpool(pool.close)
            if queue:
                await queue.close()
                await shared.close()
            await run_in_threadpool(store.close)

    app = FastAPI(title="ndfshade", version="1", lifespan=lifespan, docs_url=None, redoc_url=None,
                  generate_unique_id_function=lambda route: route.name,
                  description="Paint NDFs, shade meshes, share materials. Errors are JSON "
                              "`{\"error\": message, \"field\": field}`.")
    errors.install(app)
    app.add_middleware(BodyGate, router=app.router, rules=requests.body_rules(limits), uploads=limits.uploads,
                       body_timeout_s=limits.body_timeout_s)
    app.add_middleware(HeadAsGet)
    app.add_middleware(SecurityHeaders)

    async def job(role: str, kind: str, **payload: Any) -> Any:
        """Run one job in a worker of the `role` pool, or of the role's queue."""
        return await (queue.run(role, kind, **payload) if queue else pools[role].run(kind, **payload))

    async def cached(key: tuple, make: Callable[[], Awaitable[bytes]]) -> bytes:
        """Derived bytes from the disk cache, or made once (however many ask at once) and cached."""
        hit = await run_in_threadpool(cache.get, key)
        if hit is not None:
            return hit

        async def compute() -> bytes:
            result = await (shared.get_or_make(key_digest(key), make) if shared else make())
            await run_in_threadpool(cache.put, key, result)  # not cached on a full disk; served all the same
            return result

        return await flights.run(key, compute)

    async def durable(write: Callable[..., bool], *args: Any) -> bool:
        """A store write; on a full disk the cache gives up room and the write is tried once more."""
        try:
            return await run_in_threadpool(write, *args)
        except StoreFull:
            if not await run_in_threadpool(cache.make_room, limits.disk_reserve_bytes):
                raise
            return await run_in_threadpool(write, *args)

    async def unchanged(request: Request, tag: str, exists: Callable[[str], bool], key: str) -> bool:
        """Whether a conditional GET names `tag` of a stored id (answer 304 without doing the work)."""
        return httpcache.matches(request, tag) and await run_in_threadpool(exists, key)

    async def stored_material(material_id: str) -> dict[str, Any]:
        document = await run_in_threadpool(store.material_json, material_id)
        if document is None:
            raise errors.not_found("material")
        return document

    def mesh_file(file_type: str, data: bytes) -> dict[str, Any]:
        """A mesh file as a worker job argument, with the limits it is parsed under."""
        return {"file_type": file_type, "data": data, "max_bytes": limits.mesh_bytes,
                "max_triangles": limits.triangles, "max_parts": limits.mesh_parts}

    async def stored_mesh(mesh_id: str, field_name: str = "id") -> dict[str, Any]:
        found = await run_in_threadpool(store.mesh, mesh_id)
        if found is None:
            raise errors.not_found("mesh", field_name)
        return mesh_file(*found)

    async def stored_environment(environment_id: str, field_name: str = "id") -> bytes:
        data = await run_in_threadpool(store.environment, environment_id)
        if data is None:
            raise errors.not_found("environment", field_name)
        return data

    @app.get("/healthz", tags=["service"])
    async def healthz() -> dict[str, Any]:
        """Liveness: 200 while the server answers, with the state of the render and ingest pools (with the
        PostgreSQL job queue: workers with a live heartbeat, and jobs per role and status)."""
        if queue:
            return {"status": "ok", "queue": await queue.stats()}
        return {"status": "ok", "workers": pools["render"].stats(), "ingest": pools["ingest"].stats()}

    @app.get("/api/limits", tags=["service"])
    async def get_limits() -> dict[str, float]:
        """The input limits this server enforces (see `ndfshade_server.limits`)."""
        return limits.to_json()

    @app.post("/api/materials", tags=["materials"], status_code=201, response_model=Created,
              responses={201: {"links": _links("material_id", "get_material", "get_ndf_png", "get_thumbnail",
                                               "share_page")},
                         200: {"model": Created, "description": "Already stored under this id",
                               "links": _links("material_id", "get_material")},
                         **responses(400, 404, 413, 415, 503, 507)},
              openapi_extra={"requestBody": {"required": True,
                                             "content": {"application/json": {"schema": MATERIAL_SCHEMA}}}})
    async def post_material(request: Request, parent: Annotated[str | None, Query(
            pattern=ID_PATTERN, description="the stored material this one was remixed from (kept only when this "
                                            "material is new: a material keeps its first parent)")] = None,
                            ) -> JSONResponse:
        """Store a material (images as PNG data URIs); 201 when new, 200 when already stored."""
        if parent is not None and not await run_in_threadpool(store.has_material, parent):
            raise errors.not_found("material", "parent")
        obj = parse_json(await request.body(), limits)
        requests.check_material_size(obj, limits)
        ingested = await job("ingest", "ingest_material", material=obj, max_pixels=limits.image_pixels)
        material_id = ingested["id"]
        created = await durable(store.put_material, material_id, ingested["document"], parent)
        return JSONResponse({"id": material_id, "url": f"/m/{material_id}"}, status_code=201 if created else 200)

    async def material_page(cursor: str | None, limit: int, parent: str | None = None) -> dict[str, Any]:
        """One keyset page of materials newest first (only `parent`'s remixes when given)."""
        before = None if cursor is None else gallery.decode_cursor(cursor, await run_in_threadpool(store.newest_key))
        items = await run_in_threadpool(store.materials_page, before, limit + 1, parent)
        return gallery.page_answer(items, limit)

    @app.get("/api/materials", tags=["materials"], responses=responses(400))
    async def list_materials(cursor: Cursor = None, limit: PageLimit = gallery.DEFAULT_LIMIT) -> JSONResponse:
        """Shared materials newest first, a page at a time: `{"materials": [{"id", "name", "created", "parent"
        ({"id", "name"} or null), "remixes", "url", "thumbnail_url"}], "next_cursor"}` (null on the last page).
        Paging on with `next_cursor` never repeats or skips a material, whatever is stored meanwhile."""
        return JSONResponse(await material_page(cursor, limit), headers={"cache-control": "no-cache"})

    @app.get("/api/materials/{material_id}/remixes", tags=["materials"], responses=responses(400, 404))
    async def list_remixes(material_id: ContentId, cursor: Cursor = None,
                           limit: PageLimit = gallery.DEFAULT_LIMIT) -> JSONResponse:
        """The materials remixed from this one (those whose parent it is): `{"id", "count", "materials",
        "next_cursor"}`, paged like `GET /api/materials`."""
        if not await run_in_threadpool(store.has_material, material_id):
            raise errors.not_found("material")
        answer = await material_page(cursor, limit, material_id)
        count = (await run_in_threadpool(store.remix_counts, [material_id])).get(material_id, 0)
        return JSONResponse({"id": material_id, "count": count, **answer}, headers={"cache-control": "no-cache"})

    @app.get("/api/materials/{material_id}", tags=["materials"], responses={
        200: {"content": {"application/json": {"schema": MATERIAL_SCHEMA}}}, **responses(400, 404), **_NOT_MODIFIED})
    async def get_material(material_id: ContentId, request: Request) -> Response:
        """The stored material JSON, exactly as stored (canonical, images as data URIs)."""
        tag = etag("material", material_id)
        if await unchanged(request, tag, store.has_material, material_id):
            return not_modified(tag)
        document = await stored_material(material_id)
        return Response(canonical_json(document), media_type="application/json", headers=validators(tag))

    @app.get("/api/materials/{material_id}/ndf.png", tags=["materials"], response_class=Response,
             responses={200: _PNG, **responses(400, 404), **_NOT_MODIFIED})
    async def get_ndf_png(material_id: ContentId, request: Request) -> Response:
        """The material's NDF image, byte for byte as uploaded."""
        tag = etag("ndf.png", material_id)
        if await unchanged(request, tag, store.has_material, material_id):
            return not_modified(tag)
        data = await run_in_threadpool(store.material_image, material_id)
        if data is None:
            raise errors.not_found("material")
        return Response(data, media_type="image/png", headers={**validators(tag), **_SHAREABLE})

    @app.get("/api/materials/{material_id}/thumbnail.png", tags=["materials"], response_class=Response,
             responses={200: _PNG, **responses(400, 404, 503, 504), **_NOT_MODIFIED})
    async def get_thumbnail(material_id: ContentId, request: Request,
                            size: Annotated[int, Query(ge=limits.thumbnail_min, le=limits.thumbnail_max)] = 256,
                            mesh: ThumbnailMesh = "sphere", tier: ThumbnailTier = DEFAULT_THUMBNAIL_TIER,
                            tone_map: ToneMap = DEFAULT_TONE_MAP,
                            env_samples: Annotated[int | None, Query(ge=1, le=THUMBNAIL_ENV_SAMPLES)] = None) -> Response:
        """A PNG of the material on a builtin or uploaded mesh under the rig and the studio environment,
        rendered by a GL worker, cached on disk.

        The default tier `auto` is keyed as ``auto@<budget>``: its choice (and the environment's N,
        unless `env_samples` is given) is a function of the key, and the PNG names it (iTXt
        ``ndfshade:tier``, ``ndfshade:env_samples``). The key holds the thumbnail scene's version."""
        async def make() -> bytes:
            uploaded = None if mesh in THUMBNAIL_MESHES else await stored_mesh(mesh, "mesh")
            return await job("render", "thumbnail", material=await stored_material(material_id), size=size,
                             mesh=mesh, tier=tier, max_pixels=limits.image_pixels, tone_map=tone_map,
                             mesh_file=uploaded, env_samples=env_samples)

        keyed_tier = f"auto@{THUMBNAIL_BUDGET_DB:g}" if tier == "auto" else tier
        keyed_samples = env_samples or ("auto" if tier == "auto" else DEFAULT_ENV_SAMPLES)
        key = ("thumbnail", CACHE_VERSION, SCENE_VERSION, material_id, size, mesh, keyed_tier, tone_map, keyed_samples)
        tag = etag(*key)
        if await unchanged(request, tag, store.has_material, material_id):
            return not_modified(tag)
        data = await cached(key, make)
        return Response(data, media_type="image/png", headers={**validators(tag), **_SHAREABLE})

    @app.get("/api/materials/{material_id}/export.glb", tags=["materials"], response_class=Response,
             responses={200: _GLB, **responses(400, 404, 503, 504), **_NOT_MODIFIED},
             openapi_extra={"parameters": requests.builtin_parameters_openapi()})
    async def get_export_glb(material_id: ContentId, request: Request, mesh: ExportMesh = "sphere") -> Response:
        """The material on a mesh as glTF 2.0 binary: normals, UVs, tangents, a PBR approximation
        (KHR_materials_specular, KHR_materials_anisotropy from the GGX fit of the NDF), and the whole
        ndfshade material in the material's extras (README.md, "glTF export"). Cached on disk."""
        parameters = {key: value for key, value in request.query_params.items() if key != "mesh"}
        if mesh in BUILDERS:
            spec: dict[str, Any] | None = requests.builtin_spec(mesh, parameters)
        elif parameters:
            raise InputError("builtin mesh parameters do not apply to an uploaded mesh", next(iter(parameters)))
        else:
            spec = None

        async def make() -> bytes:
            uploaded = None if spec is not None else await stored_mesh(mesh, "mesh")
            return await job("render", "export_glb", material=await stored_material(material_id),
                             max_pixels=limits.image_pixels, max_triangles=limits.triangles, mesh=spec,
                             mesh_file=uploaded)

        key = ("export.glb", CACHE_VERSION, material_id, mesh, tuple(sorted((spec or {}).items())))
        tag = etag(*key)
        if await unchanged(request, tag, store.has_material, material_id):
            return not_modified(tag)
        data = await cached(key, make)
        return Response(data, media_type="model/gltf-binary",
                        headers={**validators(tag), "content-disposition": f'attachment; filename="{material_id}.glb"'})

    @app.post("/api/meshes", tags=["meshes"], status_code=201, response_model=MeshCreated,
              responses={201: {"links": _links("mesh_id", "get_mesh")},
                         200: {"model": MeshCreated, "description": "Already stored under this id",
                               "links": _links("mesh_id", "get_mesh")},
                         **responses(400, 413, 415, 503, 504, 507)})
    async def post_mesh(file: Annotated[list[UploadFile], File(description=f"the mesh file ({', '.join(MESH_FORMATS)}); "
                                                   "for a glTF, also the files its uris name, as more `file` parts")],
                        up_axis: Annotated[str | None, Form(description=_FORM["up_axis"])] = None,
                        recenter: Annotated[str | None, Form(description=_FORM["recenter"])] = None,
                        smooth_angle_deg: Annotated[str | None, Form(description=_FORM["smooth_angle_deg"])] = None,
                        flip_normals: Annotated[str | None, Form(description=_FORM["flip_normals"])] = None,
                        ) -> JSONResponse:
        """Upload a mesh (the file name's extension gives its format) with options; the id is its content id.

        Same bytes with other options are another mesh. A glTF's relative uris are resolved only
        among the uploaded `file` parts, by exact name (relative to the mesh file's folder).
        """
        parts = [(part.filename, await part.read()) for part in file]
        if sum(len(data) for _, data in parts) > limits.mesh_bytes:
            raise ApiError(413, f"mesh files are larger than the limit of {limits.mesh_bytes} bytes", "file")
        upload = requests.mesh_upload(parts, {"up_axis": up_axis, "recenter": recenter,
                                              "smooth_angle_deg": smooth_angle_deg, "flip_normals": flip_normals})
        info = await job("ingest", "ingest_mesh", mesh_file=mesh_file(*upload.stored()))
        kept = upload.keeping(info["resources"])
        created = await durable(store.put_mesh, info["id"], *kept.stored())
        info["ignored"] = kept.ignored([name for name, _ in parts])
        return JSONResponse(info, status_code=201 if created else 200)

    @app.get("/api/meshes/{mesh_id}", tags=["meshes"], response_class=Response,
             responses={200: {**_OCTET, "headers": {"X-Absent-Attributes": {
                 "description": "comma list of asked-for attributes the mesh does not have (left out)",
                 "schema": {"type": "string"}}}}, **responses(400, 404, 503, 504), **_NOT_MODIFIED})
    async def get_mesh(mesh_id: ContentId, request: Request, attributes: Attributes = "",
                       tangent_axis: TangentAxis = "0,1,0") -> Response:
        """Packed vertex/index buffers of an uploaded mesh (ndfshade.mesh/1 wire format).

        Asked-for attributes the mesh lacks (`uv` without texture coordinates) are left out and
        named in the `X-Absent-Attributes` header; the body's header lists those present.
        """
        wanted = requests.attributes(attributes)
        axis = requests.tangent_axis(tangent_axis, wanted)

        async def make() -> bytes:
            return await job("ingest", "pack_uploaded", mesh_file=await stored_mesh(mesh_id),
                             attributes=list(wanted), tangent_axis=list(axis))

        key = ("packed", CACHE_VERSION, mesh_id, wanted, axis)
        tag = etag(*key)
        if await unchanged(request, tag, store.has_mesh, mesh_id):
            return not_modified(tag)
        data = await cached(key, make)
        absent = requests.absent_attributes(data, wanted)
        headers = {**validators(tag), **({"x-absent-attributes": ",".join(absent)} if absent else {})}
        return Response(data, media_type="application/octet-stream", headers=headers)

    @app.get("/api/builtin-meshes/{name}", tags=["meshes"], response_class=Response,
             responses={200: _OCTET, **responses(400, 404, 503, 504), **_NOT_MODIFIED},
             openapi_extra={"parameters": requests.builtin_parameters_openapi()})
    async def get_builtin_mesh(name: MeshName, request: Request, attributes: Attributes = "",
                               tangent_axis: TangentAxis = "0,1,0") -> Response:
        """Packed buffers of a builtin mesh; its parameters (e.g. `subdivisions`) are query parameters."""
        wanted = requests.attributes(attributes)
        axis = requests.tangent_axis(tangent_axis, wanted)
        spec = requests.builtin_spec(name, request.query_params)

        async def make() -> bytes:
            return await job("ingest", "pack_builtin", mesh=spec, attributes=list(wanted), tangent_axis=list(axis))

        key = ("builtin", CACHE_VERSION, tuple(sorted(spec.items())), wanted, axis)
        tag = etag(*key)
        if httpcache.matches(request, tag):
            return not_modified(tag, _BUILTIN_CACHE)
        data = await cached(key, make)
        return Response(data, media_type="application/octet-stream", headers=validators(tag, _BUILTIN_CACHE))

    @app.get("/api/environments", tags=["environments"])
    async def list_environments() -> dict[str, Any]:
        """The builtin environments (scene `{"builtin": name}`) and the formats an upload may have."""
        return {"builtins": list(ENVIRONMENT_BUILTINS), "formats": list(ENVIRONMENT_FORMATS),
                "max_bytes": limits.environment_bytes, "max_pixels": limits.environment_pixels}

    @app.post("/api/environments", tags=["environments"], status_code=201, response_model=EnvironmentInfo,
              responses={201: {"links": _links("environment_id", "get_environment", "get_environment_radiance")},
                         200: {"model": EnvironmentInfo, "description": "Already stored under this id"},
                         **responses(400, 413, 415, 503, 504, 507)})
    async def post_environment(file: Annotated[UploadFile, File(
            description=f"an equirectangular image: {', '.join(ENVIRONMENT_FORMATS)} (its bytes decide, not its name)")]
                               ) -> JSONResponse:
        """Upload an environment image; the id is the content id of its bytes. Scenes name it as
        ``{"environment": {"image": "env:<id>"}}``."""
        data = await file.read()
        if len(data) > limits.environment_bytes:
            raise ApiError(413, f"environment file is larger than the limit of {limits.environment_bytes} bytes",
                           "file")
        info = await job("ingest", "ingest_environment", data=data, max_pixels=limits.environment_pixels)
        created = await durable(store.put_environment, info["id"], info, data)
        return JSONResponse({**info, "image": f"env:{info['id']}"}, status_code=201 if created else 200)

    @app.get("/api/environments/{environment_id}", tags=["environments"], response_model=EnvironmentInfo,
             responses=responses(400, 404))
    async def get_environment(environment_id: ContentId) -> JSONResponse:
        """What is stored under an environment id: format and size (from its header) and its scene name."""
        info = await run_in_threadpool(store.environment_info, environment_id)
        if info is None:
            raise errors.not_found("environment")
        return JSONResponse({**info, "image": f"env:{environment_id}"})

    @app.get("/api/environments/{environment_id}/radiance", tags=["environments"], response_class=Response,
             responses={200: _OCTET, **responses(400, 404, 503, 504), **_NOT_MODIFIED})
    async def get_environment_radiance(environment_id: ContentId, request: Request) -> Response:
        """The decoded linear radiance (ndfshade.image/1: header, then float32 H×W×3, row 0 at +Y)."""
        async def make() -> bytes:
            return await job("ingest", "environment_radiance", data=await stored_environment(environment_id),
                             max_pixels=limits.environment_pixels)

        key = ("environment", CACHE_VERSION, environment_id)
        tag = etag(*key)
        if await unchanged(request, tag, store.has_environment, environment_id):
            return not_modified(tag)
        return Response(await cached(key, make), media_type="application/octet-stream", headers=validators(tag))

    @app.get("/api/builtin-environments/{name}/radiance", tags=["environments"], response_class=Response,
             responses={200: _OCTET, **responses(400, 503, 504), **_NOT_MODIFIED})
    async def get_builtin_environment_radiance(name: EnvironmentName, request: Request) -> Response:
        """A builtin environment's radiance in the same format (generated by code, 512×256)."""
        async def make() -> bytes:
            return await job("ingest", "environment_radiance", builtin=name, max_pixels=limits.environment_pixels)

        key = ("builtin-environment", CACHE_VERSION, name)
        tag = etag(*key)
        if httpcache.matches(request, tag):
            return not_modified(tag, _BUILTIN_CACHE)
        return Response(await cached(key, make), media_type="application/octet-stream",
                        headers=validators(tag, _BUILTIN_CACHE))

    def check_render_size(scene: Any) -> None:
        """A scene's image within the `render_pixels` limit, else a 400 naming `scene.width`."""
        if scene.width * scene.height > limits.render_pixels:
            raise InputError(f"image is {scene.width}×{scene.height}, above the limit of {limits.render_pixels} "
                             "pixels", "scene.width")

    async def scene_environment_file(scene: Any) -> dict:
        """`jobs.render`'s `environment_file` for a scene: the pixel limit and an uploaded environment's bytes."""
        environment_id = None if scene.environment is None else scene.environment.upload_id
        return {"max_pixels": limits.environment_pixels,
                "data": None if environment_id is None else
                await stored_environment(environment_id, "scene.environment.image")}

    @app.post("/api/render", tags=["render"], response_class=Response,
              responses={200: _OCTET, **responses(400, 404, 413, 415, 503, 504)},
              openapi_extra={"requestBody": {"required": True,
                                             "content": {"application/json": {"schema": RENDER_REQUEST_SCHEMA}}}})
    async def post_render(request: Request) -> Response:
        """A float32 render (ndfshade.image/1: header + H×W×4 linear RGB + coverage) in any tier."""
        obj = parse_json(await request.body(), limits)
        options = requests.render_options(obj)
        scene = nested("scene", parse_scene, obj["scene"])
        check_render_size(scene)
        if scene.environment is not None and options["tier"] == "reference" \
                and scene.width * scene.height > limits.environment_render_pixels:
            raise InputError(f"image is {scene.width}×{scene.height}, above the limit of "
                             f"{limits.environment_render_pixels} pixels for a reference render with an environment",
                             "scene.width")
        requests.check_material_size(obj["material"], limits, "material.")
        uploaded = None if scene.mesh.mesh_id is None else await stored_mesh(scene.mesh.mesh_id, "scene.mesh.id")
        environment_file = await scene_environment_file(scene)
        result = await job("render", "render", stoppable=options["tier"] in ("reference", "auto"),
                           scene=obj["scene"], material=obj["material"],
                           max_pixels=limits.image_pixels, mesh_file=uploaded, environment_file=environment_file,
                           **options)
        header = {"format": IMAGE_FORMAT, "width": result["width"], "height": result["height"], "channels": 4,
                  "dtype": "float32", "tier": result["tier"], "render_ms": result["render_ms"],
                  "variant": result["variant"]}
        if result["auto"] is not None:
            header["auto"] = result["auto"]
        head = canonical_json(header)
        return Response(len(head).to_bytes(4, "little") + head + result["pixels"],
                        media_type="application/octet-stream")

    @app.post("/api/auto", tags=["render"], responses=responses(400, 404, 413, 415, 503, 504),
              openapi_extra={"requestBody": {"required": True,
                                             "content": {"application/json": {"schema": AUTO_REQUEST_SCHEMA}}}})
    async def post_auto(request: Request) -> JSONResponse:
        """The auto tier's decision for a scene, without the render: the cheapest GL tier meeting
        `budget_db`, every tier's predicted PSNR, the measured PSNR where confirmed, and why.

        The decision is a function of the request (meshes and environments are named by content
        id), so it is derived bytes like a thumbnail: cached under the digest of the request's
        canonical JSON, made once however many views of one material ask at once."""
        obj = parse_json(await request.body(), limits)
        options = requests.auto_options(obj)
        scene = nested("scene", parse_scene, obj["scene"])
        check_render_size(scene)
        requests.check_material_size(obj["material"], limits, "material.")

        async def make() -> bytes:
            uploaded = None if scene.mesh.mesh_id is None else await stored_mesh(scene.mesh.mesh_id, "scene.mesh.id")
            decision = await job("render", "auto", stoppable=True, scene=obj["scene"], material=obj["material"],
                                 max_pixels=limits.image_pixels, mesh_file=uploaded,
                                 environment_file=await scene_environment_file(scene), **options)
            return JSONResponse(decision).body

        key = ("auto", CACHE_VERSION, hashlib.sha256(canonical_json(obj)).hexdigest())
        return Response(await cached(key, make), media_type="application/json")

    @app.post("/api/masking", tags=["analysis"], responses=responses(400, 413, 415, 503, 504),
              openapi_extra={"requestBody": {"required": True,
                                             "content": {"application/json": {"schema": FIT_REQUEST_SCHEMA}}}})
    async def post_masking(request: Request) -> JSONResponse:
        """The G1 table `"shadowing": "ndf"` renders with: G1 of the material's NDF at θ = 0…90° (and by azimuth for an anisotropic NDF)."""
        obj = parse_json(await request.body(), limits)
        require_object(obj, "", {"material"}, required={"material"})
        requests.check_material_size(obj["material"], limits, "material.")
        return JSONResponse(await job("render", "masking", material=obj["material"], max_pixels=limits.image_pixels))

    @app.post("/api/fit", tags=["analysis"], responses=responses(400, 413, 415, 503, 504),
              openapi_extra={"requestBody": {"required": True,
                                             "content": {"application/json": {"schema": FIT_REQUEST_SCHEMA}}}})
    async def post_fit(request: Request) -> JSONResponse:
        """Least-squares anisotropic GGX and Beckmann fits (alpha_x, alpha_y, rotation) of a material's NDF,
        with the relative L2 error of p and the PSNR of a render of each fit against the painting."""
        obj = parse_json(await request.body(), limits)
        require_object(obj, "", {"material"}, required={"material"})
        requests.check_material_size(obj["material"], limits, "material.")
        return JSONResponse(await job("render", "fit", material=obj["material"], max_pixels=limits.image_pixels))

    @app.get("/m/{material_id}", tags=["pages"], response_class=HTMLResponse, responses={
        **responses(400), 404: {"description": "No such material: an HTML page saying so",
                                "content": {"text/html": {"schema": {"type": "string"}}}}})
    async def share_page(material_id: ContentId, request: Request) -> HTMLResponse:
        """The editor opened on a stored material, with Open Graph / Twitter card preview tags; an HTML
        404 page when no such material is stored."""
        document = await run_in_threadpool(store.material_json, material_id)
        if document is None:
            return HTMLResponse(page.missing_material_page(material_id), status_code=404,
                                headers={"cache-control": "no-cache"})
        template = await run_in_threadpool(page.load_template, config.static_dir)
        return HTMLResponse(page.editor_page(template, config.public_url or _reached(request), material_id, document,
                                             await lineage(material_id)),
                            headers={"cache-control": "no-cache"})

    async def lineage(material_id: str) -> dict[str, Any]:
        """The parent ({"id", "name"} or None) and remix count of a stored material."""
        info = await run_in_threadpool(store.material_info, material_id)
        parent = info and info["parent"] and await run_in_threadpool(store.material_info, info["parent"])
        count = (await run_in_threadpool(store.remix_counts, [material_id])).get(material_id, 0)
        return {"parent": {"id": parent["id"], "name": parent["name"]} if parent else None, "remixes": count}

    @app.get("/embed/{material_id}", tags=["pages"], response_class=HTMLResponse, responses={
        **responses(400), 404: {"description": "No such material: an HTML page saying so",
                                "content": {"text/html": {"schema": {"type": "string"}}}}})
    async def embed_page(material_id: ContentId) -> HTMLResponse:
        """A minimal viewer of a stored material (orbit, no panels) for iframes on any site; the view of a
        share link rides in the same `#view=` fragment."""
        if not await run_in_threadpool(store.has_material, material_id):
            return HTMLResponse(page.missing_material_page(material_id), status_code=404,
                                headers={"cache-control": "no-cache"})
        template = await run_in_threadpool(page.load_template, config.static_dir, "embed.html")
        return HTMLResponse(page.boot_page(template, {"material_id": material_id}),
                            headers={"cache-control": "no-cache"})

    @app.get("/oembed", tags=["pages"], responses=responses(400, 404))
    async def get_oembed(request: Request, url: Annotated[str, Query(description="a share link of this server, "
                                                                                 "`{base}/m/{id}`")],
                         answer_format: Annotated[str, Query(alias="format",
                                                             description="json (the only format served)")] = "json",
                         maxwidth: Annotated[int | None, Query(ge=1)] = None,
                         maxheight: Annotated[int | None, Query(ge=1)] = None) -> JSONResponse:
        """oEmbed 1.0 for a share link: a `rich` answer whose html is an iframe of `/embed/{id}`, at most
        maxwidth × maxheight, with a thumbnail."""
        if answer_format != "json":
            raise ApiError(400, "only format=json is served", "format")
        base = (config.public_url or _reached(request)).rstrip("/")
        material_id, fragment = oembed.share_link_id(url, base)
        info = await run_in_threadpool(store.material_info, material_id)
        if info is None:
            raise errors.not_found("material", "url")
        answer = oembed.rich_answer(base, material_id, fragment, info["name"], maxwidth, maxheight,
                                    limits.thumbnail_min)
        return JSONResponse(answer, headers={"access-control-allow-origin": "*"})

    @app.get("/gallery", tags=["pages"], response_class=HTMLResponse)
    async def gallery_page() -> HTMLResponse:
        """Shared materials newest first, with thumbnails and names, paged by `GET /api/materials`."""
        template = await run_in_threadpool(page.load_template, config.static_dir, "gallery.html")
        return HTMLResponse(template, headers={"cache-control": "no-cache"})

    @app.get("/", include_in_schema=False)
    async def editor() -> HTMLResponse:
        template = await run_in_threadpool(page.load_template, config.static_dir)
        return HTMLResponse(page.editor_page(template, "/"), headers={"cache-control": "no-cache"})

    @app.get("/examples/three.html", include_in_schema=False)
    async def three_example() -> HTMLResponse:
        """An ndfshade material (?m=<id or share link>) on a three.js scene, through NdfMaterial."""
        found = await run_in_threadpool(examples.three_example, config.static_dir)
        if found is None or three_dir() is None:
            raise ApiError(404, "the three.js example needs three.js, which `make setup` installs (npm ci)")
        return HTMLResponse(found[0], headers={"cache-control": "no-cache", "content-security-policy": found[1]})

    @app.get("/docs", include_in_schema=False)
    async def docs() -> HTMLResponse:
        return docs_response()

    app.mount(ASSETS_URL, RevalidatedStaticFiles(directory=ASSETS_DIR), name="docs-assets")
    if config.static_dir.is_dir():
        app.mount("/static", RevalidatedStaticFiles(directory=config.static_dir), name="static")
    three = three_dir()
    if three is not None:   # three.js for static/js/three/ndf-material.js and its example page
        app.mount("/vendor/three", RevalidatedStaticFiles(directory=three), name="three")
    return app


def _shared_services(url: str, limits: Limits) -> tuple[Any, Any]:
    """The job queue and the shared derived-bytes table on the database at `url` (imported here: the
    embedded server never loads procrastinate)."""
    from .queue_client import JobQueue
    from .shared_cache import SharedCache

    return JobQueue(url, limits), SharedCache(url)


def _reached(request: Request) -> str:
    """The base URL of the address this connection reached (the listening socket's, not the Host header)."""
    host, port = request.scope.get("server") or ("127.0.0.1", None)
    shown = f"[{host}]" if ":" in host else host
    default = {"http": 80, "https": 443}.get(request.url.scheme)
    return f"{request.url.scheme}://{shown}" + ("" if port in (None, default) else f":{port}")


def _links(parameter: str, *operations: str) -> dict[str, dict]:
    """OpenAPI links: the answer's `id` feeds `parameter` of each operation (for clients and fuzzers)."""
    return {operation: {"operationId": operation, "parameters": {parameter: "$response.body#/id"}}
            for operation in operations}
