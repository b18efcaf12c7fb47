"""Routes whose parameter bounds are the server's limits follow the limits it was built with, in what they
accept and in the OpenAPI document (the app in process over a real SQLite store; no worker is needed)."""

from __future__ import annotations

from pathlib import Path

import httpx
from async_run import run_coroutine

from ndfshade_server.app import create_app
from ndfshade_server.config import ServerConfig
from ndfshade_server.limits import Limits

MISSING = "0" * 32
THUMBNAIL = f"/api/materials/{MISSING}/thumbnail.png"


async def _check_bounds(data_dir: Path, low: int, high: int) -> None:
    app = create_app(ServerConfig(data_dir=data_dir, limits=Limits(thumbnail_min=low, thumbnail_max=high)))
    async with httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://test") as client:
        operation = (await client.get("/openapi.json")).json()["paths"][THUMBNAIL.replace(MISSING, "{material_id}")]
        size = next(parameter for parameter in operation["get"]["parameters"] if parameter["name"] == "size")
        assert (size["schema"]["minimum"], size["schema"]["maximum"]) == (low, high)
        for outside in (low - 1, high + 1):
            refused = await client.get(THUMBNAIL, params={"size": outside})
            assert refused.status_code == 400 and refused.json()["field"] == "size", refused.text
        for inside in (low, high):  # within bounds: on to the store, which has no such material
            answer = await client.get(THUMBNAIL, params={"size": inside})
            assert answer.status_code == 404 and answer.json() == {"error": "no such material", "field": "id"}


def test_thumbnail_size_bounds_are_the_servers_limits(tmp_path: Path) -> None:
    for low, high in ((16, 1024), (32, 64)):
        run_coroutine(_check_bounds(tmp_path / f"{low}-{high}", low, high))
