"""A bounded derived-file cache on disk (thumbnails, packed meshes): rebuildable, so not in SQLite.

Keys are tuples of already-validated parts; the file name is their SHA-256, so no request
text ever becomes a path. Files are written to a unique temporary name and renamed into
place, so a reader never sees half a file and concurrent writers of one key don't collide.
The total size is kept under `max_bytes` by deleting the least recently used files (reads
touch a file's mtime), so no stream of distinct requests can fill the disk.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import threading
from pathlib import Path


class DiskCache:
    """Bytes by key under `directory`, one file per entry, at most `max_bytes` in all."""

    def __init__(self, directory: str | Path, max_bytes: int) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.max_bytes = max_bytes
        self._lock = threading.Lock()
        self._total = sum(size for _, _, size in self._entries())

    def _path(self, key: tuple) -> Path:
        digest = hashlib.sha256(repr(key).encode("utf-8")).hexdigest()
        return self.directory / digest[:2] / digest

    def get(self, key: tuple) -> bytes | None:
        """The cached bytes (marking the entry recently used), or None."""
        path = self._path(key)
        try:
            data = path.read_bytes()
            os.utime(path)
        except FileNotFoundError:
            return None
        return data

    def put(self, key: tuple, data: bytes) -> None:
        """Store `data` under `key` atomically, evicting old entries to stay within the budget."""
        if len(data) > self.max_bytes:
            return
        path = self._path(key)
        path.parent.mkdir(exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=".tmp-")
        try:
            with os.fdopen(handle, "wb") as stream:
                stream.write(data)
            previous = path.stat().st_size if path.exists() else 0
            os.replace(temporary, path)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
        with self._lock:
            self._total += len(data) - previous
            if self._total > self.max_bytes:
                self._evict()

    def _entries(self) -> list[tuple[float, Path, int]]:
        entries = []
        for path in self.directory.glob("*/*"):
            try:
                info = path.stat()
            except FileNotFoundError:
                continue
            entries.append((info.st_mtime, path, info.st_size))
        return entries

    def _evict(self) -> None:
        """Delete least recently used files until the total is at most 3/4 of the budget."""
        entries = sorted(self._entries())
        self._total = sum(size for _, _, size in entries)
        for _, path, size in entries:
            if self._total <= self.max_bytes * 3 // 4:
                break
            path.unlink(missing_ok=True)
            self._total -= size
