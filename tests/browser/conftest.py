"""Fixtures for the browser suite: a real `ndfshade serve` on a free loopback port with a
temporary data directory, and Debian's headless Chromium driven by Playwright.

One server per session and one browser per test module keep the suite fast; every test
opens its own page (a fresh browser context, so localStorage starts empty unless a test
reuses a context on purpose).
"""

from __future__ import annotations

import base64
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = "/usr/bin/chromium"
LAUNCH_FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync"]
SERVER_START_TIMEOUT_S = 60
VIEWPORT = {"width": 1280, "height": 800}

pytestmark = pytest.mark.browser


@pytest.fixture(scope="session")
def server_url(tmp_path_factory):
    """Base URL of a live server (its own data dir, one render worker)."""
    data = tmp_path_factory.mktemp("ndfshade-data")
    env = {**os.environ, "PYOPENGL_PLATFORM": "egl"}
    process = subprocess.Popen([sys.executable, "-m", "ndfshade_core.cli", "serve", "--host", "127.0.0.1",
                                "--port", "0", "--data", str(data), "--workers", "1"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    url = None
    deadline = time.monotonic() + SERVER_START_TIMEOUT_S
    lines = []
    while time.monotonic() < deadline and url is None:
        line = process.stdout.readline()
        if not line:
            break
        lines.append(line)
        match = re.search(r"serving (http://\S+/)", line)
        if match:
            url = match.group(1)
    if url is None:
        process.kill()
        pytest.fail("ndfshade serve did not start:\n" + "".join(lines))
    _wait_healthy(url, deadline)
    yield url
    process.terminate()
    try:
        process.wait(timeout=15)
    except subprocess.TimeoutExpired:
        process.kill()


def _wait_healthy(url: str, deadline: float) -> None:
    import httpx

    while time.monotonic() < deadline:
        try:
            if httpx.get(url + "healthz", timeout=2).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    pytest.fail("server never became healthy")


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium per test module."""
    from playwright.sync_api import sync_playwright

    assert Path(CHROMIUM).exists(), f"{CHROMIUM} is missing (apt-get install chromium)"
    with sync_playwright() as playwright:
        instance = playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=LAUNCH_FLAGS)
        yield instance
        instance.close()


@dataclass
class Editor:
    """A page with the editor loaded, plus what its console said."""

    page: object
    context: object
    errors: list = field(default_factory=list)

    def call(self, expression: str, *args):
        """Evaluate a function expression in the page (args passed as JSON)."""
        return self.page.evaluate(expression, *args)

    def idle(self) -> None:
        self.page.evaluate("() => window.ndfshade.idle()")

    def state(self) -> dict:
        return self.page.evaluate("() => window.ndfshade.getState()")

    def set_state(self, patch: dict) -> None:
        self.page.evaluate("(p) => window.ndfshade.setState(p)", patch)
        self.idle()

    def render_float(self, width: int, height: int, tier: str | None = None) -> np.ndarray:
        """Float32 H×W×4 linear RGB + coverage of the current view, row 0 top."""
        text = self.page.evaluate("([w, h, t]) => window.ndfshade.renderFloat(w, h, t ?? undefined)", [width, height, tier])
        return np.frombuffer(base64.b64decode(text), dtype=np.float32).reshape(height, width, 4)

    def texels(self) -> np.ndarray:
        info = self.state()["ndf"]
        raw = base64.b64decode(self.page.evaluate("() => window.ndfshade.ndfTexels()"))
        return np.frombuffer(raw, dtype=np.uint16).reshape(info["height"], info["width"], 3)


def open_editor(browser, url: str, context=None, canvas=(256, 256)) -> Editor:
    """Open the editor at `url` in a new context (or `context`), wait until it has drawn."""
    context = context or browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    editor = Editor(page=page, context=context)
    page.on("console", lambda message: message.type == "error" and editor.errors.append(message.text))
    page.on("pageerror", lambda error: editor.errors.append(str(error)))
    page.goto(url)
    page.wait_for_function("() => !!window.ndfshade", timeout=30000)
    if canvas:
        page.evaluate("([w, h]) => window.ndfshade.setCanvasSize(w, h)", list(canvas))
    editor.idle()
    return editor


@pytest.fixture
def editor(browser, server_url):
    """A fresh editor page on the server's front page."""
    opened = open_editor(browser, server_url)
    yield opened
    opened.context.close()


def display(linear: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Display values of linear RGB (the shared display transform)."""
    from ndfshade_core.colour import display_values

    return display_values(linear[..., :3], exposure)
