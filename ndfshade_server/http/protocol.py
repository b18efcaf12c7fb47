"""uvicorn's h11 protocol with two guards it lacks: a deadline for request heads, a cap on open connections.

Each connection has `header_timeout_s` to deliver a complete request head, counted from when it
opens or finishes its previous answer; past that it is closed (slowloris). uvicorn's own
keep-alive timeout stops at the first byte of a next request, and its `limit_concurrency`
answers 503 to every new request once idle sockets fill it, so neither bounds an idle attacker.
Past `max_connections` open connections, one is closed to make room: the one idle longest among
those that never completed a request (a reconnect flood's sockets), else the one idle longest, so
idle sockets can neither starve real clients — a keep-alive client that has been served outlives
them — nor use up file descriptors. Refusals are logged as counted lines, at most one per kind per interval.
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections import OrderedDict
from typing import Any

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol

log = logging.getLogger("ndfshade.connections")
LOG_INTERVAL_S = 10.0


class RateLimitedLog(logging.Filter):
    """Let one record per (logger, message) through per interval; the next one says how many were dropped."""

    def __init__(self, interval_s: float = LOG_INTERVAL_S) -> None:
        super().__init__()
        self.interval_s = interval_s
        self._last: dict[tuple[str, Any], float] = {}
        self._dropped: dict[tuple[str, Any], int] = {}

    def filter(self, record: logging.LogRecord) -> bool:
        key = (record.name, record.msg)
        now = time.monotonic()
        if now - self._last.get(key, -self.interval_s) < self.interval_s:
            self._dropped[key] = self._dropped.get(key, 0) + 1
            return False
        self._last[key] = now
        dropped = self._dropped.pop(key, 0)
        if dropped:
            record.msg = f"{record.msg} [{dropped} more like this in the last {self.interval_s:g} s not logged]"
        return True


def rate_limit_logs(*names: str, interval_s: float = LOG_INTERVAL_S) -> None:
    """Attach one `RateLimitedLog` to each named logger (connection refusals, asyncio, uvicorn errors)."""
    limiter = RateLimitedLog(interval_s)
    for name in names:
        logging.getLogger(name).addFilter(limiter)


def guarded_protocol(header_timeout_s: float, max_connections: int) -> type[H11Protocol]:
    """An H11Protocol class with the head deadline and the connection cap (module docstring)."""
    # connections waiting for a request head, oldest first: those never served, and served ones
    silent: OrderedDict[GuardedProtocol, asyncio.TimerHandle] = OrderedDict()
    waiting: OrderedDict[GuardedProtocol, asyncio.TimerHandle] = OrderedDict()

    class GuardedProtocol(H11Protocol):
        served = False  # this connection has completed a request

        def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
            super().connection_made(transport)
            self._track()
            if len(self.connections) > max_connections:
                oldest = next(iter(silent), None) or next(iter(waiting), self)
                log.warning("connection limit (%d) reached: closing the connection idle longest", max_connections)
                oldest._close()

        def connection_lost(self, exc: Exception | None) -> None:
            self._stop_waiting()
            super().connection_lost(exc)

        def data_received(self, data: bytes) -> None:
            super().data_received(data)
            self._track()

        def on_response_complete(self) -> None:
            super().on_response_complete()
            self.served = True
            self._track()

        def _track(self) -> None:
            """Start the head deadline while no request head is in, stop it once one is."""
            if self.transport.is_closing() or self.conn.their_state is not h11.IDLE:
                self._stop_waiting()
            elif self not in silent and self not in waiting:
                queue = waiting if self.served else silent
                queue[self] = self.loop.call_later(header_timeout_s, self._head_timed_out)

        def _stop_waiting(self) -> None:
            for queue in (silent, waiting):
                timer = queue.pop(self, None)
                if timer is not None:
                    timer.cancel()

        def _head_timed_out(self) -> None:
            log.warning("closing connections that sent no complete request head within %g s", header_timeout_s)
            self._close()

        def _close(self) -> None:
            self._stop_waiting()
            if not self.transport.is_closing():
                self.transport.close()

    return GuardedProtocol
