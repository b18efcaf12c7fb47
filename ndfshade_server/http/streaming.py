"""Large answers streamed from the disk cache in chunks, with a send timeout and bounded bytes in flight.

A client that stops reading used to pin a whole answer in memory: its bytes were read whole and
handed to the transport at once, with no timeout (24 clients not reading a 100 MB radiance took
the server from 267 to 2 722 MiB). Here an answer is read from its cache file `answer_chunk_bytes`
at a time. uvicorn's `send` waits while the transport is over its high-water mark, so a connection
holds at most about one chunk; a chunk is read only once the server-wide `answer_bytes_in_flight`
budget has room for it, so all connections together hold at most that; and a chunk the client does
not take within `send_timeout_s` (or a budget that stays full that long) closes the connection.
An answer the cache could not keep (a full disk) is streamed the same way from memory. Environment
radiance and packed meshes are answered so.
"""

from __future__ import annotations

import asyncio
import logging
import os
from typing import Awaitable, BinaryIO, Callable

from starlette.concurrency import run_in_threadpool
from starlette.responses import Response
from starlette.types import Receive, Scope, Send

log = logging.getLogger("ndfshade.connections")


class ByteBudget:
    """A server-wide count of answer bytes read but not yet handed to a transport."""

    def __init__(self, total: int) -> None:
        self.total = total
        self.free = total
        self._changed = asyncio.Condition()

    async def take(self, size: int, timeout_s: float) -> None:
        """Wait (at most `timeout_s`, else TimeoutError) until `size` bytes are free, and hold them."""
        size = min(size, self.total)
        async with self._changed:
            await asyncio.wait_for(self._changed.wait_for(lambda: self.free >= size), timeout_s)
            self.free -= size

    async def give(self, size: int) -> None:
        async with self._changed:
            self.free += min(size, self.total)
            self._changed.notify_all()


class StreamedAnswer(Response):
    """A 200 whose body comes from an open file (closed at the end) or bytes, one chunk in flight at a time."""

    def __init__(
        self,
        source: BinaryIO | bytes,
        length: int,
        budget: ByteBudget,
        chunk_bytes: int,
        send_timeout_s: float,
        media_type: str,
        headers: dict[str, str],
    ) -> None:
        super().__init__(None, 200, {**headers, "content-length": str(length)}, media_type)
        self.source, self.length = source, length
        self.budget, self.chunk_bytes, self.send_timeout_s = budget, chunk_bytes, send_timeout_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        try:
            await send({"type": "http.response.start", "status": self.status_code, "headers": self.raw_headers})
            sent = 0
            while True:
                size = min(self.chunk_bytes, self.length - sent)
                await self.budget.take(size, self.send_timeout_s)
                try:
                    chunk = await self._read(sent, size)
                    last = sent + size >= self.length
                    message = {"type": "http.response.body", "body": chunk, "more_body": not last}
                    await asyncio.wait_for(send(message), self.send_timeout_s)
                finally:
                    await self.budget.give(size)
                sent += size
                if last:
                    return
        except TimeoutError:
            # Returning with the answer unfinished makes uvicorn close the connection (it logs one line).
            log.warning("closing a connection that took no answer bytes within %g s", self.send_timeout_s)
        finally:
            if not isinstance(self.source, bytes):
                await run_in_threadpool(self.source.close)

    async def peek(self, size: int) -> bytes:
        """The answer's first `size` bytes (a header to read), leaving the stream where it is."""
        if isinstance(self.source, bytes):
            return self.source[:size]
        return await run_in_threadpool(os.pread, self.source.fileno(), size, 0)

    async def _read(self, offset: int, size: int) -> bytes:
        if isinstance(self.source, bytes):
            return self.source[offset : offset + size]
        return await run_in_threadpool(self.source.read, size)


async def cached_answer(
    open_cached: Callable[[], BinaryIO | None],
    make_cached: Callable[[], Awaitable[bytes]],
    budget: ByteBudget,
    chunk_bytes: int,
    send_timeout_s: float,
    media_type: str,
    headers: dict[str, str],
) -> StreamedAnswer:
    """The answer streamed from its cache file, made (and cached) first if it is not there."""
    handle = await run_in_threadpool(open_cached)
    source: BinaryIO | bytes
    if handle is None:
        made = await make_cached()
        handle = await run_in_threadpool(open_cached)
        source = made if handle is None else handle  # a full disk keeps nothing: stream what was made
    else:
        source = handle
    length = len(source) if isinstance(source, bytes) else await run_in_threadpool(_size, source)
    return StreamedAnswer(source, length, budget, chunk_bytes, send_timeout_s, media_type, headers)


def _size(handle: BinaryIO) -> int:
    return os.fstat(handle.fileno()).st_size
