"""The FastAPI application: the routes of docs/api.md ("HTTP API") over the store, the disk cache and two worker pools.

`create_app(config)` builds an app whose state all lives under ``config.data_dir``:
``store.sqlite3`` (materials, images, meshes; or the PostgreSQL database named by
``NDFSHADE_DATABASE_URL``, see `store`) and ``cache/`` (thumbnails and packed meshes,
rebuildable, bounded). Untrusted or heavy work runs in worker processes: the *ingest* pool
decodes uploads and packs meshes, the *render* pool draws; on PostgreSQL both go instead to
`ndfshade worker` processes through the job queue (`queue.client`), and derived bytes are shared
with the other app servers (`cache.shared`). The server process validates shapes and sizes,
stores, caches and serves. The routes live in `routes/`, one module per resource; the state
they share is `services.Services`.
"""

from __future__ import annotations

from contextlib import asynccontextmanager
from typing import AsyncIterator

from fastapi import FastAPI

from ndfshade_core.assets import three_dir

from .config import ServerConfig
from .http import errors, requests
from .http.bodies import BodyGate, BodyPace
from .http.caching import RevalidatedStaticFiles
from .http.middleware import HeadAsGet, SecurityHeaders
from .pages.docs import ASSETS_DIR, ASSETS_URL
from .routes import environments, infer, jobs, library, material_renders, materials, meshes, pages, render, service
from .services import Services


def create_app(config: ServerConfig) -> FastAPI:
    """The application; the worker pools (or the job queue) start and stop with its lifespan."""
    services = Services(config)

    @asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        await services.start()
        try:
            yield
        finally:
            await services.close()

    app = FastAPI(
        title="ndfshade",
        version="1",
        lifespan=lifespan,
        docs_url=None,
        redoc_url=None,
        generate_unique_id_function=lambda route: route.name,
        separate_input_output_schemas=False,  # a material is one schema, sent or read back (http/shapes.py)
        description='Paint NDFs, shade meshes, share materials. Errors are JSON `{"error": message, "field": field}`.',
    )
    app.state.services = services
    for router in (
        service.router,
        materials.router,
        material_renders.router(config.limits),
        meshes.router,
        environments.router,
        library.router(config.limits),
        render.router,
        infer.router,
        jobs.router,
        pages.router,
    ):
        app.include_router(router)
    errors.install(app)
    limits = config.limits
    app.add_middleware(
        BodyGate,
        router=app.router,
        rules=requests.body_rules(limits),
        slots={"upload": limits.uploads, "json": limits.json_bodies},
        pace=BodyPace(limits.body_timeout_s, limits.body_min_rate, limits.body_deadline_s),
    )
    app.add_middleware(HeadAsGet)
    app.add_middleware(SecurityHeaders)
    app.mount(ASSETS_URL, RevalidatedStaticFiles(directory=ASSETS_DIR), name="docs-assets")
    if config.static_dir.is_dir():
        app.mount("/static", RevalidatedStaticFiles(directory=config.static_dir), name="static")
    three = three_dir()
    if three is not None:  # three.js for static/js/three/ndf-material.js and its example page
        app.mount("/vendor/three", RevalidatedStaticFiles(directory=three), name="three")
    return app
