"""HTTP errors as JSON ``{"error": message, "field": field}``, one handler per kind of failure."""

from __future__ import annotations

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel
from starlette.exceptions import HTTPException as StarletteHTTPException

from ndfshade_core.errors import InputError

from ..queue.pool import JobFailed, JobStopped, JobTimeout, PoolBusy, WorkerCrashed
from ..store import StoreFull
from .bodies import allowed_methods
from .middleware import CSP
from .validation import first_error


class ErrorBody(BaseModel):
    """What every 4xx/5xx answer carries."""

    error: str
    field: str | None = None


class ApiError(Exception):
    """An HTTP error the routes raise on purpose (unknown id, busy pool, timeout...)."""

    def __init__(
        self, status: int, message: str, field: str | None = None, headers: dict[str, str] | None = None
    ) -> None:
        super().__init__(message)
        self.status = status
        self.message = message
        self.field = field
        self.headers = headers or {}


def error_response(
    status: int, message: str, field: str | None = None, headers: dict[str, str] | None = None
) -> JSONResponse:
    """The JSON error answer."""
    return JSONResponse({"error": message, "field": field}, status_code=status, headers=headers)


def not_found(what: str, field: str | None = "id") -> ApiError:
    """404 for an id that is well formed but not stored."""
    return ApiError(404, f"no such {what}", field)


def install(app: FastAPI) -> None:
    """Route every failure to a JSON answer: input (400; a model's validation error as `validation.first_error`
    words it), HTTP (404/405/413), workers (503/504), disk full (507), bugs (500)."""

    @app.exception_handler(ApiError)
    async def _api(_: Request, exc: ApiError) -> JSONResponse:
        return error_response(exc.status, exc.message, exc.field, exc.headers)

    @app.exception_handler(InputError)
    async def _input(_: Request, exc: InputError) -> JSONResponse:
        return error_response(400, exc.message, exc.field)

    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, exc: RequestValidationError) -> JSONResponse:
        body_field = getattr(request.scope.get("route"), "body_field", None)
        body_type = None if body_field is None else body_field.field_info.annotation
        return error_response(400, *first_error(exc.errors(), body_type))

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        headers = dict(exc.headers or {})
        if exc.status_code == 405:
            headers = {name: value for name, value in headers.items() if name.lower() != "allow"}
            headers["allow"] = allowed_methods(request.app.router.routes, dict(request.scope))
        return error_response(exc.status_code, str(exc.detail).lower() if exc.detail else "error", None, headers)

    @app.exception_handler(PoolBusy)
    async def _busy(_: Request, exc: PoolBusy) -> JSONResponse:
        return error_response(503, str(exc), None, {"retry-after": str(exc.retry_after)})

    @app.exception_handler(WorkerCrashed)
    async def _crashed(_: Request, exc: WorkerCrashed) -> JSONResponse:
        return error_response(503, str(exc), None, {"retry-after": "1"})

    @app.exception_handler(JobStopped)
    async def _stopped(_: Request, exc: JobStopped) -> JSONResponse:
        return error_response(503, str(exc), None, {"retry-after": "1"})

    @app.exception_handler(StoreFull)
    async def _full(_: Request, exc: StoreFull) -> JSONResponse:
        return error_response(507, str(exc), None)

    @app.exception_handler(JobTimeout)
    async def _timeout(_: Request, exc: JobTimeout) -> JSONResponse:
        return error_response(504, str(exc))

    @app.exception_handler(JobFailed)
    async def _failed(_: Request, exc: JobFailed) -> JSONResponse:
        return error_response(500, f"worker job failed: {exc}")

    @app.exception_handler(Exception)
    async def _unexpected(_: Request, exc: Exception) -> JSONResponse:
        # answered by Starlette's outermost middleware, past SecurityHeaders: add the CSP here
        return error_response(500, f"internal error ({type(exc).__name__})", None, {"content-security-policy": CSP})


def responses(*statuses: int) -> dict[int | str, dict]:
    """OpenAPI `responses` entries documenting the JSON error body (any 4xx, plus these statuses).

    The content type is spelled out, so routes answering HTML or PNG still document JSON errors.
    """
    meaning = {
        400: "Bad input (the message names the field)",
        404: "Unknown id or name",
        408: "Request body stopped arriving",
        413: "Request body over its limit",
        415: "Request body of the wrong media type",
        503: "Queue full or too many uploads at once (see Retry-After), or worker crashed",
        504: "Render timed out",
        507: "The server's disk is full; nothing was stored",
    }
    content = {"application/json": {"schema": ErrorBody.model_json_schema()}}
    documented: dict[int | str, dict] = {"4XX": {"description": "Client error", "content": content}}
    documented.update({status: {"description": meaning[status], "content": content} for status in statuses})
    return documented
