"""Fixtures for the hardening tests: one live server per module on a temporary data dir."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from live_server import LiveServer, start_server


@pytest.fixture(scope="module")
def live_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    """A server with default limits and one render worker, for the whole module."""
    server = start_server(tmp_path_factory.mktemp("hardening") / "data", workers=1)
    yield server
    server.stop()
