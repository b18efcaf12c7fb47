"""A JPEG diffuse texture through the live server: stored as sent, decoded in the ingest worker."""

from __future__ import annotations

import base64
import io

import numpy as np
from live_server import LiveServer
from PIL import Image

from .conftest import material_json


def jpeg_uri(size: tuple[int, int], flat: bool = False) -> str:
    """Left half brick red (or, `flat`, all grey: a tiny file for a large header)."""
    pixels = np.full((size[1], size[0], 3), 128, np.uint8)
    if not flat:
        pixels[:, : size[0] // 2] = (200, 40, 20)
    buffer = io.BytesIO()
    Image.fromarray(pixels).convert("L" if flat else "RGB").save(buffer, format="JPEG", quality=10 if flat else 90)
    return "data:image/jpeg;base64," + base64.b64encode(buffer.getvalue()).decode()


def test_jpeg_diffuse_texture_is_stored_as_sent_and_rendered(server: LiveServer) -> None:
    document = material_json("ggx", diffuse_texture=None) | {"diffuse_texture": jpeg_uri((64, 32))}
    created = server.client.post("/api/materials", json=document)
    assert created.status_code == 201, created.text
    material_id = created.json()["id"]
    stored = server.client.get(f"/api/materials/{material_id}").json()
    assert stored["diffuse_texture"] == document["diffuse_texture"]
    assert server.client.post("/api/materials", json=stored).json()["id"] == material_id
    thumbnail = server.client.get(f"/api/materials/{material_id}/thumbnail.png?size=32&mesh=plane")
    assert thumbnail.status_code == 200 and thumbnail.headers["content-type"] == "image/png"


def test_jpeg_over_the_pixel_limit_or_broken_is_refused(server: LiveServer) -> None:
    limit = server.client.get("/api/limits").json()["image_pixels"]
    side = int(limit**0.5) + 1
    for uri, message in (
        (jpeg_uri((side, side), flat=True), "above the limit"),
        (jpeg_uri((8, 8))[:-40], "JPEG could not"),
    ):
        answer = server.client.post("/api/materials", json=material_json("ggx") | {"diffuse_texture": uri})
        assert answer.status_code == 400 and answer.json()["field"] == "diffuse_texture", answer.text
        assert message in answer.json()["error"]
    assert server.client.get("/healthz").status_code == 200
