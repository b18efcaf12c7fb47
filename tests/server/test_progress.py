"""The progress channel's reporter: records with the time left from the rate since the first chunk, and
JobCancelled once a cancel is asked."""

from __future__ import annotations

import pytest

from ndfshade_server.queue.progress import JobCancelled, Reporter


def test_the_time_left_comes_from_the_rate_after_start_up() -> None:
    now = [0.0]
    sent: list[dict] = []
    report = Reporter(sent.append, lambda: False, clock=lambda: now[0])
    for at, fraction in ((5.0, 0.0), (60.0, 0.25), (70.0, 0.5)):  # 60 s of start-up before the first chunk
        now[0] = at
        report(fraction, f"{fraction}")
    assert [record["eta_s"] for record in sent] == [None, None, 20.0]
    assert sent[-1] == {"fraction": 0.5, "phrase": "0.5", "eta_s": 20.0}


def test_a_cancel_raises_at_the_next_report() -> None:
    cancelled = [False]
    sent: list[dict] = []
    report = Reporter(sent.append, lambda: cancelled[0])
    report(0.1, "one chunk")
    cancelled[0] = True
    with pytest.raises(JobCancelled):
        report(0.2, "two chunks")
    assert len(sent) == 1
