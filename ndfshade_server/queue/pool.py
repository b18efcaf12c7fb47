"""Fixed pools of worker *processes* with a bounded queue, per-job timeouts and respawn.

The server runs two pools (roles in `jobs`): render workers and ingest workers. pyrender on
EGL allows one live GL context per process safely (deleting one renderer tears down the
process-wide EGL display), so each worker is a separate process started with the ``spawn``
method; a render worker imports pyrender once and keeps its renderer warm for its whole life.
Jobs and results cross a pipe as plain JSON-like values and bytes, never pickled domain
objects; large byte strings (uploads, pixels) go as separate pipe messages, never copied into a
pickle (`send_message`). One thread in the server feeds each worker. A job that outlives its timeout gets
its worker killed (JobTimeout, 504); a worker that dies mid-job fails only that job
(WorkerCrashed, 503); either way the slot starts a fresh worker before taking the next job.
When the queue is full, `submit` raises PoolBusy with a Retry-After estimate (503).

Abandoned work is dropped: a queued job whose awaiting request is cancelled (its client hung
up) is skipped, and a running one submitted as `stoppable` (reference-tier renders, fits, solves)
is stopped: a kind that checks its worker's cancel flag between blocks of work (`jobs.COOPERATIVE`)
has the flag set and stops within a block, its worker living on; one not stopped `grace_s` later,
or a stoppable kind that never checks, has its worker killed and replaced. A worker whose resident memory has grown past
`memory_bytes` is replaced after answering its job, so a leak or a fragmented heap from large
uploads costs a restart instead of the machine.

A replaced worker's place is taken at once by a warm spare where the pool keeps `warm_spares` of
them (started once the slots are warm, and again in the background each time one is taken), so a
kill costs the next job no start-up (2–9 s for a render worker); without a spare, the slot starts a
fresh worker and waits for it.

A job submitted with a `progress.Tracking` (long renders) runs under its own timeout; the records
its worker sends while it runs go to `Tracking.on_progress`, and a cancel sets the worker's cancel
flag, which the job checks between chunks (it answers JobCancelled and the worker lives on); a job
that has not stopped `grace_s` later has its worker killed and replaced, as a timed-out one.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import io
import logging
import math
import multiprocessing
import os
import pickle
import queue
import signal
import threading
import time
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any, NoReturn

from ndfshade_core.errors import InputError

from .jobs import COOPERATIVE
from .progress import JobCancelled, Reporter, Tracking

STARTUP_TIMEOUT_S = 120.0
OUT_OF_BAND_BYTES = 256 * 1024  # byte strings from this size cross the pipe outside the pickle
ABANDON_POLL_S = 0.05  # how often a running stoppable job is checked for abandonment
SPARE_RETRY_S = 5.0  # pause before starting another spare after one failed to start
_STOP = object()
log = logging.getLogger("ndfshade.workers")


@dataclass
class _Job:
    """One queued job: what to run, where its result goes, and whether it may be stopped midway."""

    work: tuple[str, dict]
    future: concurrent.futures.Future
    stoppable: bool = False
    tracking: Tracking | None = None
    abandoned: threading.Event = field(default_factory=threading.Event)


class PoolBusy(Exception):
    """The queue is full; try again after `retry_after` seconds."""

    def __init__(self, retry_after: int) -> None:
        super().__init__(f"the server is busy (work queue full); retry after {retry_after} s")
        self.retry_after = retry_after


class WorkerCrashed(Exception):
    """The worker process died while running this job (it has been replaced)."""


class JobTimeout(Exception):
    """The job ran past the per-job timeout (its worker was killed and replaced)."""


class JobFailed(Exception):
    """The job raised an unexpected error inside the worker (the worker lives on)."""


class JobStopped(Exception):
    """Nobody waited for the running job any more: it stopped, or its worker was killed and replaced."""


@dataclass
class _Started:
    """A worker process just started (a spare, or a slot's), the pipe to it, and its cancel flag."""

    process: multiprocessing.process.BaseProcess
    conn: Connection
    cancel_flag: Any


def _alive(process: multiprocessing.process.BaseProcess) -> bool:
    """Whether a process runs; watches its sentinel and never reaps, so /healthz may call it."""
    return not wait([process.sentinel], timeout=0)


def _wait_ready(conn: Connection) -> bool:
    """Wait for a started worker's ``ready`` message; False if it died or stayed silent too long."""
    try:
        return conn.poll(STARTUP_TIMEOUT_S) and conn.recv()[0] == "ready"
    except (EOFError, OSError):
        return False


class WorkerPool:
    """`size` worker processes of one role fed from one queue of at most `queue_limit` waiting jobs."""

    def __init__(
        self,
        role: str,
        size: int,
        queue_limit: int,
        timeout_s: float,
        memory_bytes: int | None = None,
        grace_s: float = 10.0,
        warm_spares: int = 0,
    ) -> None:
        self.role = role
        self.size = size
        self.timeout_s = timeout_s
        self.memory_bytes = memory_bytes
        self.grace_s = grace_s
        self.warm_spares = warm_spares
        self._spares: list[_Started] = []  # warm and idle, oldest first
        self._starting: _Started | None = None  # the spare being warmed up
        self._spare_change = threading.Condition()
        self._keeper = threading.Thread(target=self._keep_spares, name=f"{role}-spares", daemon=True)
        self._jobs: queue.Queue = queue.Queue(maxsize=queue_limit)
        self._context = multiprocessing.get_context("spawn")
        self._slots = [_Slot(self, index) for index in range(size)]
        self._lock = threading.Lock()
        self._closed = False
        self._mean_s = 0.5
        self.completed = 0
        self.cancelled = 0  # queued jobs dropped because nobody waited for them
        self.stopped = 0  # running jobs stopped because nobody waited for them
        self.recycled = 0  # workers replaced for passing the memory mark
        self.restarts = 0
        self.spares_used = 0  # restarts answered by a warm spare
        self.last_restart_s: float | None = None

    def start(self) -> None:
        """Start every worker process and its feeding thread (workers warm up in parallel)."""
        for slot in self._slots:
            slot.start()
        if self.warm_spares:
            self._keeper.start()

    def submit(self, kind: str, stoppable: bool = False, tracking: Tracking | None = None, **payload: Any) -> _Job:
        """Queue a job; raises PoolBusy when the queue is full."""
        job = _Job((kind, payload), concurrent.futures.Future(), stoppable, tracking)
        if self._closed:
            raise PoolBusy(1)
        try:
            self._jobs.put_nowait(job)
        except queue.Full:
            raise PoolBusy(self.retry_after()) from None
        return job

    async def run(self, kind: str, stoppable: bool = False, tracking: Tracking | None = None, **payload: Any) -> Any:
        """Submit a job and await its result (re-raising what the worker raised).

        Cancelling the caller drops the job if it is still queued, and stops it if it is running
        and `stoppable` (its worker is replaced). `tracking`: module docstring.
        """
        job = self.submit(kind, stoppable, tracking, **payload)
        try:
            return await asyncio.wrap_future(job.future)  # cancelling this cancels a queued future
        except asyncio.CancelledError:
            job.abandoned.set()
            raise

    def retry_after(self) -> int:
        """Seconds until a queue slot is likely free: waiting jobs × mean job time / workers."""
        return max(1, math.ceil((self._jobs.qsize() + 1) * self._mean_s / self.size))

    def stats(self) -> dict[str, Any]:
        """Pool state for /healthz."""
        return {
            "size": self.size,
            "alive": sum(slot.alive() for slot in self._slots),
            "ready": sum(slot.alive() and slot.ready for slot in self._slots),
            "busy": sum(slot.busy for slot in self._slots),
            "queued": self._jobs.qsize(),
            "completed": self.completed,
            "cancelled": self.cancelled,
            "stopped": self.stopped,
            "recycled": self.recycled,
            "restarts": self.restarts,
            "spares_used": self.spares_used,
            "spares": len(self._spares),
            "last_restart_s": self.last_restart_s,
        }

    def close(self) -> None:
        """Fail waiting jobs, stop the threads and kill the workers."""
        self._closed = True
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                break
            if job.future.set_running_or_notify_cancel():
                job.future.set_exception(WorkerCrashed("server is shutting down"))
        for _ in self._slots:
            self._jobs.put(_STOP)
        for slot in self._slots:
            slot.stop()
        with self._spare_change:
            spares = self._spares + ([] if self._starting is None else [self._starting])
            self._spares = []
            self._spare_change.notify_all()
        for spare in spares:
            spare.process.kill()
            spare.process.join(timeout=5.0)
        if self._keeper.is_alive():
            self._keeper.join(timeout=5.0)

    def _launch(self, name: str) -> _Started:
        """Start one worker process of the role (it warms up, then says ``ready``)."""
        parent, child = self._context.Pipe()
        cancel_flag = self._context.Event()
        process = self._context.Process(
            target=worker_main, args=(child, self.role, cancel_flag), daemon=True, name=f"ndfshade-{self.role}-{name}"
        )
        process.start()
        child.close()
        return _Started(process, parent, cancel_flag)

    def _take_spare(self) -> _Started | None:
        """A warm spare for a slot whose worker is gone (the keeper starts another), or None."""
        with self._spare_change:
            while self._spares:
                spare = self._spares.pop(0)
                self._spare_change.notify()
                if _alive(spare.process):
                    return spare
                spare.conn.close()
        return None

    def _keep_spares(self) -> None:
        """Thread body: once the slots are warm (so spares never slow the server's start), keep
        `warm_spares` warm workers in reserve, starting one whenever one is taken."""
        until = time.monotonic() + STARTUP_TIMEOUT_S
        while not self._closed and time.monotonic() < until and not all(s.ready or not s.alive() for s in self._slots):
            time.sleep(0.1)
        while True:
            with self._spare_change:
                while not self._closed and len(self._spares) >= self.warm_spares:
                    self._spare_change.wait()
                if self._closed:
                    return
                spare = self._starting = self._launch(f"spare-{self.spares_used + len(self._spares)}")
            ready = _wait_ready(spare.conn)
            with self._spare_change:
                self._starting = None
                if ready and not self._closed:
                    self._spares.append(spare)
                    continue
            spare.process.kill()
            spare.process.join(timeout=5.0)
            spare.conn.close()
            if self._closed:
                return
            log.warning("%s spare worker (pid %s) failed to start", self.role, spare.process.pid)
            with self._spare_change:
                self._spare_change.wait(SPARE_RETRY_S)

    def _ended(self, seconds: float) -> None:
        with self._lock:
            self.completed += 1
            self._mean_s = 0.8 * self._mean_s + 0.2 * seconds

    def _count(self, counter: str) -> None:
        with self._lock:
            setattr(self, counter, getattr(self, counter) + 1)

    def _restarted(self, seconds: float, spare: bool = False) -> None:
        with self._lock:
            self.restarts += 1
            self.spares_used += spare
            self.last_restart_s = round(seconds, 3)


class _Slot:
    """One worker process, the pipe to it, and the server thread that feeds it."""

    def __init__(self, pool: WorkerPool, index: int) -> None:
        self.pool = pool
        self.index = index
        self.process: multiprocessing.process.BaseProcess | None = None
        self.conn: Connection | None = None
        self.cancel_flag: Any = None  # the worker's multiprocessing.Event, set to ask its tracked job to stop
        self.ready = False
        self.busy = False  # a job has been handed to the worker process and not answered yet
        self.thread = threading.Thread(target=self._loop, name=f"{pool.role}-slot-{index}", daemon=True)

    def start(self) -> None:
        self._spawn()
        self.thread.start()

    def alive(self) -> bool:
        """Whether the worker process runs (`_alive`)."""
        return self.process is not None and _alive(self.process)

    def stop(self) -> None:
        self._kill()
        self.thread.join(timeout=5.0)

    def _spawn(self) -> None:
        self._take(self.pool._launch(str(self.index)), ready=False)

    def _take(self, started: _Started, ready: bool) -> None:
        self.process, self.conn, self.cancel_flag, self.ready = (
            started.process,
            started.conn,
            started.cancel_flag,
            ready,
        )

    def _pid(self) -> int | None:
        """The current worker's pid, for logs (None before the first start)."""
        return self.process.pid if self.process is not None else None

    def _kill(self) -> None:
        if self.process is not None:
            self.process.kill()
            self.process.join(timeout=5.0)
        if self.conn is not None:
            self.conn.close()
        self.ready = False

    def _replace(self) -> None:
        """Kill the current worker and put a warm spare in its place, else start a fresh one and wait for it."""
        began = time.perf_counter()
        old = self._pid()
        self._kill()
        if self.pool._closed:
            return
        spare = self.pool._take_spare()
        if spare is not None:
            self._take(spare, ready=True)
            self.pool._restarted(time.perf_counter() - began, spare=True)
            log.warning(
                "%s worker %d: pid %s replaced by the warm spare pid %s", self.pool.role, self.index, old, self._pid()
            )
            return
        self._spawn()
        try:
            self._await_ready()
        except WorkerCrashed:
            log.warning("%s worker %d: replacement for pid %s failed to start", self.pool.role, self.index, old)
            return  # the next job's _run tries again
        self.pool._restarted(time.perf_counter() - began)
        log.warning(
            "%s worker %d: pid %s replaced by pid %s in %.2f s",
            self.pool.role,
            self.index,
            old,
            self._pid(),
            time.perf_counter() - began,
        )

    def _await_ready(self) -> None:
        assert self.conn is not None
        if not _wait_ready(self.conn):
            raise WorkerCrashed(f"{self.pool.role} worker failed to start")
        self.ready = True

    def _loop(self) -> None:
        try:
            self._await_ready()
        except WorkerCrashed:
            self._kill()  # the first job starts a fresh one
        while True:
            job = self.pool._jobs.get()
            if job is _STOP:
                return
            if not job.future.set_running_or_notify_cancel():
                self.pool._count("cancelled")
                continue
            if job.tracking is not None and job.tracking.cancel.is_set():
                job.future.set_exception(JobCancelled("the job was cancelled before it started"))
                continue
            began = time.perf_counter()
            try:
                result = self._run(job)
            except BaseException as exc:  # noqa: BLE001 - every failure goes back to the waiting request
                self.pool._ended(time.perf_counter() - began)
                job.future.set_exception(exc)
            else:
                self.pool._ended(time.perf_counter() - began)
                job.future.set_result(result)
            if self.alive() and self._over_memory():
                self.pool._count("recycled")
                self._kill()
            if not self.alive():
                self._replace()  # after answering, so the failed request is not kept waiting

    def _over_memory(self) -> bool:
        """Whether the worker's resident memory is past the pool's mark (read from /proc)."""
        pid = self._pid()
        if self.pool.memory_bytes is None or pid is None:
            return False
        rss = resident_bytes(pid)
        if rss is not None and rss > self.pool.memory_bytes:
            log.warning(
                "%s worker %d (pid %s): %d MiB resident, past the %d MiB mark; replacing it",
                self.pool.role,
                self.index,
                pid,
                rss >> 20,
                self.pool.memory_bytes >> 20,
            )
            return True
        return False

    def _reply(self, job: _Job) -> tuple:
        """The worker's answer, passing progress records on to the job's tracking, within the timeout.

        An abandoned stoppable job, or a cancelled tracked one, is asked to stop (its worker's cancel flag)
        and killed past its grace period (at once if its kind never looks at the flag): JobStopped or
        JobCancelled then; JobTimeout past the timeout."""
        assert self.conn is not None
        tracking = job.tracking
        deadline = time.monotonic() + (self.pool.timeout_s if tracking is None else tracking.timeout_s)
        grace_s = self.pool.grace_s if tracking is None else tracking.grace_s
        stop_by: float | None = None
        while True:
            if self.conn.poll(ABANDON_POLL_S):
                message = recv_message(self.conn)
                if message[0] != "progress":
                    return message
                if tracking is not None:
                    tracking.on_progress(message[1])
                continue
            cancelled = tracking is not None and tracking.cancel.is_set()
            abandoned = job.stoppable and job.abandoned.is_set() and not cancelled
            if abandoned and stop_by is None:
                self.pool._count("stopped")
            if (cancelled or abandoned) and stop_by is None and job.work[0] in COOPERATIVE:
                self.cancel_flag.set()
                stop_by = time.monotonic() + grace_s
            elif (cancelled or abandoned) and (stop_by is None or time.monotonic() > stop_by):
                self._kill()
                if cancelled:
                    raise JobCancelled(
                        f"the job did not stop within {grace_s:g} s of its cancel; its worker was replaced"
                    )
                raise JobStopped(f"nobody waits for this {job.work[0]} job any more; its worker was replaced")
            if time.monotonic() > deadline:
                self._timed_out(job)

    def _timed_out(self, job: _Job) -> NoReturn:
        log.warning(
            "%s worker %d (pid %s): %s job timed out; killing it", self.pool.role, self.index, self._pid(), job.work[0]
        )
        self._kill()
        raise JobTimeout(f"the {self.pool.role} job took longer than {self.pool.timeout_s:g} s and was stopped")

    def _run(self, job: _Job) -> Any:
        if not self.alive():
            self._replace()
        if not self.ready:
            try:
                self._await_ready()
            except WorkerCrashed:
                self._kill()
                raise
        assert self.conn is not None
        try:
            self.cancel_flag.clear()
            send_message(self.conn, job.work)
            self.busy = True
            if job.tracking is not None:
                job.tracking.started.set()
            reply = self._reply(job)
        except (EOFError, OSError) as exc:
            self._kill()
            log.warning(
                "%s worker %d (pid %s) died during a %s job (%s, exit code %s)",
                self.pool.role,
                self.index,
                self._pid(),
                job.work[0],
                type(exc).__name__,
                self.process.exitcode if self.process is not None else None,
            )
            raise WorkerCrashed(
                f"the {self.pool.role} worker died during this job; it is being restarted, try again"
            ) from None
        finally:
            self.busy = False
        status = reply[0]
        if status == "ok":
            return reply[1]
        if status == "input":
            raise InputError(reply[1], reply[2])
        if status == "cancelled":
            raise JobCancelled(reply[1])
        raise JobFailed(reply[1])


class _Pickler(pickle.Pickler):
    """Pickles large `bytes` values as out-of-band buffers (protocol 5), so they are sent without a copy."""

    def reducer_override(self, obj: Any) -> Any:
        if type(obj) is bytes and len(obj) >= OUT_OF_BAND_BYTES:
            return _same, (pickle.PickleBuffer(obj),)
        return NotImplemented


def _same(value: Any) -> Any:
    return value  # unpickled with the out-of-band buffer, which is the received bytes object itself


def send_message(conn: Connection, obj: Any) -> None:
    """Send `obj` as one pickle message followed by one message per large byte string in it."""
    buffers: list[pickle.PickleBuffer] = []
    head = io.BytesIO()
    _Pickler(head, protocol=5, buffer_callback=buffers.append).dump(obj)
    conn.send_bytes(len(buffers).to_bytes(4, "little") + head.getvalue())
    for buffer in buffers:
        conn.send_bytes(buffer.raw())


def recv_message(conn: Connection) -> Any:
    """The object `send_message` sent."""
    head = conn.recv_bytes()
    buffers = [conn.recv_bytes() for _ in range(int.from_bytes(head[:4], "little"))]
    return pickle.loads(memoryview(head)[4:], buffers=buffers)


def resident_bytes(pid: int) -> int | None:
    """A process's resident set size from /proc (None where that cannot be read)."""
    try:
        for line in open(f"/proc/{pid}/status", encoding="ascii"):
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError):
        return None
    return None


def worker_main(conn: Connection, role: str, cancel_flag: Any) -> None:
    """Body of a worker process: warm up once, then answer jobs until the pipe closes; a job that takes
    a `report` gets one sending progress records over the pipe and watching `cancel_flag`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the server decides when workers stop
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    from . import jobs

    jobs.warm_up(role)
    work = jobs.JOBS[role]
    conn.send(("ready", os.getpid()))
    while True:
        try:
            kind, payload = recv_message(conn)
        except (EOFError, OSError):
            return
        function = work[kind]
        if kind in jobs.REPORTING:
            payload["report"] = Reporter(lambda record: send_message(conn, ("progress", record)), cancel_flag.is_set)
        elif kind in jobs.COOPERATIVE:
            payload["report"] = Reporter(lambda record: None, cancel_flag.is_set)  # only its cancel is heard
        try:
            reply: tuple = ("ok", function(**payload))
        except JobCancelled as exc:
            reply = ("cancelled", str(exc))
        except InputError as exc:
            reply = ("input", exc.message, exc.field)
        except MemoryError:
            reply = ("error", "out of memory")
        except Exception as exc:  # noqa: BLE001 - reported to the request, the worker keeps serving
            reply = ("error", f"{type(exc).__name__}: {exc}")
        try:
            send_message(conn, reply)
        except (BrokenPipeError, OSError):
            return
