"""Typed path and query parameters shared by several routes (validation and OpenAPI schema in one)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Literal

from fastapi import Path, Query

from ndfshade_core.environment.spec import BUILTIN_NAMES as ENVIRONMENT_BUILTINS
from ndfshade_core.mesh.builtin import BUILDERS
from ndfshade_core.render.display import TONE_MAPS
from ndfshade_core.render.thumbnails import THUMBNAIL_MESHES
from ndfshade_core.shading import TIERS

from ..pages import gallery

GL_TIERS = tuple(tier for tier in TIERS if tier != "reference")
ID_PATTERN = "^[0-9a-f]{32}$"

ContentId = Annotated[str, Path(pattern=ID_PATTERN, description="content id: 32 lowercase hex digits")]
Cursor = Annotated[str | None, Query(description="the `next_cursor` of the previous page (opaque); absent: the newest")]
PageLimit = Annotated[int, Query(ge=1, le=gallery.MAX_LIMIT, description="materials per page")]
if TYPE_CHECKING:  # the checker sees strings; at run time FastAPI's Literals of the names validate and document them
    MeshName = str
    EnvironmentName = str
    ThumbnailTier = str
    ToneMap = str
else:
    MeshName = Literal[tuple(BUILDERS)]
    EnvironmentName = Literal[ENVIRONMENT_BUILTINS]
    ThumbnailTier = Literal[("auto", *GL_TIERS)]
    ToneMap = Literal[TONE_MAPS]
ThumbnailMesh = Annotated[
    str,
    Query(
        pattern=f"^({'|'.join(THUMBNAIL_MESHES)}|[0-9a-f]{{32}})$",
        description=f"a builtin mesh ({', '.join(THUMBNAIL_MESHES)}) or the id of an uploaded mesh",
    ),
]
ExportMesh = Annotated[
    str,
    Query(
        pattern=f"^({'|'.join(BUILDERS)}|[0-9a-f]{{32}})$",
        description=f"a builtin mesh ({', '.join(BUILDERS)}), its parameters as more query "
        "parameters, or the id of an uploaded mesh",
    ),
]
Attributes = Annotated[
    str, Query(description="comma list of extra vertex attributes: normal, uv, tangent (position and indices always)")
]
TangentAxis = Annotated[str, Query(description="axis the tangents follow where UVs cannot give them: x,y,z")]
