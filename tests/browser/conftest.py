"""Fixtures for the browser suite: a live server (tests/live_server.py) with a temporary data
directory and one render worker, and Debian's headless Chromium driven by Playwright.

One server and one browser (tests/conftest.py) per session (per xdist worker) keep the suite
fast; every test opens its own page (a fresh browser context, so localStorage starts empty
unless a test reuses a context on purpose).
"""

from __future__ import annotations

import pytest
from live_server import start_server

from .pages import open_editor


@pytest.fixture(scope="session")
def server_url(tmp_path_factory):
    """Base URL of a live server (its own data dir, one render worker), with its trailing slash."""
    live = start_server(tmp_path_factory.mktemp("ndfshade-data") / "data", workers=1)
    yield live.url + "/"
    live.stop()


@pytest.fixture
def editor(browser, server_url):
    """A fresh editor page on the server's front page."""
    opened = open_editor(browser, server_url)
    yield opened
    opened.context.close()
