"""glTF export in the browser: the editor's glTF button downloads a .glb that restores the
material exactly and passes the Khronos validator, and three.js' own GLTFLoader (served from the
npm package) loads the seed examples' exports and draws them (examples/screenshots/gltf-three.png)."""

from __future__ import annotations

import base64
import math
from pathlib import Path

import httpx
import numpy as np
from exchange.helpers import validate
from PIL import Image

from ndfshade_core.exchange.glb import read_glb
from ndfshade_core.material import load_material, parse_material

from .screenshots import screenshot_path

ROOT = Path(__file__).resolve().parents[2]
VIEWER = Path(__file__).with_name("gltf")
SHOWN = ("brushed-metal", "ggx", "silk", "star")


def test_glb_button_downloads_the_material_on_the_view_mesh(editor, tmp_path) -> None:
    editor.page.fill("#material-name", "button export")
    editor.page.press("#material-name", "Enter")
    editor.idle()
    with editor.page.expect_download() as download:
        editor.page.click("#download-glb")
    assert download.value.suggested_filename == "button_export.glb"
    path = tmp_path / "button.glb"
    path.write_bytes(Path(download.value.path()).read_bytes())
    restored = read_glb(path.read_bytes())
    assert restored.content_id() == parse_material(editor.call("() => window.ndfshade.materialJson()")).content_id()
    [report] = validate([path])
    assert (report["numErrors"], report["numWarnings"]) == (0, 0), report["messages"]
    assert editor.errors == []


def serve_viewer(route) -> None:
    name = route.request.url.split("/gltf-viewer/", 1)[1].split("?")[0]
    kind = "text/html" if name.endswith(".html") else "text/javascript"
    route.fulfill(body=(VIEWER / name).read_bytes(), content_type=kind)


def test_three_gltf_loader_loads_and_draws_the_exports(browser, server_url) -> None:
    urls, ids = [], []
    for name in SHOWN:
        material_id = httpx.post(
            server_url + "api/materials", json=load_material(ROOT / "examples" / name / "material.json").to_json()
        ).json()["id"]
        ids.append(material_id)
        urls.append(f"{server_url}api/materials/{material_id}/export.glb?mesh=sphere")
    page = browser.new_page(viewport={"width": 1100, "height": 400})
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.on("console", lambda message: message.type == "error" and errors.append(message.text))
    page.route(server_url + "gltf-viewer/**", serve_viewer)
    page.goto(server_url + "gltf-viewer/viewer.html")
    page.wait_for_function("() => window.viewerReady === true", timeout=60000)
    drawn = page.evaluate("([urls, labels]) => window.viewGlbs(urls, labels)", [urls, list(SHOWN)])
    found = drawn["found"]
    shot = screenshot_path("gltf-three.png")
    shot.write_bytes(base64.b64decode(drawn["png"].split(",", 1)[1]))
    page.close()
    assert errors == []

    for loaded, material_id, url in zip(found, ids, urls):
        exported = httpx.get(url).content
        import pygltflib

        written = pygltflib.GLTF2.load_from_bytes(exported).materials[0]
        anisotropy = written.extensions.get("KHR_materials_anisotropy", {})
        assert loaded["type"] == "MeshPhysicalMaterial", loaded
        assert loaded["attributes"] == ["normal", "position", "tangent", "uv"]
        assert math.isclose(loaded["roughness"], written.pbrMetallicRoughness.roughnessFactor, rel_tol=1e-6)
        assert math.isclose(loaded["anisotropy"], anisotropy.get("anisotropyStrength", 0.0), rel_tol=1e-6)
        assert loaded["extras"]["content_id"] == material_id  # the ndfshade material reaches userData
        assert loaded["hasMap"] == (loaded["label"] == "star")  # star's diffuse texture is its base colour map

    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=np.float64)
    background = pixels[2, 2]
    width = pixels.shape[1]
    for i, name in enumerate(SHOWN):  # each sphere covers its slot and is lit
        centre = int(
            width / 2 + (i - (len(SHOWN) - 1) / 2) * 2.3 / (2 * 10 * math.tan(math.radians(12))) * pixels.shape[0]
        )
        slot = pixels[:, centre - 30 : centre + 30]
        covered = np.abs(slot - background).max(axis=2) > 8
        assert covered.mean() > 0.3, (name, covered.mean())
        assert slot.max() > 150, (name, slot.max())
