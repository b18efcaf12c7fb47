"""How answers are documented and cached: binary media types, 304, share headers, OpenAPI links."""

from __future__ import annotations

from typing import Any

OCTET = {"content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}}}
GLB = {"content": {"model/gltf-binary": {"schema": {"type": "string", "format": "binary"}}}}
PNG = {"content": {"image/png": {"schema": {"type": "string", "format": "binary"}}}}
HTML_404 = {
    "description": "No such material: an HTML page saying so",
    "content": {"text/html": {"schema": {"type": "string"}}},
}
NOT_MODIFIED: dict[int | str, dict[str, Any]] = {
    304: {"description": "Not modified: If-None-Match named this answer's ETag"}
}
SHAREABLE = {"cross-origin-resource-policy": "cross-origin"}  # images other sites may embed (previews)
BUILTIN_CACHE = "public, max-age=3600"
NO_CACHE = {"cache-control": "no-cache"}


def links(parameter: str, *operations: str) -> dict[str, dict]:
    """OpenAPI links: the answer's `id` feeds `parameter` of each operation (for clients and fuzzers)."""
    return {
        operation: {"operationId": operation, "parameters": {parameter: "$response.body#/id"}}
        for operation in operations
    }
