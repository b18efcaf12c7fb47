"""Single flight: concurrent identical requests (same thumbnail, same packed mesh) share one job."""

from __future__ import annotations

import asyncio
from typing import Any, Awaitable, Callable


class SingleFlight:
    """Run one coroutine per key at a time; callers with the same key await the same result."""

    def __init__(self) -> None:
        self._running: dict[tuple, asyncio.Future] = {}

    async def run(self, key: tuple, factory: Callable[[], Awaitable[Any]]) -> Any:
        """The result of `factory()` for `key`, started now or already under way.

        Shielded, so one caller hanging up does not cancel the work the others wait for.
        """
        task = self._running.get(key)
        if task is None:
            task = asyncio.ensure_future(factory())
            self._running[key] = task
            task.add_done_callback(lambda _: self._running.pop(key, None))
        return await asyncio.shield(task)
