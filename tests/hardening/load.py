"""A bounded loopback load: concurrent thumbnail renders and material writes, retrying documented 503s.

Shared by the load test (which asserts) and `bench_load.py` (which prints). A client here
behaves as the API documents: a 503 carries Retry-After, and the request is repeated after
that many seconds until it succeeds or the deadline passes. Every attempt is recorded.
"""

from __future__ import annotations

import struct
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import httpx

from .live import material_json, ndf_png

THUMBNAIL_SIZES = (48, 64, 80, 96)
MAX_RETRY_WAIT_S = 5.0


@dataclass(frozen=True)
class Request:
    """One logical request of the load (retried on 503)."""

    kind: str  # "thumbnail" or "write"
    method: str
    path: str
    params: dict[str, Any] | None = None
    json: Any = None


@dataclass
class Attempt:
    """One HTTP exchange: status, seconds, Retry-After header, and whether the body was a JSON error."""

    kind: str
    status: int
    latency_s: float
    retry_after: str | None
    json_error: bool


@dataclass
class Result:
    """Every attempt, the final response of each request, and the wall time of the whole load."""

    attempts: list[Attempt] = field(default_factory=list)
    finals: list[tuple[Request, httpx.Response | None]] = field(default_factory=list)
    wall_s: float = 0.0

    def latencies(self, kind: str) -> list[float]:
        return sorted(a.latency_s for a in self.attempts if a.kind == kind and a.status < 300)

    def summary(self) -> dict[str, dict[str, float]]:
        """Per kind: requests, attempts, 503s, throughput (successes / wall s), p50 and p99 latency (ms)."""
        report = {}
        for kind in sorted({a.kind for a in self.attempts}):
            done = self.latencies(kind)
            report[kind] = {
                "requests": sum(1 for request, _ in self.finals if request.kind == kind),
                "attempts": sum(1 for a in self.attempts if a.kind == kind),
                "busy_503": sum(1 for a in self.attempts if a.kind == kind and a.status == 503),
                "throughput_per_s": len(done) / self.wall_s if self.wall_s else 0.0,
                "p50_ms": 1000 * percentile(done, 50),
                "p99_ms": 1000 * percentile(done, 99),
            }
        return report


def percentile(sorted_values: list[float], q: float) -> float:
    """Nearest-rank percentile of already sorted values (nan when empty)."""
    if not sorted_values:
        return float("nan")
    rank = max(1, min(len(sorted_values), round(q / 100 * len(sorted_values) + 0.5)))
    return sorted_values[rank - 1]


def plan(url: str, thumbnails: int, writes: int, thumbnail_materials: int = 16) -> list[Request]:
    """Store `thumbnail_materials` materials, then list `thumbnails` distinct thumbnail requests
    (material × size, so no two share a cache entry) followed by `writes` distinct material posts
    (so with concurrency ≥ `thumbnails` every thumbnail request is in flight at once). Thumbnails
    sample the studio environment 4 times, not 64: the load is on the server's queues and store,
    and llvmpipe's sampling would only lengthen every render alike."""
    image = ndf_png(16)
    ids = []
    with httpx.Client(base_url=url, timeout=60.0) as client:
        for index in range(thumbnail_materials):
            response = client.post(
                "/api/materials",
                json=material_json(name=f"load-thumb-{index}", image=image, kd=(0.1 + 0.05 * index, 0.2, 0.3)),
            )
            response.raise_for_status()
            ids.append(response.json()["id"])
    renders = [
        Request(
            "thumbnail",
            "GET",
            f"/api/materials/{ids[i % len(ids)]}/thumbnail.png",
            params={"size": THUMBNAIL_SIZES[(i // len(ids)) % len(THUMBNAIL_SIZES)], "tier": "pixel", "env_samples": 4},
        )
        for i in range(thumbnails)
    ]
    posts = [
        Request("write", "POST", "/api/materials", json=material_json(name=f"load-write-{i}", image=image))
        for i in range(writes)
    ]
    return renders + posts


def run(url: str, requests: list[Request], concurrency: int, deadline_s: float) -> Result:
    """Send `requests` from `concurrency` threads at once, retrying 503s, within `deadline_s` seconds."""
    result = Result()
    lock = threading.Lock()
    start = time.monotonic()
    limits = httpx.Limits(max_connections=concurrency, max_keepalive_connections=concurrency)

    with httpx.Client(base_url=url, timeout=deadline_s, limits=limits) as client:

        def one(request: Request) -> None:
            response: httpx.Response | None = None
            while time.monotonic() - start < deadline_s:
                began = time.monotonic()
                response = client.request(request.method, request.path, params=request.params, json=request.json)
                attempt = Attempt(
                    request.kind,
                    response.status_code,
                    time.monotonic() - began,
                    response.headers.get("retry-after"),
                    _is_json_error(response),
                )
                with lock:
                    result.attempts.append(attempt)
                if response.status_code != 503 or attempt.retry_after is None:
                    break
                time.sleep(min(float(attempt.retry_after), MAX_RETRY_WAIT_S))
            with lock:
                result.finals.append((request, response))

        with ThreadPoolExecutor(max_workers=concurrency) as pool:
            list(pool.map(one, requests))
    result.wall_s = time.monotonic() - start
    return result


def png_size(data: bytes) -> tuple[int, int]:
    """(width, height) from a PNG's IHDR."""
    return struct.unpack(">II", data[16:24])


def _is_json_error(response: httpx.Response) -> bool:
    try:
        body = response.json()
    except ValueError:
        return False
    return isinstance(body, dict) and isinstance(body.get("error"), str)
