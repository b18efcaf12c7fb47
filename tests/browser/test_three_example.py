"""The three.js example page (/examples/three.html): a shared material on a three.js scene under
the page's CSP (its import map allowed by hash), every tone map and tier drawing without errors;
its screenshot is examples/screenshots/three-example.png."""

from __future__ import annotations

import io
from pathlib import Path

import httpx
import numpy as np
from PIL import Image

from ndfshade_core.material import load_material

from .pages import VIEWPORT
from .screenshots import screenshot_path

ROOT = Path(__file__).resolve().parents[2]


def canvas_pixels(page) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(page.locator("#view").screenshot())).convert("RGB"), dtype=np.float64)


def test_example_page_shows_a_shared_material(browser, server_url) -> None:
    material = load_material(ROOT / "examples" / "silk" / "material.json")
    material_id = httpx.post(server_url + "api/materials", json=material.to_json()).json()["id"]
    answer = httpx.get(server_url + "examples/three.html")
    assert answer.status_code == 200 and "script-src 'self' 'sha256-" in answer.headers["content-security-policy"]
    page = browser.new_page(viewport=VIEWPORT)
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.on("console", lambda message: message.type == "error" and errors.append(message.text))
    page.goto(f"{server_url}examples/three.html?m={server_url}m/{material_id}")
    page.wait_for_function("() => window.threeExample && window.threeExample.material", timeout=60000)
    page.evaluate("() => window.threeExample.ready")
    assert page.evaluate("() => window.threeExample.material.params.name") == "silk"
    assert page.text_content("#status") == "silk"
    page.locator("#view").screenshot(path=str(screenshot_path("three-example.png")))
    neutral = canvas_pixels(page)
    assert (np.abs(neutral - neutral[2, 2]).max(axis=2) > 10).mean() > 0.05, "the objects are not drawn"

    looks = {}
    for tone_map in ("ACESFilmic", "AgX", "No"):
        page.select_option("#tone-map", tone_map)
        looks[tone_map] = canvas_pixels(page)
    for tier in ("ndf", "vertex"):
        page.select_option("#tier", tier)
        looks[tier] = canvas_pixels(page)
    page.click("#shadowing")
    looks["no shadowing"] = canvas_pixels(page)
    page.close()
    assert errors == [], errors
    previous = neutral
    for name, image in looks.items():  # every change redraws the view differently
        assert np.abs(image - previous).max() > 10, name
        previous = image
