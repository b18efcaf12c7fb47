"""Run a coroutine to completion from synchronous test code, whatever event loop this thread has.

Once a test on this worker has used Playwright's sync API (the session's browser), its event
loop stays marked as running in the main thread and `asyncio.run` there refuses; a thread of
its own has no loop, so the coroutine runs there, and its result or exception comes back."""

from __future__ import annotations

import asyncio
from collections.abc import Coroutine
from concurrent.futures import ThreadPoolExecutor
from typing import Any, TypeVar

T = TypeVar("T")


def run_coroutine(coroutine: Coroutine[Any, Any, T]) -> T:
    """`asyncio.run(coroutine)` in a new thread, waited for."""
    with ThreadPoolExecutor(max_workers=1) as executor:
        return executor.submit(asyncio.run, coroutine).result()
