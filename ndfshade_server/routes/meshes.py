"""Mesh routes: upload one (with its glTF resources), and packed vertex buffers of uploaded and builtin meshes."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, File, Form, Request, UploadFile
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel

from ndfshade_core.mesh.limits import FORMATS as MESH_FORMATS

from ..cache.disk import CACHE_VERSION
from ..http import caching, requests
from ..http.caching import etag, not_modified, validators
from ..http.errors import ApiError, responses
from ..services import Shared
from .answers import BUILTIN_CACHE, NOT_MODIFIED, OCTET, links
from .params import Attributes, ContentId, MeshName, TangentAxis

router = APIRouter(tags=["meshes"])
PACKED_HEADER_PEEK = 64 * 1024
"""Bytes read ahead of a streamed packed mesh for its header (a short JSON: the attribute list and counts)."""

_FORM = {
    "up_axis": "the file's up axis: y (default) or z (rotated to Y-up)",
    "recenter": "true: move the mesh's centre to the origin and scale it to radius 1 (default false)",
    "smooth_angle_deg": "0 to 180: recompute normals, smooth across edges bending less than this many degrees, "
    "split vertices at sharper ones (default: keep the file's normals)",
    "flip_normals": "true: reverse the winding and the normals, for inside-out files (default false)",
}


class MeshCreated(BaseModel):
    """Answer to a mesh upload: `resources` are the uploaded files the mesh file uses, `ignored` the others."""

    id: str
    vertex_count: int
    face_count: int
    resources: list[str]
    ignored: list[str]


@router.post(
    "/api/meshes",
    status_code=201,
    response_model=MeshCreated,
    responses={
        201: {"links": links("mesh_id", "get_mesh")},
        200: {
            "model": MeshCreated,
            "description": "Already stored under this id",
            "links": links("mesh_id", "get_mesh"),
        },
        **responses(400, 413, 415, 503, 504, 507),
    },
)
async def post_mesh(
    shared: Shared,
    file: Annotated[
        list[UploadFile],
        File(
            description=f"the mesh file ({', '.join(MESH_FORMATS)}); "
            "for a glTF, also the files its uris name, as more "
            "`file` parts"
        ),
    ],
    up_axis: Annotated[str | None, Form(description=_FORM["up_axis"])] = None,
    recenter: Annotated[str | None, Form(description=_FORM["recenter"])] = None,
    smooth_angle_deg: Annotated[str | None, Form(description=_FORM["smooth_angle_deg"])] = None,
    flip_normals: Annotated[str | None, Form(description=_FORM["flip_normals"])] = None,
) -> JSONResponse:
    """Upload a mesh (the file name's extension gives its format) with options; the id is its content id.

    Same bytes with other options are another mesh. A glTF's relative uris are resolved only
    among the uploaded `file` parts, by exact name (relative to the mesh file's folder).
    """
    limits = shared.limits
    parts = [(part.filename, await part.read()) for part in file]
    if sum(len(data) for _, data in parts) > limits.mesh_bytes:
        raise ApiError(413, f"mesh files are larger than the limit of {limits.mesh_bytes} bytes", "file")
    upload = requests.mesh_upload(
        parts,
        {"up_axis": up_axis, "recenter": recenter, "smooth_angle_deg": smooth_angle_deg, "flip_normals": flip_normals},
    )
    info = await shared.job("ingest", "ingest_mesh", mesh_file=shared.mesh_file(*upload.stored()))
    kept = upload.keeping(info["resources"])
    created = await shared.durable(shared.store.put_mesh, info["id"], *kept.stored())
    info["ignored"] = kept.ignored([name for name, _ in parts if name is not None])
    return JSONResponse(info, status_code=201 if created else 200)


@router.get(
    "/api/meshes/{mesh_id}",
    response_class=Response,
    responses={
        200: {
            **OCTET,
            "headers": {
                "X-Absent-Attributes": {
                    "description": "comma list of asked-for attributes the mesh does not have (left out)",
                    "schema": {"type": "string"},
                }
            },
        },
        **responses(400, 404, 503, 504),
        **NOT_MODIFIED,
    },
)
async def get_mesh(
    mesh_id: ContentId,
    request: Request,
    shared: Shared,
    attributes: Attributes = "",
    tangent_axis: TangentAxis = "0,1,0",
) -> Response:
    """Packed vertex/index buffers of an uploaded mesh (ndfshade.mesh/1 wire format).

    Asked-for attributes the mesh lacks (`uv` without texture coordinates) are left out and
    named in the `X-Absent-Attributes` header; the body's header lists those present.
    """
    wanted = requests.attributes(attributes)
    axis = requests.tangent_axis(tangent_axis, wanted)

    async def make() -> bytes:
        return await shared.job(
            "ingest",
            "pack_uploaded",
            mesh_file=await shared.stored_mesh(mesh_id),
            attributes=list(wanted),
            tangent_axis=list(axis),
        )

    key = ("packed", CACHE_VERSION, mesh_id, wanted, axis)
    tag = etag(*key)
    if await shared.unchanged(request, tag, shared.store.has_mesh, mesh_id):
        return not_modified(tag)
    answer = await shared.streamed(key, make, "application/octet-stream", validators(tag))
    absent = requests.absent_attributes(await answer.peek(PACKED_HEADER_PEEK), wanted)
    if absent:
        answer.headers["x-absent-attributes"] = ",".join(absent)
    return answer


@router.get(
    "/api/builtin-meshes/{name}",
    response_class=Response,
    responses={200: OCTET, **responses(400, 404, 503, 504), **NOT_MODIFIED},
    openapi_extra={"parameters": requests.builtin_parameters_openapi()},
)
async def get_builtin_mesh(
    name: MeshName, request: Request, shared: Shared, attributes: Attributes = "", tangent_axis: TangentAxis = "0,1,0"
) -> Response:
    """Packed buffers of a builtin mesh; its parameters (e.g. `subdivisions`) are query parameters."""
    wanted = requests.attributes(attributes)
    axis = requests.tangent_axis(tangent_axis, wanted)
    spec = requests.builtin_spec(name, request.query_params)

    async def make() -> bytes:
        return await shared.job("ingest", "pack_builtin", mesh=spec, attributes=list(wanted), tangent_axis=list(axis))

    key = ("builtin", CACHE_VERSION, tuple(sorted(spec.items())), wanted, axis)
    tag = etag(*key)
    if caching.matches(request, tag):
        return not_modified(tag, BUILTIN_CACHE)
    return await shared.streamed(key, make, "application/octet-stream", validators(tag, BUILTIN_CACHE))
