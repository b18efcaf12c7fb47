"""A bounded derived-file cache on disk (thumbnails, packed meshes): rebuildable, so not in SQLite.

Keys are tuples of already-validated parts; the file name is their SHA-256, so no request
text ever becomes a path. Files are written to a unique temporary name and renamed into
place, so a reader never sees half a file and concurrent writers of one key don't collide.
The total size is kept under `max_bytes` by deleting the least recently used files (reads
touch a file's mtime), and the cache never writes into the last `reserve_bytes` of free disk,
which are kept for the store: it evicts to stay out, or skips caching. A full disk never fails
a request here: `put` then reports False and the caller serves what it made uncached.
"""

from __future__ import annotations

import errno
import hashlib
import logging
import os
import shutil
import tempfile
import threading
from pathlib import Path
from typing import BinaryIO

DISK_FULL_ERRNOS = (errno.ENOSPC, errno.EDQUOT)
CACHE_VERSION = 2  # the first part of every derived-bytes key (and ETag): bump it to drop all derived bytes
log = logging.getLogger("ndfshade.cache")


def key_digest(key: tuple) -> str:
    """The content address of a derived result: the SHA-256 of its key (validated parts, never raw text)."""
    return hashlib.sha256(repr(key).encode("utf-8")).hexdigest()


class DiskCache:
    """Bytes by key under `directory`, one file per entry, at most `max_bytes` in all."""

    def __init__(self, directory: str | Path, max_bytes: int, reserve_bytes: int = 0) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.max_bytes = max_bytes
        self.reserve_bytes = reserve_bytes
        self._lock = threading.Lock()
        self._total = sum(size for _, _, size in self._entries())

    def _path(self, key: tuple) -> Path:
        digest = key_digest(key)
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

    def open(self, key: tuple) -> BinaryIO | None:
        """The cached entry opened for reading (marking it recently used), or None: for streaming it.

        An open file stays readable when eviction or a rewrite of the key replaces its name."""
        path = self._path(key)
        try:
            handle = open(path, "rb")
        except FileNotFoundError:
            return None
        try:
            os.utime(path)
        except FileNotFoundError:
            pass  # evicted just now: the open file still holds its bytes
        return handle

    def put(self, key: tuple, data: bytes) -> bool:
        """Store `data` under `key` atomically within the budget and the disk reserve; False if not stored."""
        if len(data) > self.max_bytes or not self._room_for(len(data)):
            return False
        path = self._path(key)
        try:
            path.parent.mkdir(exist_ok=True)
            handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=".tmp-")
        except OSError as exc:
            return self._not_stored(exc)
        try:
            with os.fdopen(handle, "wb") as stream:
                stream.write(data)
            previous = path.stat().st_size if path.exists() else 0
            os.replace(temporary, path)
        except OSError as exc:
            Path(temporary).unlink(missing_ok=True)
            return self._not_stored(exc)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
        with self._lock:
            self._total += len(data) - previous
            if self._total > self.max_bytes:
                self._evict(self.max_bytes * 3 // 4)
        return True

    def make_room(self, nbytes: int) -> int:
        """Delete least recently used entries until `nbytes` are freed or none are left; bytes freed."""
        with self._lock:
            target = max(0, self._total - nbytes)
            before = self._total
            self._evict(target)
            return before - self._total

    def _room_for(self, size: int) -> bool:
        """Whether `size` more bytes leave the reserve free, evicting old entries to make it so."""
        shortfall = self.reserve_bytes + size - shutil.disk_usage(self.directory).free
        return shortfall <= 0 or self.make_room(shortfall) >= shortfall

    def _not_stored(self, exc: OSError) -> bool:
        if exc.errno not in DISK_FULL_ERRNOS:
            raise exc
        log.warning("cache: disk full, answer served uncached (%s)", exc.strerror)
        return False

    def _entries(self) -> list[tuple[float, Path, int]]:
        entries = []
        for path in self.directory.glob("*/*"):
            try:
                info = path.stat()
            except FileNotFoundError:
                continue
            entries.append((info.st_mtime, path, info.st_size))
        return entries

    def _evict(self, target: int) -> None:
        """Delete least recently used files until the total is at most `target` bytes (lock held)."""
        entries = sorted(self._entries())
        self._total = sum(size for _, _, size in entries)
        for _, path, size in entries:
            if self._total <= target:
                break
            path.unlink(missing_ok=True)
            self._total -= size
