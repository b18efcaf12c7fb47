"""Single flight: concurrent identical requests (same thumbnail, same packed mesh) share one job."""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
from typing import Any, Awaitable, Callable


@dataclass
class _Flight:
    task: asyncio.Future
    waiters: int = 0


class SingleFlight:
    """Run one coroutine per key at a time; callers with the same key await the same result."""

    def __init__(self) -> None:
        self._running: dict[tuple, _Flight] = {}

    async def run(self, key: tuple, factory: Callable[[], Awaitable[Any]]) -> Any:
        """The result of `factory()` for `key`, started now or already under way.

        One caller hanging up does not cancel the work the others wait for; when the last one
        leaves, the work is cancelled (a queued job is dropped, see `pool`).
        """
        flight = self._running.get(key)
        if flight is None:
            flight = _Flight(asyncio.ensure_future(factory()))
            self._running[key] = flight
            flight.task.add_done_callback(lambda _: self._forget(key, flight))
        flight.waiters += 1
        try:
            return await asyncio.shield(flight.task)
        finally:
            flight.waiters -= 1
            if flight.waiters == 0 and not flight.task.done():
                self._forget(key, flight)  # a later caller starts afresh instead of joining a cancelled task
                flight.task.cancel()

    def _forget(self, key: tuple, flight: _Flight) -> None:
        if self._running.get(key) is flight:
            del self._running[key]
