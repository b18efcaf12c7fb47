"""Shared pytest setup: headless EGL for every GL test, and a repo-root fixture."""

import os
from pathlib import Path

import pytest

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

REPO_ROOT = Path(__file__).resolve().parent.parent
SERIAL_FILES = (
    "hardening/test_load.py",
    "hardening/test_kill_durability.py",
    "hardening/test_worker_crash.py",
    "server/test_connections.py",
    "server/test_disk_full.py",
)
"""Files whose tests measure load, kill processes or fill a disk: under xdist they all run on one
worker, one after another, never two of them beside each other."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under xdist (`--dist loadgroup`) a file's tests stay together on one worker, in order, as
    its module-scoped servers and browsers expect; the serial files share one group."""
    for item in items:
        path = item.path.as_posix()
        item.add_marker(pytest.mark.xdist_group("serial" if path.endswith(SERIAL_FILES) else path))


@pytest.fixture(scope="session")
def browser():
    """One headless Chromium per session (per xdist worker), launched when a test first needs it;
    each test opens its own context on it, so no state passes between tests.

    Playwright's sync API keeps its event loop marked as running in this thread from then on: code
    beside it runs coroutines with `async_run.run_coroutine` (a thread of their own)."""
    from browser.pages import CHROMIUM, LAUNCH_FLAGS
    from playwright.sync_api import sync_playwright

    assert Path(CHROMIUM).exists(), f"{CHROMIUM} is missing (apt-get install chromium)"
    with sync_playwright() as playwright:
        instance = playwright.chromium.launch(executable_path=CHROMIUM, headless=True, args=LAUNCH_FLAGS)
        yield instance
        instance.close()


@pytest.fixture(scope="session")
def default_server(tmp_path_factory: pytest.TempPathFactory):
    """A live server (tests/live_server.py) with default limits and one render worker, shared by every
    file of a session (an xdist worker) that needs no limits of its own: the browser suite's
    `server_url`, the hardening suite's `live_server`. One start instead of one per file."""
    from live_server import start_server

    live = start_server(tmp_path_factory.mktemp("default-server") / "data", workers=1)
    yield live
    live.stop()


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The checkout's top folder."""
    return REPO_ROOT


BACKENDS = ("sqlite", "postgresql")


@pytest.fixture(scope="session")
def postgres():
    """A private PostgreSQL (tests/private_postgres.py) for the whole session, started on first use.

    Skipped loudly when Debian's PostgreSQL is not installed on a developer's machine; under CI
    (CI set) a missing PostgreSQL fails, since `.ci/install-system-packages` installs it.
    """
    from private_postgres import PostgresInstance, find_bindir

    bindir = find_bindir()
    if bindir is None:
        message = (
            "PostgreSQL is not installed (no /usr/lib/postgresql/*/bin/initdb): the PostgreSQL store "
            "tests DID NOT RUN; install Debian's `postgresql` package (.ci/install-system-packages)"
        )
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    instance = PostgresInstance(bindir)
    yield instance
    instance.stop()


@pytest.fixture(scope="session", params=BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    """Each store backend in turn; for PostgreSQL the private instance is started then."""
    if request.param == "postgresql":
        request.getfixturevalue("postgres")
    return request.param


@pytest.fixture(scope="session")
def store_env(request: pytest.FixtureRequest, backend: str):
    """`store_env(data_dir)`: the environment that points a store or server on `data_dir` at `backend`
    (on PostgreSQL a database of its own per data directory, so a restart on it finds its data again)."""

    def environment(data_dir: Path) -> dict[str, str]:
        if backend == "sqlite":
            return {}
        from private_postgres import database_name

        return {"NDFSHADE_DATABASE_URL": request.getfixturevalue("postgres").database(database_name(data_dir))}

    return environment
