"""The embed viewer (/embed/{id}) honours `"shadowing": "ndf"`: it draws the NDF's own masking from the
server's G1 table (by azimuth for this anisotropic lobe), not the V-groove G it drew before."""

from __future__ import annotations

import io

import httpx
import numpy as np
import pytest
from PIL import Image

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.ndf.presets import PRESETS

pytestmark = pytest.mark.browser


def store(server_url: str, masking: str) -> str:
    document = Material(
        ndf_image=encode_png16(PRESETS["ggx"](64, 0.6, 0.12)),
        name=f"masking {masking}",
        kd=(0.05, 0.05, 0.05),
        f0=(0.9, 0.6, 0.3),
        masking=masking,
    ).to_json()
    answer = httpx.post(server_url + "api/materials", json=document, timeout=60)
    assert answer.status_code == 201, answer.text
    return answer.json()["id"]


def embed_view(browser, url: str) -> tuple[np.ndarray, str]:
    """The embed's pixels once a frame is drawn, and which masking it says it draws."""
    context = browser.new_context(viewport={"width": 320, "height": 240})
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    try:
        page.goto(url)
        page.wait_for_function("() => document.documentElement.dataset.ready === 'true'", timeout=60000)
        pixels = np.asarray(Image.open(io.BytesIO(page.locator("#view").screenshot())).convert("RGB")).astype(
            np.float64
        )
        shown = page.evaluate("() => document.documentElement.dataset.masking")
        assert errors == [], errors
        return pixels, shown
    finally:
        context.close()


def test_the_embed_draws_the_ndfs_own_masking(browser, server_url):
    ndf, vgroove = (
        embed_view(browser, f"{server_url}embed/{store(server_url, masking)}") for masking in ("ndf", "vgroove")
    )
    assert ndf[1] == "ndf" and vgroove[1] == "vgroove"
    change = np.abs(ndf[0] - vgroove[0]).max(axis=2)
    print(
        f"\nembed, NDF masking vs V-groove: {np.mean(change > 2):.1%} of pixels differ, "
        f"by up to {change.max():.0f} levels"
    )
    assert change.max() > 8 and np.mean(change > 2) > 0.01, "the embed must draw the NDF's masking, not the V-groove"
