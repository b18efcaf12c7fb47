"""Stopping a job keeps its warm worker; a killed worker's place goes to a warm spare (issue 23, item 6).

One embedded render pool: one worker and one warm spare, real processes with real EGL renderers.
A reference render under the studio environment takes minutes here, so one that answers
"cancelled" (JobCancelled, the worker's own answer) seconds after it was abandoned stopped at a
checkpoint; a worker frozen with SIGSTOP cannot, so past the grace period it is killed and the
spare takes its place without a start-up wait (the pool's own `last_restart_s`).
"""

from __future__ import annotations

import os
import signal
import time
from typing import Callable, Iterator

import pytest

from ndfshade_server.queue.pool import JobStopped, WorkerPool
from ndfshade_server.queue.progress import JobCancelled

from .conftest import material_json

GRACE_S = 5.0
SLOW = {  # 128² reference under an environment: over a minute of quadrature on this machine
    "width": 128,
    "height": 128,
    "mesh": {"builtin": "sphere", "subdivisions": 4},
    "environment": {"builtin": "studio"},
}
QUICK = {"width": 16, "height": 16, "mesh": {"builtin": "sphere", "subdivisions": 2}}
WARM_UP = dict(SLOW, width=4, height=4)  # builds the studio environment once in the worker (seconds, no checkpoint)


def reference_render(scene: dict) -> dict:
    return {
        "scene": scene,
        "material": material_json(),
        "tier": "reference",
        "clamp_s": False,
        "vertex_ndf_coords": False,
        "max_pixels": 1 << 24,
    }


def wait_until(condition: Callable[[], bool], seconds: float = 120.0) -> None:
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, "the pool never reached the state"
        time.sleep(0.02)


@pytest.fixture(scope="module")
def pool() -> Iterator[WorkerPool]:
    pool = WorkerPool("render", 1, 8, timeout_s=600.0, grace_s=GRACE_S, warm_spares=1)
    pool.start()
    wait_until(lambda: pool.stats()["ready"] == 1 and pool.stats()["spares"] == 1)
    yield pool
    pool.close()


def worker_pid(pool: WorkerPool) -> int | None:
    return pool._slots[0]._pid()


def test_an_abandoned_reference_render_stops_and_its_worker_serves_the_next_job(pool: WorkerPool) -> None:
    pool.submit("render", **reference_render(WARM_UP)).future.result(timeout=120)
    before, pid = pool.stats(), worker_pid(pool)
    job = pool.submit("render", stoppable=True, **reference_render(SLOW))
    wait_until(lambda: pool.stats()["busy"] == 1)
    time.sleep(0.5)  # well into the render
    asked = time.monotonic()
    job.abandoned.set()
    error = job.future.exception(timeout=120)
    stopped_s = time.monotonic() - asked
    print(f"\nabandoned reference render stopped {stopped_s:.2f} s after its client left, worker kept")
    assert isinstance(error, JobCancelled), error  # the worker's answer: it stopped by itself
    assert stopped_s < GRACE_S
    quick = pool.submit("render", **reference_render(QUICK))
    assert quick.future.result(timeout=60)["width"] == 16
    after = pool.stats()
    assert worker_pid(pool) == pid and after["restarts"] == before["restarts"]
    assert after["stopped"] == before["stopped"] + 1


def test_a_worker_killed_past_its_grace_is_replaced_by_the_warm_spare(pool: WorkerPool) -> None:
    wait_until(lambda: pool.stats()["spares"] == 1)
    before, frozen, spare = pool.stats(), worker_pid(pool), pool._spares[0].process.pid
    job = pool.submit("render", stoppable=True, **reference_render(SLOW))
    wait_until(lambda: pool.stats()["busy"] == 1)
    assert frozen is not None
    os.kill(frozen, signal.SIGSTOP)  # it can reach no checkpoint: killed past the grace period
    job.abandoned.set()
    assert isinstance(job.future.exception(timeout=GRACE_S + 30), JobStopped)
    quick = pool.submit("render", **reference_render(QUICK))
    assert quick.future.result(timeout=60)["width"] == 16
    after = pool.stats()
    print(f"\nworker killed past its grace: the spare took its place in {after['last_restart_s']} s")
    assert worker_pid(pool) == spare  # the spare answered the next job
    assert after["spares_used"] == before["spares_used"] + 1 and after["restarts"] == before["restarts"] + 1
    assert after["last_restart_s"] < 1.0  # kill to ready: no start-up wait (a fresh render worker takes 2-9 s)
    wait_until(lambda: pool.stats()["spares"] == 1)  # a new spare was started in the background
    assert pool._spares[0].process.pid not in (frozen, spare)
