"""The progress channel of a long job: what a job in a worker reports, and how it is asked to stop.

A job function that takes a `report` argument (`jobs.pathtraced`) is handed a `Reporter` by whatever
runs it (a pool worker, `pool.worker_main`; a queue worker, `worker`). Calling it sends a progress
record (fraction done, a short phrase, estimated seconds left) towards the server, and raises
JobCancelled when a cancel was asked, so the job stops at its next chunk boundary (cooperative
cancellation). The server side of one job is its `Tracking`: where progress records go, the cancel
request, and the job's own timeout and grace period (past which a pool kills the worker instead).
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

ProgressRecord = dict[str, Any]
"""``{"fraction": 0…1, "phrase": str, "eta_s": float | None}``."""


class JobCancelled(Exception):
    """The job was cancelled: it stopped between chunks, or its worker was killed past the grace period."""


class Reporter:
    """The `report` a job calls between chunks: `send` a progress record, or raise JobCancelled.

    The time left is extrapolated from the rate since the first report with some work done, so the
    job's start-up (imports, loading the scene, the first chunk's compilation) does not inflate it;
    it is None until a second such report.
    """

    def __init__(
        self,
        send: Callable[[ProgressRecord], None],
        cancelled: Callable[[], bool],
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self._send = send
        self._cancelled = cancelled
        self._clock = clock
        self._first: tuple[float, float] | None = None  # (time, fraction) of the first report past 0

    def check(self) -> None:
        """Raise JobCancelled if a cancel was asked: a checkpoint between blocks of work that reports nothing."""
        if self._cancelled():
            raise JobCancelled("the job was cancelled")

    def __call__(self, fraction: float, phrase: str) -> None:
        self.check()
        fraction = min(1.0, max(0.0, float(fraction)))
        now = self._clock()
        eta = None
        if self._first is None:
            self._first = (now, fraction) if fraction > 0.0 else None
        elif fraction > self._first[1]:
            rate = (fraction - self._first[1]) / max(now - self._first[0], 1e-9)
            eta = round((1.0 - fraction) / rate, 1)
        self._send({"fraction": round(fraction, 4), "phrase": phrase, "eta_s": eta})


@dataclass
class Tracking:
    """The server's side of one tracked job: `on_progress` gets each record (on a pool's feeding
    thread, or the queue client's event loop), `started` is set when a worker takes the job, `cancel`
    asks it to stop; `timeout_s` replaces the role's job timeout; `grace_s` is how long a cancelled
    job may take to stop by itself."""

    on_progress: Callable[[ProgressRecord], None]
    timeout_s: float
    grace_s: float
    started: threading.Event = field(default_factory=threading.Event)
    cancel: threading.Event = field(default_factory=threading.Event)
