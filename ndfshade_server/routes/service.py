"""Service routes: liveness and the limits this server enforces."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from ..services import Shared

router = APIRouter(tags=["service"])


@router.get("/healthz")
async def healthz(shared: Shared) -> dict[str, Any]:
    """Liveness: 200 while the server answers, with the state of the render and ingest pools (with the
    PostgreSQL job queue: workers with a live heartbeat, and jobs per role and status)."""
    return await shared.health()


@router.get("/api/limits")
async def get_limits(shared: Shared) -> dict[str, float]:
    """The input limits this server enforces (see `ndfshade_server.limits`)."""
    return shared.limits.to_json()
