"""POST /api/fit: analytic fits of a material's NDF over HTTP, and its error answers."""

from __future__ import annotations

import pytest
from live_server import LiveServer

from .conftest import material_json


def test_fit_returns_both_models_with_their_errors(server: LiveServer) -> None:
    answer = server.client.post("/api/fit", json={"material": material_json("ggx")})
    assert answer.status_code == 200, answer.text
    fits = {f["model"]: f for f in answer.json()["fits"]}
    assert set(fits) == {"ggx", "beckmann"}
    assert fits["ggx"]["relative_l2"] < fits["beckmann"]["relative_l2"]
    assert fits["ggx"]["render_psnr_db"] is None or fits["ggx"]["render_psnr_db"] > fits["beckmann"]["render_psnr_db"]


@pytest.mark.parametrize(
    "body, field",
    [
        ({}, "material"),
        ({"material": {"format": "ndfshade.material/1"}}, "material.ndf"),
        ({"material": {"format": "ndfshade.material/1", "ndf": {"image": "x"}}, "extra": 1}, "extra"),
    ],
)
def test_bad_fit_request_is_400_naming_the_field(server: LiveServer, body: dict, field: str) -> None:
    answer = server.client.post("/api/fit", json=body)
    assert answer.status_code == 400, answer.text
    assert answer.json()["field"] == field
    assert server.client.get("/healthz").status_code == 200
