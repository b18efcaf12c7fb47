"""The editor's final render (issue 26): the button path traces the view on the server, the panel
beside the view shows the job's progress moving, then the image with its downloads; cancel stops it."""

from __future__ import annotations

import time
from typing import Iterator

import pytest
from live_server import LiveServer, start_server

from .pages import open_editor
from .screenshots import screenshot_path

SIDE = 128


@pytest.fixture(scope="module")
def jobs_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    """Small chunks (about one sample per pixel of the 128² view), so progress moves many times."""
    server = start_server(tmp_path_factory.mktemp("final-render") / "data", pathtraced_chunk_rays=4096)
    yield server
    server.stop()


def progress_seen(page, until: str, seconds: float = 180.0) -> list[float]:
    """The progress bar's values, sampled until the expression `until` holds."""
    values = []
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        value, ended = page.evaluate(f"() => [document.querySelector('#final-render-progress').value, {until}]")
        values.append(value)
        if ended:
            return values
        time.sleep(0.05)
    raise AssertionError(f"the final render did not get there; progress {values[-5:]}")


def start(page, spp: str) -> None:
    page.select_option("#final-render-size", str(SIDE))
    page.select_option("#final-render-spp", spp)
    page.click("#final-render-start")
    page.wait_for_selector("#final-render", state="visible")


def test_the_final_render_shows_progress_then_the_image_beside_the_view(browser, jobs_server) -> None:
    editor = open_editor(browser, jobs_server.url + "/", environment=True)
    page = editor.page
    try:
        start(page, "16")
        page.wait_for_function(
            "() => /samples per pixel/.test(document.querySelector('#final-render-phrase').textContent)"
        )
        page.screenshot(path=str(screenshot_path("final-render-running.png")))
        shown = "document.querySelector('#final-render').dataset.state === 'done'"
        values = progress_seen(page, shown)
        assert len({v for v in values if 0 < v < 1}) >= 3 and values == sorted(values)
        page.wait_for_function("() => document.querySelector('#final-render-image').naturalWidth > 0")
        size = page.evaluate(
            "() => ['naturalWidth', 'naturalHeight'].map((k) => document.querySelector('#final-render-image')[k])"
        )
        assert size == [SIDE, SIDE]  # the test view is square
        assert page.is_hidden("#final-render-cancel") and page.is_hidden("#final-render-progress")
        assert "16 samples per pixel" in page.text_content("#final-render-phrase")
        links = {kind: page.get_attribute(f"#final-render-{kind}", "href") for kind in ("png", "exr", "npy")}
        assert all(links[kind].endswith(f"/result.{kind}") for kind in links)
        assert jobs_server.client.get(jobs_server.url + links["exr"]).status_code == 200
        page.screenshot(path=str(screenshot_path("final-render.png")))
        assert not editor.errors
    finally:
        editor.context.close()


def test_cancel_stops_the_final_render(browser, jobs_server) -> None:
    editor = open_editor(browser, jobs_server.url + "/")
    page = editor.page
    try:
        start(page, "256")
        progress_seen(page, "document.querySelector('#final-render-progress').value > 0")
        page.click("#final-render-cancel")
        page.wait_for_function("() => document.querySelector('#final-render').dataset.state === 'cancelled'")
        assert page.text_content("#final-render-phrase") == "cancelled"
        assert page.is_hidden("#final-render-cancel") and page.is_hidden("#final-render-image")
        assert page.is_enabled("#final-render-start")
    finally:
        editor.context.close()
