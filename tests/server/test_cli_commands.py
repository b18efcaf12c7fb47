"""The server's subcommands come from the server package: the core's CLI names none of it and loads none of it."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import ndfshade_core

SERVER_IMPORT = re.compile(r"^\s*(from|import)\s+ndfshade_server\b", re.M)


def _python(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60).stdout


def test_importing_the_core_cli_loads_no_server_module() -> None:
    loaded = json.loads(
        _python(
            "import json, sys, ndfshade_core.cli; "
            "print(json.dumps(sorted(m for m in sys.modules if m.startswith('ndfshade_server'))))"
        )
    )
    assert loaded == []


def test_no_core_module_imports_the_server_package() -> None:
    core = Path(ndfshade_core.__file__).parent
    importing = [str(path.relative_to(core)) for path in core.rglob("*.py") if SERVER_IMPORT.search(path.read_text())]
    assert importing == []


def test_help_lists_every_subcommand_once() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "ndfshade_core.cli", "--help"], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0
    listed = [line.split()[0] for line in result.stdout.splitlines() if line[:4] == "    " and line[4] != " "]
    assert sorted(listed) == sorted(set(listed))
    assert {"render", "serve", "worker", "db"} <= set(listed)
