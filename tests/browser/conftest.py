"""Fixtures for the browser suite: the session's default live server (tests/conftest.py: a
temporary data directory, one render worker), and Debian's headless Chromium driven by Playwright.

One server and one browser (tests/conftest.py) per session (per xdist worker) keep the suite
fast; every test opens its own page (a fresh browser context, so localStorage starts empty
unless a test reuses a context on purpose).
"""

from __future__ import annotations

import pytest

from .pages import open_editor


@pytest.fixture(scope="session")
def server_url(default_server):
    """Base URL of the session's default server (tests/conftest.py), with its trailing slash."""
    return default_server.url + "/"


@pytest.fixture
def editor(browser, server_url):
    """A fresh editor page on the server's front page."""
    opened = open_editor(browser, server_url)
    yield opened
    opened.context.close()
