"""Against a live server: thumbnails are lit by the studio environment, take `env_samples`, and say
which N drew them; the thumbnail scene's version keeps bytes cached under the old scene from being served."""

from __future__ import annotations

import html
import io
import re

import numpy as np
from live_server import LiveServer
from PIL import Image

from ndfshade_core.render.thumbnails import SAMPLES_CHUNK, TIER_CHUNK
from ndfshade_server.cache.disk import CACHE_VERSION
from ndfshade_server.http.caching import etag

from .conftest import material_json


def _png(answer) -> Image.Image:
    assert answer.status_code == 200, answer.text
    return Image.open(io.BytesIO(answer.content))


def test_thumbnails_sample_the_studio_and_name_their_n(server: LiveServer) -> None:
    material_id = server.client.post("/api/materials", json=material_json("ggx", f0=(0.9, 0.6, 0.5))).json()["id"]
    base = f"/api/materials/{material_id}/thumbnail.png?size=48"
    default = server.client.get(base)
    assert _png(default).text[SAMPLES_CHUNK] in {"auto: prefiltered", "auto: 4", "auto: 16", "auto: 64", "auto: 256"}
    # The key the thumbnail had before the studio lit it must not name these bytes.
    old = etag("thumbnail", CACHE_VERSION, material_id, 48, "sphere", "auto@40", "neutral")
    assert default.headers["etag"] != old

    fixed = server.client.get(base + "&env_samples=16")
    image = _png(fixed)
    assert image.text[SAMPLES_CHUNK] == "16" and "N = 16" in image.text[TIER_CHUNK]
    assert fixed.headers["etag"] not in (default.headers["etag"], old)
    assert server.client.get(base + "&env_samples=16").headers["etag"] == fixed.headers["etag"]

    # the share page's preview (og:image) is that default thumbnail, studio and all
    page = server.client.get(f"/m/{material_id}").text
    preview = html.unescape(re.search(r'property="og:image" content="([^"]+)"', page).group(1))
    assert "env_samples" not in preview
    path = "/" + preview.split("://", 1)[1].split("/", 1)[1]
    assert _png(server.client.get(path)).text[SAMPLES_CHUNK].startswith("auto: ")

    few, many = (_png(server.client.get(base + f"&tier=pixel&env_samples={n}")) for n in (1, 256))
    assert few.text[SAMPLES_CHUNK] == "1" and TIER_CHUNK not in few.text
    difference = np.abs(np.asarray(few, dtype=int) - np.asarray(many, dtype=int))
    assert difference.max() > 8, "the sample count does not change the thumbnail: no environment is sampled"


def test_bad_env_samples_are_refused_naming_the_field(server: LiveServer) -> None:
    material_id = server.client.post("/api/materials", json=material_json("beckmann")).json()["id"]
    for value in ("0", "257", "many", "2.5"):
        refused = server.client.get(f"/api/materials/{material_id}/thumbnail.png?size=32&env_samples={value}")
        assert refused.status_code == 400 and refused.json()["field"] == "env_samples", refused.text
    assert server.client.get("/healthz").status_code == 200
