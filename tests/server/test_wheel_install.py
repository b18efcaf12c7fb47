"""A non-editable install (the built wheel in a fresh venv, run outside the checkout) serves the
editor and renders with the shared GLSL: static/ travels as package data."""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

from live_server import LiveServer

from .conftest import material_json


def _fresh_venv_with_wheel(repo_root: Path, tmp_path: Path) -> Path:
    """Build the wheel, install it with --no-deps into a new venv that borrows this venv's
    dependencies (a .pth line, which does not run the editable install's finder)."""
    source = tmp_path / "source"  # a clean copy: a checkout's build/ or egg-info would leak files in
    shutil.copytree(
        repo_root,
        source,
        ignore=shutil.ignore_patterns(
            ".git", ".venv", "build", "*.egg-info", "data", "node_modules", "__pycache__", "examples"
        ),
    )
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(source)], check=True
    )
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=False)
    python = env_dir / "bin" / "python"
    site = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    (Path(site) / "borrowed_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    wheel = next(wheels.glob("ndfshade-*.whl"))
    subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "-q", str(wheel)], check=True
    )
    return python


def test_installed_wheel_serves_the_editor_and_renders(repo_root: Path, tmp_path: Path) -> None:
    python = _fresh_venv_with_wheel(repo_root, tmp_path)
    where = subprocess.run(
        [
            python,
            "-c",
            "import ndfshade_core, ndfshade_static; print(ndfshade_core.__file__, *ndfshade_static.__path__)",
        ],
        capture_output=True,
        text=True,
        check=True,
        cwd=tmp_path,
    ).stdout
    assert str(repo_root) not in where, where
    live = LiveServer(tmp_path / "data", python=str(python), cwd=tmp_path).start()
    try:
        page = live.client.get("/")
        assert page.status_code == 200 and "ndfshade" in page.text
        assert live.client.get("/static/js/main.js").status_code == 200
        assert live.client.get("/static/shaders/model.glsl").status_code == 200
        created = live.client.post("/api/materials", json=material_json())
        assert created.status_code == 201, created.text
        thumbnail = live.client.get(f"/api/materials/{created.json()['id']}/thumbnail.png?size=32")
        assert thumbnail.status_code == 200 and thumbnail.content[:8] == b"\x89PNG\r\n\x1a\n"
    finally:
        live.stop()
