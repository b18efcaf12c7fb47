"""The editor's "from a photo" row (issue 27): a photo of a sphere and its circle go to POST /api/jobs/infer and
the recovered NDF replaces the painting, undoably; a bad circle is marked, not sent."""

from __future__ import annotations

import math
import re

import numpy as np

from ndfshade_core.colour import to_png8
from ndfshade_core.imageio import encode_png8, encode_png16
from ndfshade_core.material import Material
from ndfshade_core.ndf import presets
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import Camera, Light, MeshSpec, Scene

from .screenshots import SCRATCH_SHOTS

PHOTO_SIDE = 64


def _photo(editor, tmp_path) -> tuple[str, np.ndarray]:
    """A far-camera render of a GGX sphere (the default material, its lights in the view's frame) as an sRGB PNG."""
    state = editor.state()
    params = state["params"]
    lights = tuple(
        Light(vector=tuple(l["vector"]), color=tuple(l["color"]), intensity=l["intensity"])
        for l in state["scene"]["lights"]
        if l["type"] == "directional"
    )
    truth = presets.ggx(64, 0.2, 0.45)
    material = Material(
        ndf_image=encode_png16(truth),
        kd=tuple(params["kd"]),
        ks=tuple(params["ks"]),
        f0=tuple(params["f0"]),
        tangent_axis=tuple(params["tangentAxis"]),
    )
    far = Scene(
        mesh=MeshSpec(parameters=(("subdivisions", 5),)),
        camera=Camera(eye=(0.0, 0.0, 100.0), yfov_deg=2.0 * math.degrees(math.atan(1.25 / 100.0))),
        lights=lights,
        width=PHOTO_SIDE,
        height=PHOTO_SIDE,
    )
    image = render(far, material, RenderOptions(tier="reference"))
    path = tmp_path / "sphere.png"
    path.write_bytes(encode_png8(to_png8(image[..., :3])))
    return str(path), material.normalized_ndf().data


def test_a_photo_of_a_sphere_becomes_the_ndf(editor, tmp_path) -> None:
    path, truth = _photo(editor, tmp_path)
    editor.page.select_option("#ndf-size", "64")  # the solve's size follows the painting's (at most 128²)
    editor.idle()
    before = editor.texels().copy()
    editor.page.set_input_files("#infer-photo", path)
    editor.page.wait_for_function("() => document.querySelector('#infer-r').value !== ''")
    # the circle proposed from the photo's size: its centre and 45% of its side; the sphere fills 80%
    assert float(editor.page.input_value("#infer-cx")) == PHOTO_SIDE / 2
    editor.page.fill("#infer-r", str(0.4 * PHOTO_SIDE))
    posted: list[str] = []
    editor.page.on("request", lambda request: request.method == "POST" and posted.append(request.url))
    editor.page.click("#infer-run")
    editor.page.wait_for_selector("#infer-readout:not([hidden])", timeout=120_000)
    editor.idle()
    assert [url for url in posted if "/api/" in url and "infer" in url][0].endswith("/api/jobs/infer")  # with progress
    readout = editor.page.text_content("#infer-readout")
    assert "inferred from sphere.png" in readout and "re-render" in readout, readout
    assert editor.state()["ndf"]["width"] == 64
    assert float(re.search(r"re-render ([\d.]+) dB", readout).group(1)) >= 30.0
    recovered = editor.texels().astype(np.float64)[..., 1]
    # the lobe came back with its shape: the paintings correlate where the photo shows them
    assert np.corrcoef(recovered.ravel(), truth[..., 1].ravel())[0, 1] >= 0.9  # measured 0.983 (62.9 dB)
    SCRATCH_SHOTS.mkdir(exist_ok=True)
    editor.page.locator("#paint-panel, .panel:has(#infer-row)").first.screenshot(path=str(SCRATCH_SHOTS / "infer.png"))
    editor.page.click("#undo")
    editor.idle()
    assert np.array_equal(editor.texels(), before)


def test_a_circle_without_radius_is_marked_not_sent(editor, tmp_path) -> None:
    path, _ = _photo(editor, tmp_path)
    editor.page.set_input_files("#infer-photo", path)
    editor.page.wait_for_function("() => document.querySelector('#infer-r').value !== ''")
    editor.page.fill("#infer-r", "0")
    editor.page.click("#infer-run")
    editor.page.wait_for_selector("#infer-r[aria-invalid]")
    assert "inferring" not in editor.page.text_content("#status")
    assert editor.page.is_hidden("#infer-readout")
