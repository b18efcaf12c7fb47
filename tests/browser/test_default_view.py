"""The editor opens lit like its previews (docs/editor.md): a new draft's first view is under the
thumbnails' studio and rig, drawn `prefiltered` once the worker has built the lobe, and matches the
same material's thumbnail at the same size and camera."""

from __future__ import annotations

import base64
import io
import math
import re
import time

import httpx
import numpy as np
import pytest
from PIL import Image

from ndfshade_core.metrics import psnr

from .pages import PREFILTER_CURRENT, display, open_editor
from .screenshots import screenshot_path
from .test_parity import server_render

pytestmark = pytest.mark.browser
SIZE = 128
# ndfshade_core.render.thumbnails: the sphere's camera and the studio beside the rig
THUMBNAIL_VIEW = {"target": [0, 0, 0], "distance": 4.2, "yaw": 0, "pitch": 0, "yfovDeg": 30}
THUMBNAIL_ENVIRONMENT = {
    "builtin": "studio",
    "image": None,
    "intensity": 0.35,
    "rotationDeg": 0,
    "background": "colour",
}


def sphere_interior(size: int, distance: float, yfov_deg: float, inset_px: float = 3.0) -> np.ndarray:
    """Pixels inside the unit sphere's silhouette seen from `distance`, `inset_px` away from it."""
    radius = math.tan(math.asin(1 / distance)) / math.tan(math.radians(yfov_deg) / 2) * size / 2
    j, i = np.meshgrid(np.arange(size) + 0.5, np.arange(size) + 0.5)
    return np.hypot(j - size / 2, i - size / 2) < radius - inset_px


def test_a_new_draft_opens_under_the_studio_like_its_thumbnail(browser, server_url):
    editor = open_editor(browser, server_url, canvas=(SIZE, SIZE), environment=True)
    try:
        assert editor.state()["scene"]["environment"] == THUMBNAIL_ENVIRONMENT
        editor.page.wait_for_function(PREFILTER_CURRENT, timeout=180_000)
        editor.set_state({"view": THUMBNAIL_VIEW})
        state = editor.state()
        assert state["variant"]["environment"] and state["variant"]["envPrefiltered"], state["variant"]
        assert "environment prefiltered" in editor.page.text_content("#auto-choice")
        assert "prefiltered" in editor.page.text_content("#frame-time")
        shot = editor.call("() => window.ndfshade.readCanvas()")
        shown = np.frombuffer(base64.b64decode(shot["base64"]), dtype=np.uint8).reshape(SIZE, SIZE, 4)[..., :3]
        created = httpx.post(
            server_url + "api/materials", json=editor.call("() => window.ndfshade.materialJson()"), timeout=60
        )
        assert created.status_code in (200, 201), created.text  # 200: the same material was shared before
        thumbnail = httpx.get(
            f"{server_url}api/materials/{created.json()['id']}/thumbnail.png", params={"size": SIZE}, timeout=300
        )
        assert thumbnail.status_code == 200, thumbnail.text
        previewed = np.asarray(Image.open(io.BytesIO(thumbnail.content)).convert("RGB"))
        inside = sphere_interior(SIZE, THUMBNAIL_VIEW["distance"], THUMBNAIL_VIEW["yfovDeg"])
        db = psnr(shown[inside].astype(float) / 255, previewed[inside].astype(float) / 255)
        print(f"\neditor's first view (prefiltered) against the thumbnail: {db:.1f} dB on {inside.sum()} pixels")
        side_by_side = np.concatenate([shown, previewed], axis=1)
        Image.fromarray(side_by_side).save(screenshot_path("default-view-vs-thumbnail.png"))
        assert db >= 35.0
        assert editor.errors == []
    finally:
        editor.context.close()


def test_the_environment_can_be_switched_off_and_the_method_chosen(browser, server_url):
    editor = open_editor(browser, server_url, canvas=(64, 64), environment=True)
    try:
        editor.page.wait_for_function(PREFILTER_CURRENT, timeout=180_000)
        editor.page.select_option("#env-method", "sampled")
        editor.idle()
        variant = editor.state()["variant"]
        assert not variant["envPrefiltered"] and variant["envSamples"] == 64
        assert editor.page.is_enabled("#env-samples")
        assert "N = 64" in editor.page.text_content("#frame-time")
        editor.page.select_option("#env-method", "prefiltered")
        editor.idle()
        assert editor.state()["variant"]["envPrefiltered"] and editor.page.is_disabled("#env-samples")
        editor.page.select_option("#environment", "")
        editor.idle()
        variant = editor.state()["variant"]
        assert not variant["environment"] and not variant["envPrefiltered"] and variant["envSamples"] == 0
        assert editor.state()["scene"]["environment"] is None
        assert editor.errors == []
    finally:
        editor.context.close()


def test_the_trade_chart_measures_the_prefiltered_method_beside_the_sample_counts(browser, server_url, capsys):
    editor = open_editor(browser, server_url, canvas=(64, 64), environment=True)
    try:
        editor.page.wait_for_function(PREFILTER_CURRENT, timeout=180_000)
        editor.idle()
        editor.page.click("#measure")
        editor.page.wait_for_selector("#measure:disabled")
        editor.page.wait_for_selector("#measure:enabled", timeout=300_000)
        assert editor.page.locator("#error").is_hidden(), editor.page.text_content("#error-text")
        points = editor.page.locator("#env-trade .point")
        ns = [points.nth(k).get_attribute("data-n") for k in range(points.count())]
        assert ns == ["1", "4", "16", "64", "256", "prefiltered"]
        square = editor.page.locator("#env-trade .point.prefiltered.current rect")
        assert square.count() == 1, "the prefiltered point is a square, marked as what the view draws"
        titles = [points.nth(k).locator("title").text_content() for k in range(points.count())]
        measured = [tuple(float(v) for v in re.search(r"([\d.]+) ms, ([\d.]+) dB", t).groups()) for t in titles]
        (ms_256, _), (ms_pre, db_pre) = measured[4], measured[5]
        with capsys.disabled():
            print("\n[trade] studio, default material, 64² frames: " + ", ".join(titles))
        assert db_pre >= 25.0, titles  # the split sum under the studio's soft boxes (docs/environment.md)
        assert ms_pre < ms_256, titles  # a few fetches against 256 samples
        assert "prefiltered (now)" in editor.page.text_content("#env-trade svg")
        editor.page.locator("#env-trade").screenshot(path=str(screenshot_path("environment-trade-prefiltered.png")))
        assert editor.errors == []
    finally:
        editor.context.close()


def test_progressive_refinement_converges_toward_the_reference_and_restarts_on_an_edit(browser, server_url, capsys):
    """While nothing changes the view accumulates sampled passes (rotated sample sets) into a float
    target: it ends closer to the float64 reference than the prefiltered frame it started from, and
    an edit starts it again from that frame."""
    side = 40
    editor = open_editor(browser, server_url, canvas=(side, side), environment=True)
    try:
        assert editor.call("() => window.ndfshade.progressive()")["available"], "EXT_float_blend is missing"
        editor.page.wait_for_function(PREFILTER_CURRENT, timeout=180_000)
        editor.page.uncheck("#env-progressive")  # held while the reference renders, so the curve starts at 8 samples
        editor.idle()
        assert not editor.call("() => window.ndfshade.progressive()")["refining"]
        scene = editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [side, side])
        material = editor.call("() => window.ndfshade.materialJson()")
        reference = server_render(server_url, scene, material, "reference", editor.state()["render"])
        prefiltered = editor.render_float(side, side)
        covered = reference[..., 3] > 0
        error = lambda image: psnr(display(image)[covered], display(reference)[covered])  # noqa: E731
        editor.page.check("#env-progressive")
        curve, started = [], time.monotonic()
        for wanted in (8, 64, 256, 1024):
            editor.page.wait_for_function(f"() => window.ndfshade.progressive().samples >= {wanted}", timeout=300_000)
            read = editor.call("() => window.ndfshade.readAccumulated()")
            image = np.frombuffer(base64.b64decode(read["pixels"]), dtype=np.float32).reshape(side, side, 4)
            curve.append((read["samples"], error(image), time.monotonic() - started))
        with capsys.disabled():
            print(
                f"\n[progressive] {side}² studio sphere, prefiltered frame {error(prefiltered):.1f} dB; accumulated: "
                + ", ".join(f"{n} samples {db:.1f} dB ({s:.1f} s)" for n, db, s in curve)
                + f"; {curve[-1][0] * covered.sum() / curve[-1][2] / 1e6:.2f} M samples/s"
            )
        assert curve[-1][1] >= 40.0 and curve[-1][1] >= error(prefiltered) + 3, curve
        assert curve[-1][1] > curve[0][1] + 5, curve
        assert "refined: 1024 samples" in editor.page.text_content("#frame-time")
        # an edit: it had stopped at 1 024, and starts again
        editor.call("() => window.ndfshade.setState({params: {ks: [0.3, 0.3, 0.3]}})")
        editor.page.wait_for_function("() => window.ndfshade.progressive().samples < 1024", timeout=60_000)
        assert editor.errors == []
    finally:
        editor.context.close()
