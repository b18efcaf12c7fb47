"""`ndfshade serve` argument errors are one clear line and exit status 2 (no server starts)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def serve(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ndfshade_core.cli", "serve", *args], capture_output=True, text=True, timeout=60
    )


def test_help_names_the_options() -> None:
    result = serve("--help")
    assert result.returncode == 0
    for option in ("--host", "--port", "--data", "--workers"):
        assert option in result.stdout


def test_bad_arguments_are_one_line_errors(tmp_path: Path) -> None:
    not_a_dir = tmp_path / "file"
    not_a_dir.write_text("x")
    data = str(tmp_path / "data")
    cases = (
        (["--workers", "0", "--data", data], "--workers"),
        (["--data", str(not_a_dir)], "--data"),
        (["--host", "192.0.2.1", "--port", "1", "--data", data], "--port"),
    )  # an address not ours
    for args, option in cases:
        result = serve(*args)
        assert result.returncode == 2, (args, result.stderr)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("ndfshade serve: error:") and option in lines[0]
