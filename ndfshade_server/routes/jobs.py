"""Long jobs over HTTP: start a path-traced final render or a paint-by-example solve, follow its
progress, cancel it, fetch its result.

``POST /api/jobs/pathtraced`` and ``POST /api/jobs/infer`` answer 202 with the job's id and status
URL at once; the job runs on a render worker, reporting after every chunk of samples or step of the
solve (`queue.progress`), and its result (float .npy and OpenEXR and a tone-mapped PNG; the solve's
JSON) goes into the derived-bytes cache under the job's id, the digest of everything it depends on.
So an identical request is answered done at once (200), and a request identical to a running one
joins it. Jobs are held by `queue.board.JobBoard`.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any, Awaitable, Callable

from fastapi import APIRouter, Path
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse, Response

from ndfshade_core.errors import InputError
from ndfshade_core.material import canonical_json
from ndfshade_core.scene import parse_scene, scene_to_json

from ..cache.disk import CACHE_VERSION
from ..http import requests
from ..http.errors import ApiError, error_response, not_found, responses
from ..http.jsonbody import LimitedJsonRoute
from ..http.models import InferRequest, PathtracedRequest
from ..queue.board import LongJob, TooManyJobs
from ..queue.jobs import nested
from ..queue.progress import Tracking
from ..services import Services, Shared
from .answers import OCTET, PNG
from .infer import infer_payload
from .render import scene_environment_file, scene_mesh_file

MEDIA_TYPES = {"npy": "application/octet-stream", "exr": "image/x-exr", "png": "image/png", "json": "application/json"}
IMAGES = ("npy", "exr", "png")
JOB_ID = Path(pattern="^[0-9a-f]{32}$", description="the job's id (the digest of what it renders)")
JOB_STATUS = {
    "description": "The job: `{id, state: queued|running|done|failed|cancelled, progress (0…1), phrase, eta_s, "
    "status_url, result (URLs, when done: a render's {npy, exr, png}, a solve's {json}), "
    "error: {message, field} (when failed)}`",
    "content": {"application/json": {}},
}

router = APIRouter(route_class=LimitedJsonRoute)


@router.post(
    "/api/jobs/pathtraced",
    tags=["jobs"],
    status_code=202,
    responses={200: JOB_STATUS, 202: JOB_STATUS, **responses(400, 404, 413, 415, 503)},
)
async def post_pathtraced(body: PathtracedRequest, shared: Shared) -> JSONResponse:
    """Start a path-traced render of `scene` with `material` (`ndfshade render --tier pathtraced`) at `size`,
    `spp` samples per pixel and `max_depth`: 202 and the job's status, or 200 when the same render is
    already done. 429 + Retry-After past `jobs_in_flight` jobs."""
    limits = shared.limits
    fields = ("size", "size") if isinstance(body.size, int) else ("size[0]", "size[1]")
    width, height = (_at_most(side, field, limits.pathtraced_size) for side, field in zip(body.sides(), fields))
    spp = _at_most(body.spp, "spp", limits.pathtraced_spp)
    max_depth = _at_most(body.max_depth, "max_depth", limits.pathtraced_depth)
    tone_map = body.tone_map
    scene_json = scene_to_json(nested("scene", parse_scene, {**body.scene, "width": width, "height": height}))
    scene = nested("scene", parse_scene, scene_json)
    requests.check_material_size(body.material, limits, "material.")
    try:
        material = await shared.job("ingest", "ingest_material", material=body.material, max_pixels=limits.image_pixels)
    except InputError as exc:
        raise InputError(exc.message, f"material.{exc.field}" if exc.field else "material") from None
    mesh_file = await scene_mesh_file(shared, scene)
    environment_file = await scene_environment_file(shared, scene)
    render = {
        "scene": scene_json,
        "material": material["document"],
        "spp": spp,
        "max_depth": max_depth,
        "chunk_rays": limits.pathtraced_chunk_rays,
        "tone_map": tone_map,
    }
    job_id = hashlib.sha256(canonical_json({"kind": "pathtraced", **render})).hexdigest()[:32]

    async def work(tracking: Tracking) -> None:
        result = await shared.job(
            "render",
            "pathtraced",
            stoppable=True,
            tracking=tracking,
            max_pixels=limits.image_pixels,
            mesh_file=mesh_file,
            environment_file=environment_file,
            **render,
        )
        meta = {key: result[key] for key in ("width", "height", "render_ms", "variant")} | {"spp": spp}
        await _store(shared, job_id, {name: result[name] for name in IMAGES}, meta)

    return await _begin(shared, job_id, "path-traced", work)


@router.post(
    "/api/jobs/infer",
    tags=["jobs"],
    status_code=202,
    responses={200: JOB_STATUS, 202: JOB_STATUS, **responses(400, 413, 415, 503)},
)
async def post_infer_job(body: InferRequest, shared: Shared) -> JSONResponse:
    """`POST /api/infer` as a long job: its progress names each step of the solve (building the system,
    each channel's active-set rounds, the re-render); when done, `result.json` is /api/infer's answer."""
    limits = shared.limits
    payload = infer_payload(body, limits)
    described = {key: value for key, value in payload.items() if not isinstance(value, bytes)}
    files = {key: hashlib.sha256(value).hexdigest() for key, value in payload.items() if isinstance(value, bytes)}
    job_id = hashlib.sha256(canonical_json({"kind": "infer", **described, "files": files})).hexdigest()[:32]

    async def work(tracking: Tracking) -> None:
        result = await shared.job("render", "infer_job", stoppable=True, tracking=tracking, **payload)
        await _store(shared, job_id, {"json": canonical_json(result)}, {"report": result["report"]})

    return await _begin(shared, job_id, "infer", work)


@router.get("/api/jobs/{job_id}", tags=["jobs"], responses={200: JOB_STATUS, **responses(404)})
async def get_job(shared: Shared, job_id: str = JOB_ID) -> JSONResponse:
    """A long job's state and progress (its result's URLs once done); 404 for an id never started here
    whose result is not cached."""
    return JSONResponse(await _status(shared, job_id), headers={"cache-control": "no-store"})


@router.delete("/api/jobs/{job_id}", tags=["jobs"], responses={200: JOB_STATUS, **responses(404)})
async def delete_job(shared: Shared, job_id: str = JOB_ID) -> JSONResponse:
    """Cancel a queued or running job: answered once it has stopped (between chunks of samples, or by
    its worker being replaced past `cancel_grace_s`), state `cancelled`; a finished job is left as it is."""
    await shared.board.cancel(job_id)
    return JSONResponse(await _status(shared, job_id))


@router.get(
    "/api/jobs/{job_id}/result.{name}",
    tags=["jobs"],
    response_class=Response,
    responses={
        200: {"content": {**OCTET["content"], **PNG["content"], "image/x-exr": {}, "application/json": {}}},
        **responses(404),
    },
)
async def get_result(
    shared: Shared, job_id: str = JOB_ID, name: str = Path(pattern="^(npy|exr|png|json)$")
) -> Response:
    """A done job's result: a render's `npy` (float32 H×W×4, linear RGB and coverage, row 0 at the top, as
    `render --raw` writes), `exr` (the same as OpenEXR float RGBA) or `png` (tone-mapped for display); a
    solve's `json` (`{"material", "report"}`, as POST /api/infer answers)."""
    data = await run_in_threadpool(shared.cache.get, _key(job_id, name))
    if data is None:
        job = shared.board.get(job_id)
        if job is not None and job.state_now() in ("queued", "running"):
            return error_response(404, "the job is not done yet", "id")
        raise not_found("job result (it may have been evicted from the cache: start the job again)")
    disposition = "inline" if name in ("png", "json") else f'attachment; filename="job-{job_id[:8]}.{name}"'
    return Response(
        data,
        media_type=MEDIA_TYPES[name],
        headers={"cache-control": "private, max-age=31536000, immutable", "content-disposition": disposition},
    )


def _at_most(value: int, field: str, most: int) -> int:
    """`value` within the run-time limit `most` (the model checks the lower bound), else an error naming `field`."""
    if value > most:
        raise InputError(f"must be at most {most}, got {value}", field)
    return value


def _key(job_id: str, name: str) -> tuple:
    return ("long-job", CACHE_VERSION, job_id, name)


async def _begin(shared: Services, job_id: str, kind: str, work: Callable[[Tracking], Awaitable[None]]) -> JSONResponse:
    """200 and the status of a job already done (cached), else 202 and the status of the job `work` runs
    (started now, or the identical one under way); 429 past `jobs_in_flight` of its `kind`."""
    headers = {"location": _status_url(job_id)}
    if await _stored(shared, job_id) is not None:
        return JSONResponse(await _status(shared, job_id), headers=headers)
    try:
        shared.board.start(job_id, kind, work)
    except TooManyJobs as exc:
        raise ApiError(429, str(exc), None, {"retry-after": str(exc.retry_after)}) from None
    return JSONResponse(await _status(shared, job_id), status_code=202, headers=headers)


async def _store(shared: Services, job_id: str, files: dict[str, bytes], meta: dict[str, Any]) -> None:
    """A done job's result files, then its metadata (which marks it done), into the cache."""
    for name, data in files.items():
        await run_in_threadpool(shared.cache.put, _key(job_id, name), data)
    await run_in_threadpool(shared.cache.put, _key(job_id, "meta"), canonical_json(meta | {"results": list(files)}))


def _status_url(job_id: str) -> str:
    return f"/api/jobs/{job_id}"


async def _stored(shared: Services, job_id: str) -> dict[str, Any] | None:
    """A done job's metadata from the cache (None when not rendered or evicted)."""
    meta = await run_in_threadpool(shared.cache.get, _key(job_id, "meta"))
    return None if meta is None else json.loads(meta)


async def _status(shared: Services, job_id: str) -> dict[str, Any]:
    """The job's status: the board's record, else a done job found in the cache, else 404."""
    job: LongJob | None = shared.board.get(job_id)
    answer = job.to_json() if job is not None else None
    if answer is None or answer["state"] == "done":
        meta = await _stored(shared, job_id)
        if meta is None:
            if answer is None:
                raise not_found("job")
            answer |= {"state": "failed", "error": {"message": "its result was evicted from the cache", "field": None}}
        else:
            results: list[str] = meta.pop("results")
            answer = {"id": job_id, "state": "done", "progress": 1.0, "phrase": "done", "eta_s": 0.0} | meta
            answer["result"] = {name: f"/api/jobs/{job_id}/result.{name}" for name in results}
    return answer | {"status_url": _status_url(job_id)}
