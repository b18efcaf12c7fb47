"""A private PostgreSQL for the tests: initdb + pg_ctl from Debian's packages, in a temporary
directory, on a free loopback port; never the system service.

PostgreSQL refuses to run as root, so when the tests run as root (as CI does) the server runs as
`nobody`. Each caller gets a database of its own (`database(name)`), created empty and brought to
the schema by `ndfshade db upgrade`, the command a deployment runs.
"""

from __future__ import annotations

import glob
import hashlib
import os
import shutil
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

import psycopg

SEARCH = ("/usr/lib/postgresql/*/bin",)
SUPERUSER = "ndfshade"


def find_bindir() -> Path | None:
    """The newest Debian PostgreSQL bin directory holding initdb and pg_ctl, or None."""
    found = [
        Path(path)
        for pattern in SEARCH
        for path in glob.glob(pattern)
        if (Path(path) / "initdb").exists() and (Path(path) / "pg_ctl").exists()
    ]
    return max(found, key=lambda path: int(path.parent.name), default=None)


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class PostgresInstance:
    """One running private cluster; `stop()` shuts it down and removes its directory."""

    def __init__(self, bindir: Path) -> None:
        self.bindir = bindir
        self.directory = Path(tempfile.mkdtemp(prefix="ndfshade-pg-"))
        self.port = free_port()
        self._as_user: list[str] = []
        if os.geteuid() == 0:
            self._as_user = ["runuser", "-u", "nobody", "--"]
            shutil.chown(self.directory, "nobody")
        self.data = self.directory / "cluster"
        self._run("initdb", "-D", str(self.data), "-U", SUPERUSER, "--auth=trust", "--locale=C", "-E", "UTF8")
        self._run(
            "pg_ctl",
            "start",
            "-w",
            "-t",
            "60",
            "-D",
            str(self.data),
            "-l",
            str(self.directory / "log"),
            "-o",
            f"-c listen_addresses=127.0.0.1 -p {self.port} -k {self.directory} -c max_connections=300",
        )

    def _run(self, program: str, *args: str) -> None:
        done = subprocess.run(
            [*self._as_user, str(self.bindir / program), *args], capture_output=True, text=True, cwd=self.directory
        )
        if done.returncode != 0:
            log = self.directory / "log"
            raise RuntimeError(
                f"{program} failed: {done.stderr.strip()}{log.read_text()[-2000:] if log.exists() else ''}"
            )

    def url(self, database: str = "postgres") -> str:
        return f"postgresql://{SUPERUSER}@127.0.0.1:{self.port}/{database}"

    def database(self, name: str, upgrade: bool = True) -> str:
        """The URL of database `name`, created empty the first time (then upgraded with the CLI)."""
        with psycopg.connect(self.url(), autocommit=True) as connection:
            if connection.execute("SELECT 1 FROM pg_database WHERE datname = %s", (name,)).fetchone():
                return self.url(name)
            connection.execute(f'CREATE DATABASE "{name}" STRATEGY = FILE_COPY')  # copies the tiny template at once
        if upgrade:
            self._upgrade(name)
        return self.url(name)

    def _upgrade(self, name: str) -> None:
        """`ndfshade db upgrade` on database `name`, as a deployment runs it."""
        done = subprocess.run(
            [sys.executable, "-m", "ndfshade_core.cli", "db", "upgrade"],
            capture_output=True,
            text=True,
            env={**os.environ, "NDFSHADE_DATABASE_URL": self.url(name)},
        )
        assert done.returncode == 0, done.stderr

    def database_on_disk(self, name: str, directory: Path) -> str:
        """The URL of a new upgraded database `name` whose tables live in `directory` (a tablespace)."""
        if self._as_user:
            shutil.chown(directory, "nobody")
        with psycopg.connect(self.url(), autocommit=True) as connection:
            connection.execute(f"CREATE TABLESPACE \"{name}\" LOCATION '{directory}'")
            connection.execute(f'CREATE DATABASE "{name}" TABLESPACE "{name}" STRATEGY = FILE_COPY')
        self._upgrade(name)
        return self.url(name)

    def drop(self, name: str) -> None:
        """Drop database `name` and the tablespace of that name, if there are."""
        with psycopg.connect(self.url(), autocommit=True) as connection:
            connection.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')
            connection.execute(f'DROP TABLESPACE IF EXISTS "{name}"')

    def stop(self) -> None:
        try:
            self._run("pg_ctl", "stop", "-m", "fast", "-D", str(self.data))
        finally:
            shutil.rmtree(self.directory, ignore_errors=True)


def database_name(path: Path) -> str:
    """A database name for a test's data directory (unique per directory, within PostgreSQL's 63 bytes)."""
    return "t" + hashlib.sha256(str(path).encode()).hexdigest()[:40]
