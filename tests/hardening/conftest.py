"""Fixtures for the hardening tests: the session's default live server (tests/conftest.py)."""

from __future__ import annotations

import pytest
from live_server import LiveServer


@pytest.fixture(scope="session")
def live_server(default_server: LiveServer) -> LiveServer:
    """A server with default limits and one render worker (the session's, shared with the browser suite)."""
    return default_server
