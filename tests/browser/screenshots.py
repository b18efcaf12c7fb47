"""Where browser tests save the screenshots they take: the README's images (examples/screenshots)
under `make screenshots`, else a scratch folder, so a test run leaves the tree clean."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

README_SHOTS = Path(__file__).resolve().parents[2] / "examples" / "screenshots"
SCRATCH_SHOTS = Path(tempfile.gettempdir()) / "ndfshade-screenshots"
REFRESH_ENV = "NDFSHADE_SCREENSHOTS"
"""Set to 1 (as `make screenshots` does) to write the README's images."""


def screenshot_path(name: str) -> Path:
    """The file a test saves screenshot `name` to (its folder exists)."""
    folder = README_SHOTS if os.environ.get(REFRESH_ENV) == "1" else SCRATCH_SHOTS
    folder.mkdir(parents=True, exist_ok=True)
    return folder / name
