"""A derived-file cache on disk (thumbnails, packed mesh buffers): rebuildable, so not in SQLite.

Keys are tuples of already-validated parts; the file name is their SHA-256, so no request
text ever becomes a path. Files are written to a unique temporary name and renamed into
place, so a reader never sees half a file and concurrent writers of one key don't collide.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path


class DiskCache:
    """Bytes by key under `directory`, one file per entry."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)

    def _path(self, key: tuple) -> Path:
        digest = hashlib.sha256(repr(key).encode("utf-8")).hexdigest()
        return self.directory / digest[:2] / digest

    def get(self, key: tuple) -> bytes | None:
        """The cached bytes, or None."""
        try:
            return self._path(key).read_bytes()
        except FileNotFoundError:
            return None

    def put(self, key: tuple, data: bytes) -> None:
        """Store `data` under `key` atomically."""
        path = self._path(key)
        path.parent.mkdir(exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=".tmp-")
        try:
            with os.fdopen(handle, "wb") as stream:
                stream.write(data)
            os.replace(temporary, path)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
