"""Fixtures for the browser suite: a real `ndfshade serve` on a free loopback port with a
temporary data directory, and Debian's headless Chromium driven by Playwright.

One server and one browser (tests/conftest.py) per session keep the suite fast; every test
opens its own page (a fresh browser context, so localStorage starts empty unless a test
reuses a context on purpose).
"""

from __future__ import annotations

import collections
import os
import re
import subprocess
import sys
import threading
import time

import pytest

from .pages import open_editor

SERVER_START_TIMEOUT_S = 60


@pytest.fixture(scope="session")
def server_url(tmp_path_factory):
    """Base URL of a live server (its own data dir, one render worker)."""
    data = tmp_path_factory.mktemp("ndfshade-data")
    env = {**os.environ, "PYOPENGL_PLATFORM": "egl"}
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "ndfshade_core.cli",
            "serve",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--data",
            str(data),
            "--workers",
            "1",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
    )
    url = None
    deadline = time.monotonic() + SERVER_START_TIMEOUT_S
    lines: collections.deque[str] = collections.deque(maxlen=500)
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
    # keep draining the server's log: a full pipe would block the server mid-request
    threading.Thread(target=lambda: lines.extend(process.stdout), daemon=True).start()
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


@pytest.fixture
def editor(browser, server_url):
    """A fresh editor page on the server's front page."""
    opened = open_editor(browser, server_url)
    yield opened
    opened.context.close()
