"""The JSON request bodies are Pydantic models (ndfshade_server/http/models.py): each is decoded under the
JSON limits, the schema /openapi.json publishes for it is the model's own, and a wrong type deep inside a
body is refused naming that field."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from fastapi.routing import APIRoute
from live_server import LiveServer
from pydantic import TypeAdapter

from ndfshade_server.app import create_app
from ndfshade_server.config import ServerConfig
from ndfshade_server.http.bodies import flat_routes
from ndfshade_server.http.jsonbody import LimitedJsonRoute
from ndfshade_server.http.requests import body_rules
from ndfshade_server.limits import Limits

from .conftest import material_json

COMPONENTS = "#/components/schemas/{model}"
SCENE = {"width": 16, "height": 16, "mesh": {"builtin": "sphere", "subdivisions": 1}}


def json_routes(tmp_path: Path) -> dict[str, APIRoute]:
    """The app's POST routes that take a JSON body (`requests.body_rules`), by path."""
    app = create_app(ServerConfig(data_dir=tmp_path / "data"))
    paths = {path for path, rule in body_rules(Limits()).items() if rule.media_types == ("application/json",)}
    routes = [route for route in flat_routes(app.routes) if isinstance(route, APIRoute) and "POST" in route.methods]
    return {route.path: route for route in routes if route.path in paths}


def without_nulls(value: Any) -> Any:
    """`value` with the keys whose value is null left out, as FastAPI writes /openapi.json (a default of
    None, an example's `"diffuse_texture": null`)."""
    if isinstance(value, dict):
        return {key: without_nulls(item) for key, item in value.items() if item is not None}
    if isinstance(value, list):
        return [without_nulls(item) for item in value]
    return value


def test_each_json_body_is_published_as_its_models_schema(server: LiveServer, tmp_path: Path) -> None:
    routes = json_routes(tmp_path)
    assert set(routes) == {
        "/api/materials",
        "/api/render",
        "/api/fit",
        "/api/auto",
        "/api/masking",
        "/api/infer",
        "/api/jobs/pathtraced",
        "/api/jobs/infer",
    }
    published = server.client.get("/openapi.json").json()
    components = published["components"]["schemas"]
    for path, route in routes.items():
        assert route.body_field is not None, f"{path} reads its body without a model"
        assert isinstance(route, LimitedJsonRoute), f"{path} decodes its body without parse_json's limits"
        body = published["paths"][path]["post"]["requestBody"]
        assert body["required"] is True, path
        assert list(body["content"]) == ["application/json"], path
        model = route.body_field.field_info.annotation
        expected = without_nulls(TypeAdapter(model).json_schema(ref_template=COMPONENTS))
        definitions = expected.pop("$defs", {})
        name = model.__name__
        assert body["content"]["application/json"]["schema"] == {"$ref": COMPONENTS.format(model=name)}, path
        assert components[name] == expected, path
        for definition, schema in definitions.items():
            assert components[definition] == schema, f"{path}: {definition}"
    examples = components["RenderRequest"]["examples"]
    assert examples[0]["material"]["format"] == "ndfshade.material/1", "the example bodies are published"


@pytest.mark.parametrize(
    "path, change, field, words",
    [
        (
            "/api/render",
            {"scene": {**SCENE, "lights": [{}, {"direction": [1, "up", 0]}]}},
            "scene.lights[1].direction[1]",
            "must be a number, got string",
        ),
        (
            "/api/render",
            {"scene": {**SCENE, "mesh": {"builtin": "sphere", "subdivisions": "2"}}},
            "scene.mesh.subdivisions",
            "must be an integer, got string",
        ),
        (
            "/api/render",
            {"scene": {**SCENE, "environment": {"builtin": "studio", "intensity": True}}},
            "scene.environment.intensity",
            "must be a number, got boolean",
        ),
        (
            "/api/render",
            {"scene": {**SCENE, "camera": {"eye": [0, 0, 4, 1]}}},
            "scene.camera.eye",
            "must have at most 3 items, got 4",
        ),
        (
            "/api/auto",
            {"material": {**material_json(), "ndf": {"image": 7}}},
            "material.ndf.image",
            "must be a string, got number",
        ),
        (
            "/api/fit",
            {"material": {**material_json(), "tangent": {"axis": "x"}}},
            "material.tangent.axis",
            "must be an array, got string",
        ),
        (
            "/api/masking",
            {"material": {**material_json(), "ndf": {"image": "x", "gamma": 2}}},
            "material.ndf.gamma",
            "allowed: encoding, image, isotropy, normalize",
        ),
        ("/api/infer", {"image": "data:,", "sphere": [1, "2", 3]}, "sphere[1]", "must be a number, got string"),
    ],
)
def test_a_wrong_type_in_a_nested_field_names_that_field(
    server: LiveServer, path: str, change: dict, field: str, words: str
) -> None:
    scene = {} if path in ("/api/fit", "/api/masking") else {"scene": SCENE}
    answer = server.client.post(path, json={**scene, "material": material_json()} | change)
    assert answer.status_code == 400, answer.text
    assert answer.json()["field"] == field
    assert words in answer.json()["error"]
