"""The server's board of long jobs (``/api/jobs``): each job's state and latest progress, by id.

A long job (a path-traced final render, a paint-by-example solve) is started once per id, the digest
of what it computes, so identical requests share one job; it runs as an asyncio task that awaits a
worker job with a `progress.Tracking` and stores its result before it counts as done. States: queued
(no worker has taken it), running, done, failed, cancelled. At most `in_flight` jobs of each kind are
queued or running at once, so a minutes-long render never blocks a solve. A finished record is kept
for the last KEEP_FINISHED jobs (a done job's result outlives its record in the cache, where the
route finds it). The board lives in one server process.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any, Awaitable, Callable

from ndfshade_core.errors import InputError

from .pool import JobStopped
from .progress import JobCancelled, ProgressRecord, Tracking

KEEP_FINISHED = 256
ACTIVE = ("queued", "running")


class TooManyJobs(Exception):
    """`in_flight` long jobs of a kind are already queued or running; retry after `retry_after` seconds."""

    def __init__(self, kind: str, in_flight: int, retry_after: int) -> None:
        super().__init__(
            f"{in_flight} {kind} job{'s are' if in_flight != 1 else ' is'} already queued or running (the "
            f"jobs_in_flight limit); retry when one ends, or cancel it"
        )
        self.retry_after = retry_after


@dataclass
class LongJob:
    """One job's record; `progress` is the fraction done, `eta_s` the estimated seconds left."""

    id: str
    kind: str
    tracking: Tracking
    state: str = "queued"
    progress: float = 0.0
    phrase: str = "waiting for a render worker"
    eta_s: float | None = None
    error: str | None = None
    error_field: str | None = None
    created: float = field(default_factory=time.monotonic)
    task: asyncio.Task | None = None

    def state_now(self) -> str:
        """The state, `running` from the moment a worker takes a queued job."""
        return "running" if self.state == "queued" and self.tracking.started.is_set() else self.state

    def to_json(self) -> dict[str, Any]:
        answer: dict[str, Any] = {
            "id": self.id,
            "state": self.state_now(),
            "progress": self.progress,
            "phrase": self.phrase,
            "eta_s": self.eta_s,
        }
        if self.error is not None:
            answer["error"] = {"message": self.error, "field": self.error_field}
        return answer


class JobBoard:
    """Long jobs of one server; `start` and `cancel` run on its event loop."""

    def __init__(self, in_flight: int, timeout_s: float, grace_s: float) -> None:
        self.in_flight = in_flight
        self.timeout_s = timeout_s
        self.grace_s = grace_s
        self._jobs: OrderedDict[str, LongJob] = OrderedDict()

    def get(self, job_id: str) -> LongJob | None:
        return self._jobs.get(job_id)

    def start(self, job_id: str, kind: str, work: Callable[[Tracking], Awaitable[None]]) -> LongJob:
        """The job of `job_id`: the active one, or a new `kind` of job running `work(tracking)` (which stores
        the result); TooManyJobs when `in_flight` others of its kind are active."""
        current = self._jobs.get(job_id)
        if current is not None and current.state in ACTIVE:
            return current
        active = [job for job in self._jobs.values() if job.state in ACTIVE and job.kind == kind]
        if len(active) >= self.in_flight:
            raise TooManyJobs(kind, self.in_flight, self._retry_after(active))
        job = LongJob(job_id, kind, Tracking(lambda record: None, self.timeout_s, self.grace_s))
        job.tracking.on_progress = lambda record: self._progressed(job, record)
        self._jobs[job_id] = job
        self._jobs.move_to_end(job_id)
        job.task = asyncio.create_task(self._run(job, work))
        self._forget_old()
        return job

    async def cancel(self, job_id: str) -> LongJob | None:
        """Ask the job to stop and wait (at most its grace period and a little) until it has; None if unknown."""
        job = self._jobs.get(job_id)
        if job is None or job.state not in ACTIVE or job.task is None:
            return job
        job.tracking.cancel.set()
        if not job.tracking.started.is_set():
            job.task.cancel()  # still queued: dropped from the pool's queue at once
        with contextlib.suppress(asyncio.TimeoutError, asyncio.CancelledError):
            await asyncio.wait_for(asyncio.shield(job.task), self.grace_s + 5.0)
        return job

    async def close(self) -> None:
        """Cancel every active job (the server is stopping)."""
        tasks = [job.task for job in self._jobs.values() if job.task is not None and not job.task.done()]
        for job in self._jobs.values():
            job.tracking.cancel.set()
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)

    def _progressed(self, job: LongJob, record: ProgressRecord) -> None:
        job.progress, job.phrase, job.eta_s = record["fraction"], record["phrase"], record["eta_s"]

    async def _run(self, job: LongJob, work: Callable[[Tracking], Awaitable[None]]) -> None:
        try:
            await work(job.tracking)
        except (asyncio.CancelledError, JobCancelled, JobStopped):
            job.state, job.phrase, job.eta_s = "cancelled", "cancelled", None
            return
        except InputError as exc:
            job.state, job.error, job.error_field = "failed", exc.message, exc.field
        except Exception as exc:  # noqa: BLE001 - the job's failure is its record's, shown to whoever polls
            job.state, job.error = "failed", str(exc) or type(exc).__name__
        else:
            job.state, job.progress, job.phrase, job.eta_s = "done", 1.0, "done", 0.0
            return
        job.phrase, job.eta_s = "failed", None

    def _retry_after(self, active: list[LongJob]) -> int:
        """Seconds until the soonest active job is likely done (its ETA), at least 1."""
        estimates = [job.eta_s for job in active if job.eta_s is not None]
        return max(1, math.ceil(min(estimates))) if estimates else 5

    def _forget_old(self) -> None:
        finished = [key for key, job in self._jobs.items() if job.state not in ACTIVE]
        for key in finished[: max(0, len(finished) - KEEP_FINISHED)]:
            del self._jobs[key]
