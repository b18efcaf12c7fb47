"""Every route of the OpenAPI document is in the docs' HTTP API page (docs/api.md), so a new route
cannot ship undocumented, and every route documented there is served (a static file, outside the
schema, is fetched), so a removed one cannot stay documented."""

from __future__ import annotations

import re

from live_server import LiveServer

API_PAGE = "docs/api.md"
METHODS = ("get", "post", "put", "patch", "delete")


def _shape(path: str) -> str:
    """A path with its parameters' names dropped: /api/materials/{material_id} → /api/materials/{}."""
    return re.sub(r"\{[^}]*\}", "{}", path)


def test_every_route_is_documented_and_every_documented_route_exists(server: LiveServer, repo_root) -> None:
    schema = server.client.get("/openapi.json").json()
    served = {
        f"{method.upper()} {_shape(path)}"
        for path, item in schema["paths"].items()
        for method in item
        if method in METHODS
    }
    page = (repo_root / API_PAGE).read_text()
    documented = {
        f"{method} {_shape(path)}" for method, path in re.findall(r"`(GET|POST|PUT|PATCH|DELETE) (/[^`?\s]*)", page)
    }
    assert served - documented == set(), "routes missing from docs/api.md"
    files = {route for route in documented - served if route.startswith("GET ") and "{}" not in route}
    assert documented - served - files == set(), "docs/api.md documents routes that are not served"
    for route in files:
        assert server.client.get(route.removeprefix("GET ")).status_code == 200, route
