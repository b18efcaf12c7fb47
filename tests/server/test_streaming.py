"""Streamed answers (`ndfshade_server.http.streaming`) against a real file and a real event loop: chunk
by chunk, within the server-wide budget, and cut off when the client takes nothing within the timeout."""

from __future__ import annotations

import asyncio
from pathlib import Path

import pytest
from async_run import run_coroutine

from ndfshade_server.http.streaming import ByteBudget, StreamedAnswer

DATA = bytes(range(256)) * 1000  # 256 000 bytes


def answer(source, budget: ByteBudget, timeout_s: float = 1.0) -> StreamedAnswer:
    return StreamedAnswer(source, len(DATA), budget, 10_000, timeout_s, "application/octet-stream", {"etag": '"x"'})


def run(streamed: StreamedAnswer, send) -> None:
    async def receive() -> dict:
        return {"type": "http.disconnect"}

    run_coroutine(streamed({"type": "http", "method": "GET"}, receive, send))


def test_an_answer_goes_out_in_chunks_from_its_file(tmp_path: Path) -> None:
    (tmp_path / "entry").write_bytes(DATA)
    messages: list[dict] = []

    async def send(message: dict) -> None:
        messages.append(message)

    handle = open(tmp_path / "entry", "rb")
    budget = ByteBudget(25_000)
    run(answer(handle, budget), send)
    start, *bodies = messages
    assert dict(start["headers"])[b"content-length"] == str(len(DATA)).encode()
    assert max(len(m["body"]) for m in bodies) == 10_000 and b"".join(m["body"] for m in bodies) == DATA
    assert [m["more_body"] for m in bodies] == [True] * (len(bodies) - 1) + [False]
    assert handle.closed and budget.free == budget.total


def test_a_client_that_takes_nothing_is_cut_off_and_its_bytes_freed() -> None:
    sent: list[dict] = []

    async def stalled_send(message: dict) -> None:
        sent.append(message)
        if message["type"] == "http.response.body" and len(sent) > 2:
            await asyncio.sleep(3600)  # the transport never drains

    budget = ByteBudget(25_000)
    run(answer(DATA, budget, timeout_s=0.2), stalled_send)
    assert len(sent) == 3 and sent[-1]["more_body"] is True  # stopped mid-answer, never finished
    assert budget.free == budget.total


def test_the_budget_holds_bytes_in_flight_across_answers() -> None:
    async def scenario() -> None:
        budget = ByteBudget(10)
        await budget.take(8, 1.0)
        with pytest.raises(TimeoutError):
            await budget.take(5, 0.05)
        waiter = asyncio.create_task(budget.take(5, 1.0))
        await asyncio.sleep(0.01)
        assert not waiter.done()
        await budget.give(8)
        await waiter
        assert budget.free == 5

    run_coroutine(scenario())
