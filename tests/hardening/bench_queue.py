"""Scale-out benchmark and fault run (a script, not a test) for the PostgreSQL deployment: app servers and
`ndfshade worker` processes on one private PostgreSQL (tests/private_postgres.py).

    .venv/bin/python -m tests.hardening.bench_queue [--requests 800] [--renders 24]

1. cached thumbnail throughput through 1 app server, then through 2 (clients spread over them),
   alternated 3 times, medians;
2. uncached thumbnail renders with 2 render workers, then with 1 (both warmed up first);
3. the fault run: 64 concurrent thumbnail requests (512 px in the auto tier, as og:image; 16 new
   materials, 4 requests each) and 200 material writes against 2 app servers, 2 render workers and
   1 ingest worker; midway, one app server and the render worker running a job are killed with
   SIGKILL. Clients retry a refused connection on the other server and a 503 after its Retry-After.
   Then every acknowledged write must read back byte for byte, and the queue must be drained (no
   job waiting or running).

Prints each figure and the ratios of one run.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import psycopg

if __package__ in (None, ""):  # run as a file: make `tests.hardening` importable from the repo root
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # and `live_server`, as pytest makes it

from live_server import LiveServer  # noqa: E402

from ndfshade_core.material import canonical_json, parse_material  # noqa: E402
from tests.hardening.live import material_json, ndf_png  # noqa: E402
from tests.private_postgres import PostgresInstance, find_bindir  # noqa: E402
from tests.queue_workers import start_workers  # noqa: E402

CLIENTS = 8
REPEATS = 3
QUEUE_ENV = {"NDFSHADE_WORKER_HEARTBEAT_S": "0.5", "NDFSHADE_WORKER_STALLED_S": "3"}


def servers(url: str, directory: Path, count: int) -> list[LiveServer]:
    """`count` app servers on the database at `url`, each with a data directory (its disk cache) of its own."""
    started = []
    for index in range(count):
        data = directory / f"app{index}-{time.monotonic_ns()}"
        data.mkdir()
        started.append(
            LiveServer(
                data, {"NDFSHADE_DATABASE_URL": url, "NDFSHADE_WORKERS": "1", **QUEUE_ENV}, queue_workers=()
            ).start()
        )
    return started


def throughput(urls: list[str], paths: list[str], clients: int = CLIENTS) -> float:
    """Answers per second for GETs of `paths`, `clients` keep-alive clients spread over `urls`."""
    chunks = [paths[n::clients] for n in range(clients)]

    def run(index: int) -> None:
        with httpx.Client(base_url=urls[index % len(urls)], timeout=120.0) as client:
            for path in chunks[index]:
                answer = client.get(path)
                assert answer.status_code == 200, (path, answer.text)

    began = time.perf_counter()
    with ThreadPoolExecutor(clients) as pool:
        list(pool.map(run, range(clients)))
    return len(paths) / (time.perf_counter() - began)


def post_material(client: httpx.Client, document: dict) -> str:
    answer = client.post("/api/materials", json=document)
    assert answer.status_code in (200, 201), answer.text
    return answer.json()["id"]


def scale_out(url: str, directory: Path, requests: int, renders: int, env: dict[str, str]) -> None:
    workers = start_workers(("render", "ingest"), env, directory)
    apps = servers(url, directory, 2)
    try:
        with apps[0].new_client() as client:
            material_id = post_material(client, material_json(name="bench", image=ndf_png(32)))
            path = f"/api/materials/{material_id}/thumbnail.png?size=128"
            for app in apps:  # each node's disk cache holds it (the second from the shared table)
                httpx.get(app.url + path, timeout=120).raise_for_status()
        ones, twos = [], []
        for _ in range(REPEATS):  # alternated, so load from outside the bench weighs on both alike
            ones.append(throughput([apps[0].url], [path] * requests))
            twos.append(throughput([app.url for app in apps], [path] * requests))
        one, two = statistics.median(ones), statistics.median(twos)
        print(
            f"cached thumbnail (median of {REPEATS}): 1 app server {one:.0f}/s, 2 app servers {two:.0f}/s, "
            f"ratio {two / one:.2f}"
        )

        def uncached(run: int) -> list[str]:  # distinct sizes each run: none is cached
            return [
                f"/api/materials/{material_id}/thumbnail.png?size={96 + run * renders + n}&tier=pixel"
                for n in range(renders)
            ]

        workers += start_workers(("render",), env, directory)
        throughput([apps[0].url], uncached(0), clients=8)  # both workers compile their shader variants
        double = throughput([apps[0].url], uncached(1), clients=8)
        workers.pop().stop()
        single = throughput([apps[0].url], uncached(2), clients=8)
        print(
            f"uncached renders ({renders} thumbnails of 96-{95 + 3 * renders} px, pixel tier, 8 clients): "
            f"1 render worker {single:.2f}/s, 2 render workers {double:.2f}/s, ratio {double / single:.2f}"
        )
    finally:
        for app in apps:
            app.stop()
        for worker in workers:
            worker.stop()


class FaultClient:
    """Requests that survive a dead app server (retried on the next one) and 503s (retried after Retry-After)."""

    def __init__(self, urls: list[str]) -> None:
        self.urls = urls
        self.lock = threading.Lock()
        self.refused = 0
        self.busy = 0
        self.other = 0

    def send(self, start: int, method: str, path: str, **kwargs) -> httpx.Response:
        for attempt in range(20):
            url = self.urls[(start + attempt) % len(self.urls)]
            try:
                answer = httpx.request(method, url + path, timeout=180.0, **kwargs)
            except httpx.TransportError:
                with self.lock:
                    self.refused += 1
                continue
            if answer.status_code == 503 and "retry-after" in answer.headers:
                with self.lock:
                    self.busy += 1
                time.sleep(float(answer.headers["retry-after"]))
                continue
            if answer.status_code >= 400:
                with self.lock:
                    self.other += 1
            return answer
        raise AssertionError(f"{method} {path}: no answer after 20 tries")


def fault_run(url: str, directory: Path, env: dict[str, str]) -> None:
    workers = start_workers(("render", "render", "ingest"), env, directory)
    apps = servers(url, directory, 2)
    client = FaultClient([app.url for app in apps])
    image = ndf_png(16)
    try:
        with apps[1].new_client() as setup:
            fresh = [
                post_material(setup, material_json(name=f"fault-{n}", image=image, kd=(0.1 * (n % 8), 0.2, 0.3)))
                for n in range(16)
            ]
        acknowledged: dict[str, bytes] = {}
        lock = threading.Lock()
        thumbnails: list[int] = []
        answered: list[float] = []

        def thumbnail(n: int) -> None:
            answer = client.send(n, "GET", f"/api/materials/{fresh[n % 16]}/thumbnail.png?size=512")
            thumbnails.append(answer.status_code)
            answered.append(time.time())

        def write(n: int) -> None:
            document = material_json(name=f"write-{n}", image=image)
            answer = client.send(n, "POST", "/api/materials", json=document)
            assert answer.status_code in (200, 201), answer.text
            with lock:
                acknowledged[answer.json()["id"]] = canonical_json(parse_material(document).to_json())
            answered.append(time.time())

        began = time.time()
        with ThreadPoolExecutor(64 + 8) as pool:
            futures = [pool.submit(thumbnail, n) for n in range(64)] + [pool.submit(write, n) for n in range(200)]
            with psycopg.connect(url, autocommit=True) as watch:
                busy = None
                while len(acknowledged) < 50 or busy is None:  # midway, with a render job running
                    time.sleep(0.01)
                    busy = watch.execute(
                        "SELECT worker FROM ndfshade_jobs WHERE role = 'render' AND worker IS NOT "
                        "NULL AND result IS NULL LIMIT 1"
                    ).fetchone()
            killed_at = time.time()
            apps[0].kill()
            victim = next(w for w in workers if w.process.pid == int(busy[0].rsplit(":", 1)[1]))
            os.kill(victim.process.pid, signal.SIGKILL)
            for future in futures:
                future.result()
        finished = time.time()
        survivor = apps[1].new_client()
        lost = [i for i, expected in acknowledged.items() if survivor.get(f"/api/materials/{i}").content != expected]
        with psycopg.connect(url, autocommit=True) as connection:
            waiting = connection.execute(
                "SELECT count(*) FROM procrastinate_jobs WHERE status IN ('todo', 'doing')"
            ).fetchone()[0]
            retried = connection.execute(
                "SELECT count(*), extract(epoch FROM max(e.at))::float8 FROM procrastinate_jobs j "
                "JOIN procrastinate_events e ON e.job_id = j.id AND e.type = 'succeeded' WHERE j.attempts > 1"
            ).fetchone()
            failed = connection.execute("SELECT count(*) FROM procrastinate_jobs WHERE status = 'failed'").fetchone()[0]
        gaps = [later - earlier for earlier, later in zip(sorted(answered), sorted(answered)[1:]) if later > killed_at]
        print(
            f"fault run: {64 + 200} requests (64 thumbnails, 16 of them new materials ×4, and 200 writes); "
            f"{thumbnails.count(200)} thumbnails answered 200, {len(acknowledged)} writes acknowledged, {len(lost)} "
            f"lost; retried by the client: {client.refused} refused connections, {client.busy} 503 + Retry-After; "
            f"{client.other} other errors; jobs of the killed worker retried and answered: {retried[0]} "
            f"({(retried[1] or killed_at) - killed_at:.1f} s after the kills), failed: {failed}; jobs waiting or "
            f"running afterwards: {waiting}; {finished - began:.1f} s in all, the last answer "
            f"{finished - killed_at:.1f} s after the kills, longest pause between answers after them "
            f"{max(gaps, default=0):.1f} s; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
        )
        assert not lost and waiting == 0 and thumbnails.count(200) == 64
    finally:
        for app in apps:
            app.stop()
        for worker in workers:
            worker.stop()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=800, help="cached thumbnail GETs per measurement")
    parser.add_argument("--renders", type=int, default=24, help="uncached thumbnails per measurement")
    args = parser.parse_args()
    bindir = find_bindir()
    if bindir is None:
        print("bench_queue: PostgreSQL is not installed (.ci/install-system-packages installs it)", file=sys.stderr)
        return 1
    print(f"load average before the run: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    postgres = PostgresInstance(bindir)
    try:
        with tempfile.TemporaryDirectory(prefix="ndfshade-bench-queue-") as folder:
            directory = Path(folder)
            url = postgres.database("scale")
            env = {**os.environ, "PYOPENGL_PLATFORM": "egl", "NDFSHADE_DATABASE_URL": url, **QUEUE_ENV}
            scale_out(url, directory, args.requests, args.renders, env)
            url = postgres.database("fault")
            fault_run(url, directory, {**env, "NDFSHADE_DATABASE_URL": url})
    finally:
        postgres.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
