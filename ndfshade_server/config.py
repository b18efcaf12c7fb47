"""What one app is built from: its data directory, its limits, the editor it serves, its public URL."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ndfshade_core.assets import static_dir

from .limits import Limits

STATIC_DIR = static_dir()


@dataclass(frozen=True)
class ServerConfig:
    """Where the server keeps its state, which editor it serves, its limits, and its public base URL.

    `public_url` (``NDFSHADE_PUBLIC_URL``) is what share pages name in og:url and og:image; when
    unset they name the address the connection reached, never the client's Host header.
    """

    data_dir: Path
    limits: Limits = field(default_factory=Limits)
    static_dir: Path = STATIC_DIR
    public_url: str | None = None
