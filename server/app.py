"""The FastAPI application: routes of DESIGN §4 over the store, the disk cache and the worker pool.

`create_app(config)` builds an app whose state all lives under ``config.data_dir``:
``store.sqlite3`` (materials, images, meshes) and ``cache/`` (thumbnails, packed meshes,
rebuildable). Heavy or untrusted work (rendering, mesh parsing and packing) runs in the
render worker processes; the server process validates, stores and serves.
"""

import asyncio
import base64
import hashlib
import re
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, AsyncIterator, Awaitable, Callable, Literal

from fastapi import FastAPI, File, Query, Request, UploadFile
from fastapi import Path as PathParam
from fastapi.concurrency import run_in_threadpool
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel

from ndfshade_core.builtin_meshes import BUILDERS
from ndfshade_core.errors import InputError
from ndfshade_core.fields import read_bool, read_str, require_object
from ndfshade_core.mesh_limits import FORMATS as MESH_FORMATS
from ndfshade_core.mesh_limits import normalize_type
from ndfshade_core.material import DATA_URI_PREFIX, canonical_json
from ndfshade_core.render import RenderOptions
from ndfshade_core.scene import MESH_PARAMETERS, parse_scene
from ndfshade_core.shading import TIERS
from ndfshade_core.thumbnails import THUMBNAIL_MESHES

from . import errors, page
from .cache import DiskCache
from .errors import ApiError, error_response, responses
from .jsonbody import parse_json
from .limits import Limits
from .middleware import CSP, BodyLimit, SecurityHeaders
from .schemas import MATERIAL_SCHEMA, RENDER_REQUEST_SCHEMA
from .store import Store
from .jobs import nested
from .workers import JobFailed, JobTimeout, PoolBusy, WorkerCrashed, WorkerPool

STATIC_DIR = Path(__file__).resolve().parent.parent / "static"
MESH_ATTRIBUTES = ("normal", "uv", "tangent")
GL_TIERS = tuple(tier for tier in TIERS if tier != "reference")
CACHE_VERSION = 1
MULTIPART_OVERHEAD = 64 * 1024
IMAGE_FORMAT = "ndfshade.image/1"
_ID_PATTERN = "^[0-9a-f]{32}$"

ContentId = Annotated[str, PathParam(pattern=_ID_PATTERN, description="content id: 32 lowercase hex digits")]
MeshName = Literal[tuple(BUILDERS)]  # type: ignore[valid-type]
ThumbnailMesh = Literal[tuple(THUMBNAIL_MESHES)]  # type: ignore[valid-type]
GLTier = Literal[GL_TIERS]  # type: ignore[valid-type]
_OCTET = {"content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}}}
_PNG = {"content": {"image/png": {"schema": {"type": "string", "format": "binary"}}}}


@dataclass(frozen=True)
class ServerConfig:
    """Where the server keeps its state, which editor it serves, and its limits."""

    data_dir: Path
    limits: Limits = field(default_factory=Limits)
    static_dir: Path = STATIC_DIR


class Created(BaseModel):
    """Answer to a store request: the content id (and, for materials, the share URL)."""

    id: str
    url: str | None = None


class MeshCreated(BaseModel):
    """Answer to a mesh upload."""

    id: str
    vertex_count: int
    face_count: int


class SingleFlight:
    """Run one coroutine per key at a time; concurrent callers with the same key share its result."""

    def __init__(self) -> None:
        self._running: dict[tuple, asyncio.Future] = {}

    async def run(self, key: tuple, factory: Callable[[], Awaitable[Any]]) -> Any:
        task = self._running.get(key)
        if task is None:
            task = asyncio.ensure_future(factory())
            self._running[key] = task
            task.add_done_callback(lambda _: self._running.pop(key, None))
        return await asyncio.shield(task)


def create_app(config: ServerConfig) -> FastAPI:
    """The application; the worker pools start and stop with its lifespan."""
    limits = config.limits
    store = Store(config.data_dir)
    cache = DiskCache(config.data_dir / "cache", limits.cache_bytes)
    pools = {"render": WorkerPool("render", limits.workers, limits.queue, limits.render_timeout_s),
             "ingest": WorkerPool("ingest", limits.ingest_workers, limits.queue, limits.ingest_timeout_s)}
    flights = SingleFlight()

    @asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        for pool in pools.values():
            pool.start()
        try:
            yield
        finally:
            for pool in pools.values():
                await run_in_threadpool(pool.close)

    app = FastAPI(title="ndfshade", version="1", lifespan=lifespan, docs_url=None, redoc_url=None,
                  generate_unique_id_function=lambda route: route.name,
                  description="Paint NDFs, shade meshes, share materials. Errors are JSON "
                              "`{\"error\": message, \"field\": field}`.")
    app.state.store, app.state.pools, app.state.config = store, pools, config
    errors.install(app)
    _install_worker_errors(app)
    app.add_middleware(BodyLimit, limit_for=_body_limits(limits))
    app.add_middleware(SecurityHeaders)

    async def job(key: tuple | None, role: str, kind: str, **payload: Any) -> Any:
        """Run a worker job, shared with concurrent identical requests, cached on disk if keyed."""
        if key is None:
            return await pools[role].run(kind, **payload)

        async def compute() -> Any:
            result = await pools[role].run(kind, **payload)
            await run_in_threadpool(cache.put, key, result)
            return result

        cached = await run_in_threadpool(cache.get, key)
        return cached if cached is not None else await flights.run(key, compute)

    async def stored_material(material_id: str) -> dict[str, Any]:
        document = await run_in_threadpool(store.material_json, material_id)
        if document is None:
            raise errors.not_found("material")
        return document

    def mesh_file(file_type: str, data: bytes) -> dict[str, Any]:
        """A mesh file as a worker job argument, with the limits it is parsed under."""
        return {"file_type": file_type, "data": data, "max_bytes": limits.mesh_bytes,
                "max_triangles": limits.triangles}

    async def stored_mesh(mesh_id: str, field_name: str = "id") -> dict[str, Any]:
        found = await run_in_threadpool(store.mesh, mesh_id)
        if found is None:
            raise errors.not_found("mesh", field_name)
        return mesh_file(*found)

    @app.get("/healthz", tags=["service"])
    async def healthz() -> dict[str, Any]:
        """Liveness: 200 while the server answers, with the state of the render and ingest pools."""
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
                         **responses(400, 413)},
              openapi_extra={"requestBody": {"required": True,
                                             "content": {"application/json": {"schema": MATERIAL_SCHEMA}}}})
    async def post_material(request: Request) -> JSONResponse:
        """Store a material (images as PNG data URIs); 201 when new, 200 when already stored."""
        obj = parse_json(await request.body(), limits)
        _check_material_size(obj, limits)
        ingested = await job(None, "ingest", "ingest_material", material=obj, max_pixels=limits.image_pixels)
        material_id = ingested["id"]
        created = await run_in_threadpool(store.put_material, material_id, ingested["document"])
        return JSONResponse({"id": material_id, "url": f"/m/{material_id}"}, status_code=201 if created else 200)

    @app.get("/api/materials/{material_id}", tags=["materials"], responses={
        200: {"content": {"application/json": {"schema": MATERIAL_SCHEMA}}}, **responses(400, 404)})
    async def get_material(material_id: ContentId) -> Response:
        """The stored material JSON, exactly as stored (canonical, images as data URIs)."""
        document = await stored_material(material_id)
        return Response(canonical_json(document), media_type="application/json", headers=_IMMUTABLE)

    @app.get("/api/materials/{material_id}/ndf.png", tags=["materials"], response_class=Response,
             responses={200: _PNG, **responses(400, 404)})
    async def get_ndf_png(material_id: ContentId) -> Response:
        """The material's NDF image, byte for byte as uploaded."""
        data = await run_in_threadpool(store.material_image, material_id)
        if data is None:
            raise errors.not_found("material")
        return Response(data, media_type="image/png", headers=_IMMUTABLE)

    @app.get("/api/materials/{material_id}/thumbnail.png", tags=["materials"], response_class=Response,
             responses={200: _PNG, **responses(400, 404, 503, 504)})
    async def get_thumbnail(material_id: ContentId,
                            size: Annotated[int, Query(ge=limits.thumbnail_min, le=limits.thumbnail_max)] = 256,
                            mesh: ThumbnailMesh = "sphere", tier: GLTier = "pixel") -> Response:
        """A PNG of the material on a builtin mesh, rendered by a GL worker, cached on disk."""
        key = ("thumbnail", CACHE_VERSION, material_id, size, mesh, tier)
        cached = await run_in_threadpool(cache.get, key)
        if cached is None:
            document = await stored_material(material_id)
            cached = await job(key, "render", "thumbnail", material=document, size=size, mesh=mesh, tier=tier,
                               max_pixels=limits.image_pixels)
        return Response(cached, media_type="image/png", headers={"cache-control": "public, max-age=86400"})

    @app.post("/api/meshes", tags=["meshes"], status_code=201, response_model=MeshCreated,
              responses={201: {"links": _links("mesh_id", "get_mesh")},
                         200: {"model": MeshCreated, "description": "Already stored under this id",
                               "links": _links("mesh_id", "get_mesh")},
                         **responses(400, 413, 503, 504)})
    async def post_mesh(file: Annotated[UploadFile, File(description=f"mesh file: {', '.join(MESH_FORMATS)}")]
                        ) -> JSONResponse:
        """Upload a mesh (the file name's extension gives its format); the id is its content id."""
        file_type = _mesh_type(file.filename)
        data = await file.read()
        if len(data) > limits.mesh_bytes:
            raise ApiError(413, f"mesh file is larger than the limit of {limits.mesh_bytes} bytes", "file")
        if not data:
            raise InputError("mesh file is empty", "file")
        info = await job(None, "ingest", "ingest_mesh", mesh_file=mesh_file(file_type, data))
        created = await run_in_threadpool(store.put_mesh, info["id"], file_type, data)
        return JSONResponse(info, status_code=201 if created else 200)

    @app.get("/api/meshes/{mesh_id}", tags=["meshes"], response_class=Response,
             responses={200: _OCTET, **responses(400, 404, 503, 504)})
    async def get_mesh(mesh_id: ContentId, attributes: str = Query("", description=_ATTRIBUTES_HELP),
                       tangent_axis: str = Query("0,1,0", description="axis for tangents: x,y,z")) -> Response:
        """Packed vertex/index buffers of an uploaded mesh (ndfshade.mesh/1 wire format)."""
        wanted, axis = _attributes(attributes), _axis(tangent_axis, attributes)
        key = ("packed", CACHE_VERSION, mesh_id, wanted, axis)
        cached = await run_in_threadpool(cache.get, key)
        if cached is None:
            cached = await job(key, "ingest", "pack_uploaded", mesh_file=await stored_mesh(mesh_id),
                               attributes=list(wanted), tangent_axis=list(axis))
        return Response(cached, media_type="application/octet-stream", headers=_IMMUTABLE)

    @app.get("/api/builtin-meshes/{name}", tags=["meshes"], response_class=Response,
             responses={200: _OCTET, **responses(400, 404, 503, 504)},
             openapi_extra={"parameters": _builtin_parameters()})
    async def get_builtin_mesh(name: MeshName, request: Request,
                               attributes: str = Query("", description=_ATTRIBUTES_HELP),
                               tangent_axis: str = Query("0,1,0", description="axis for tangents: x,y,z")
                               ) -> Response:
        """Packed buffers of a builtin mesh; its parameters (e.g. `subdivisions`) are query parameters."""
        wanted, axis = _attributes(attributes), _axis(tangent_axis, attributes)
        spec = _builtin_spec(name, request.query_params)
        key = ("builtin", CACHE_VERSION, tuple(sorted(spec.items())), wanted, axis)
        data = await job(key, "ingest", "pack_builtin", mesh=spec, attributes=list(wanted), tangent_axis=list(axis))
        return Response(data, media_type="application/octet-stream", headers={"cache-control": "public, max-age=3600"})

    @app.post("/api/render", tags=["render"], response_class=Response,
              responses={200: _OCTET, **responses(400, 404, 413, 503, 504)},
              openapi_extra={"requestBody": {"required": True,
                                             "content": {"application/json": {"schema": RENDER_REQUEST_SCHEMA}}}})
    async def post_render(request: Request) -> Response:
        """A float32 render (ndfshade.image/1: header + H×W×4 linear RGB + coverage) in any tier."""
        obj = parse_json(await request.body(), limits)
        request_fields = _render_request(obj)
        scene = nested("scene", parse_scene, obj["scene"])
        if scene.width * scene.height > limits.render_pixels:
            raise InputError(f"image is {scene.width}×{scene.height}, above the limit of {limits.render_pixels} "
                             "pixels", "scene.width")
        _check_material_size(obj["material"], limits, "material.")
        mesh_file = None if scene.mesh.mesh_id is None else await stored_mesh(scene.mesh.mesh_id, "scene.mesh.id")
        result = await job(None, "render", "render", scene=obj["scene"], material=obj["material"],
                           max_pixels=limits.image_pixels, mesh_file=mesh_file, **request_fields)
        header = {"format": IMAGE_FORMAT, "width": result["width"], "height": result["height"], "channels": 4,
                  "dtype": "float32", "tier": request_fields["tier"], "render_ms": result["render_ms"]}
        head = canonical_json(header)
        return Response(len(head).to_bytes(4, "little") + head + result["pixels"],
                        media_type="application/octet-stream")

    @app.get("/m/{material_id}", tags=["pages"], response_class=HTMLResponse, responses=responses(400, 404))
    async def share_page(material_id: ContentId, request: Request) -> HTMLResponse:
        """The editor opened on a stored material, with Open Graph / Twitter card preview tags."""
        document = await stored_material(material_id)
        template = await run_in_threadpool(page.load_template, config.static_dir)
        return HTMLResponse(page.editor_page(template, str(request.base_url), material_id, document),
                            headers={"cache-control": "no-cache"})

    @app.get("/", include_in_schema=False)
    async def editor() -> HTMLResponse:
        template = await run_in_threadpool(page.load_template, config.static_dir)
        return HTMLResponse(page.editor_page(template, "/"), headers={"cache-control": "no-cache"})

    docs_page = get_swagger_ui_html(openapi_url="/openapi.json", title="ndfshade API")
    docs_csp = _docs_csp(docs_page.body)

    @app.get("/docs", include_in_schema=False)
    async def docs() -> HTMLResponse:
        return HTMLResponse(docs_page.body, headers={"content-security-policy": docs_csp})

    if config.static_dir.is_dir():
        app.mount("/static", StaticFiles(directory=config.static_dir), name="static")
    return app


_IMMUTABLE = {"cache-control": "public, max-age=31536000, immutable"}
_ATTRIBUTES_HELP = "comma list of extra vertex attributes: normal, uv, tangent (position and indices always)"


def _links(parameter: str, *operations: str) -> dict[str, dict]:
    """OpenAPI links: the answer's `id` feeds `parameter` of each operation (for clients and fuzzers)."""
    return {operation: {"operationId": operation, "parameters": {parameter: "$response.body#/id"}}
            for operation in operations}


def _install_worker_errors(app: FastAPI) -> None:
    """Map the pool's failures to 503/504/500 JSON answers; the server keeps serving."""

    @app.exception_handler(PoolBusy)
    async def _busy(_: Request, exc: PoolBusy) -> JSONResponse:
        return error_response(503, str(exc), None, {"retry-after": str(exc.retry_after)})

    @app.exception_handler(WorkerCrashed)
    async def _crashed(_: Request, exc: WorkerCrashed) -> JSONResponse:
        return error_response(503, str(exc), None, {"retry-after": "1"})

    @app.exception_handler(JobTimeout)
    async def _timeout(_: Request, exc: JobTimeout) -> JSONResponse:
        return error_response(504, str(exc))

    @app.exception_handler(JobFailed)
    async def _failed(_: Request, exc: JobFailed) -> JSONResponse:
        return error_response(500, f"render failed: {exc}")

    @app.exception_handler(Exception)
    async def _unexpected(_: Request, exc: Exception) -> JSONResponse:
        return error_response(500, f"internal error ({type(exc).__name__})", None,
                              {"content-security-policy": CSP})


def _body_limits(limits: Limits) -> Callable[[str, str], int | None]:
    def limit_for(method: str, path: str) -> int | None:
        if method in ("GET", "HEAD", "OPTIONS", "DELETE"):
            return None
        if path == "/api/meshes":
            return limits.mesh_bytes + MULTIPART_OVERHEAD
        return limits.json_bytes
    return limit_for


def _check_material_size(obj: Any, limits: Limits, prefix: str = "") -> None:
    """Name length and embedded image sizes, checked before any image is decoded."""
    if not isinstance(obj, dict):
        return  # parse_material names the problem
    name = obj.get("name")
    if isinstance(name, str) and len(name) > limits.name_length:
        raise InputError(f"is longer than {limits.name_length} characters", f"{prefix}name")
    ndf = obj.get("ndf")
    images = {"ndf.image": ndf.get("image") if isinstance(ndf, dict) else None,
              "diffuse_texture": obj.get("diffuse_texture")}
    for field_name, uri in images.items():
        if isinstance(uri, str) and uri.startswith(DATA_URI_PREFIX):
            decoded = (len(uri) - len(DATA_URI_PREFIX)) * 3 // 4
            if decoded > limits.image_bytes:
                raise InputError(f"image is about {decoded} bytes, above the limit of {limits.image_bytes}",
                                 f"{prefix}{field_name}")


def _render_request(obj: Any) -> dict[str, Any]:
    require_object(obj, "", {"scene", "material", "tier", "clamp_s", "vertex_ndf_coords"},
                   required={"scene", "material"})
    tier = read_str(obj.get("tier", "pixel"), "tier", 20, TIERS)
    fields = {"tier": tier, "clamp_s": read_bool(obj.get("clamp_s", False), "clamp_s"),
              "vertex_ndf_coords": read_bool(obj.get("vertex_ndf_coords", False), "vertex_ndf_coords")}
    if fields["vertex_ndf_coords"] and tier != "vertex":
        raise InputError("applies to tier vertex only", "vertex_ndf_coords")
    RenderOptions(**fields)
    return fields


def _mesh_type(filename: str | None) -> str:
    """The mesh format from the upload's file name extension (archives and unknown types refused)."""
    return normalize_type(Path(filename or "").suffix)


def _attributes(text: str) -> tuple[str, ...]:
    names = {part.strip() for part in text.split(",") if part.strip()}
    unknown = sorted(names - set(MESH_ATTRIBUTES))
    if unknown:
        raise InputError(f"unknown attribute {unknown[0]!r} (use {', '.join(MESH_ATTRIBUTES)})", "attributes")
    return tuple(name for name in MESH_ATTRIBUTES if name in names)


def _axis(text: str, attributes: str) -> tuple[float, float, float]:
    """The tangent axis (only part of the cache key when tangents are asked for)."""
    if "tangent" not in attributes:
        return (0.0, 1.0, 0.0)
    from ndfshade_core.fields import read_vec3

    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise InputError("must be three comma-separated numbers", "tangent_axis") from None
    axis = read_vec3(values, "tangent_axis", -1e6, 1e6)
    if sum(c * c for c in axis) < 1e-12:
        raise InputError("must not be the zero vector", "tangent_axis")
    return axis


def _builtin_spec(name: str, query: Any) -> dict[str, Any]:
    """Scene-JSON mesh spec from query parameters, validated like scene JSON."""
    allowed = MESH_PARAMETERS[name]
    spec: dict[str, Any] = {"builtin": name}
    for key, text in query.items():
        if key in ("attributes", "tangent_axis"):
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


def _builtin_parameters() -> list[dict[str, Any]]:
    """OpenAPI entries for every builtin mesh parameter (each applies to the meshes that have it)."""
    seen: dict[str, dict[str, Any]] = {}
    for mesh, parameters in MESH_PARAMETERS.items():
        for key, (kind, low, high) in parameters.items():
            entry = seen.setdefault(key, {"name": key, "in": "query", "required": False, "meshes": []})
            entry["meshes"].append(mesh)
            entry["schema"] = {"type": "integer" if kind is int else "number"}
    return [{"name": e["name"], "in": "query", "required": False, "schema": e["schema"],
             "description": f"parameter of: {', '.join(e['meshes'])}"} for e in seen.values()]


def _docs_csp(body: bytes) -> str:
    """CSP for Swagger UI: its CDN assets plus the hash of its one inline script."""
    scripts = re.findall(rb"<script>(.*?)</script>", body, re.DOTALL)
    hashes = " ".join(f"'sha256-{base64.b64encode(hashlib.sha256(s).digest()).decode()}'" for s in scripts)
    cdn = "https://cdn.jsdelivr.net"
    return (f"default-src 'self'; script-src 'self' {cdn} {hashes}; style-src 'self' {cdn}; "
            f"img-src 'self' data: https://fastapi.tiangolo.com; connect-src 'self'; object-src 'none'; "
            f"base-uri 'none'; frame-ancestors 'none'")

