"""Against a live server: with an environment, `POST /api/auto` and `POST /api/render` tier auto
return the sample count N auto chose, and the render is drawn with it (docs/tiers.md, "The auto tier")."""

from __future__ import annotations

import json

from live_server import LiveServer

from .conftest import material_json

SCENE = {
    "width": 24,
    "height": 24,
    "mesh": {"builtin": "sphere", "subdivisions": 2},
    "lights": [{"type": "directional", "direction": [0, 0, 1], "intensity": 0.0}],
    "environment": {"builtin": "studio"},
    "camera": {"eye": [0, 0.5, 4], "target": [0, 0, 0], "up": [0, 1, 0], "yfov_deg": 30},
}


def test_auto_returns_and_renders_with_its_sample_count(server: LiveServer) -> None:
    material = material_json("ggx")
    decided = server.client.post("/api/auto", json={"scene": SCENE, "material": material, "budget_db": 35})
    assert decided.status_code == 200, decided.text
    n, method = decided.json()["env_samples"], decided.json()["env_method"]
    if method == "prefiltered":  # the split sum met the budget: no N
        assert n is None and "prefiltered" in decided.json()["reason"]
    else:
        assert method == "sampled" and n in (4, 16, 64, 256) and f"N = {n}" in decided.json()["reason"]
    rendered = server.client.post(
        "/api/render", json={"scene": SCENE, "material": material, "tier": "auto", "budget_db": 35, "env_samples": 1}
    )
    assert rendered.status_code == 200, rendered.text
    length = int.from_bytes(rendered.content[:4], "little")
    header = json.loads(rendered.content[4 : 4 + length])
    assert header["auto"]["env_samples"] == n and header["auto"]["env_method"] == method
    drawn = "ENV_PREFILTERED" if method == "prefiltered" else f"ENV_SAMPLES {n}"
    assert drawn in header["variant"]["defines"]  # the request's 1 gave way to auto's choice
    assert server.client.get("/healthz").status_code == 200
