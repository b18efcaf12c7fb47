"""Loopback load: 64 concurrent thumbnail renders and 200 material writes, bounded in time.

Allowed failures are only the documented ones: 503 with Retry-After and a JSON error
(the client retries after the advertised delay). In the end every request succeeded, every
write reads back byte-identical, and every thumbnail is a PNG of the size asked for.
"""

from __future__ import annotations

from pathlib import Path

import httpx
from live_server import start_server

from ndfshade_core.material import canonical_json, parse_material

from . import load
from .live import store_counts

THUMBNAILS = 64
WRITES = 200
CONCURRENCY = 64
DEADLINE_S = 90.0


def test_concurrent_thumbnails_and_writes(tmp_path: Path) -> None:
    server = start_server(tmp_path / "data", workers=2)
    try:
        server.wait_workers_ready()
        requests = load.plan(server.url, THUMBNAILS, WRITES)
        result = load.run(server.url, requests, CONCURRENCY, DEADLINE_S)

        unexpected = [a for a in result.attempts if a.status >= 300 and a.status != 503]
        assert not unexpected, unexpected[:5]
        busy = [a for a in result.attempts if a.status == 503]
        assert all(a.retry_after is not None and int(a.retry_after) >= 1 and a.json_error for a in busy), busy[:5]
        assert len(result.finals) == THUMBNAILS + WRITES
        unfinished = [
            (r.path, None if f is None else f.status_code)
            for r, f in result.finals
            if f is None or f.status_code >= 300
        ]
        assert not unfinished, f"{len(unfinished)} requests did not succeed within {DEADLINE_S} s: {unfinished[:5]}"

        with httpx.Client(base_url=server.url, timeout=30) as client:
            for request, final in result.finals:
                assert final is not None
                if request.kind == "write":
                    stored = client.get(f"/api/materials/{final.json()['id']}")
                    assert stored.content == canonical_json(parse_material(request.json).to_json())
                else:
                    size = request.params["size"]
                    assert final.content.startswith(b"\x89PNG") and load.png_size(final.content) == (size, size)
        assert store_counts(server.data_dir)["materials"] == WRITES + 16
        assert httpx.get(server.url + "/healthz").status_code == 200
        summary = result.summary()
        print(f"\nload: {result.wall_s:.1f} s wall, {summary}")
    finally:
        server.stop()


def test_full_render_queue_answers_503_with_retry_after(tmp_path: Path) -> None:
    """Backpressure: one worker and a 2-job queue under 64 concurrent thumbnails → documented 503s, then success."""
    server = start_server(tmp_path / "data", workers=1, queue=2)
    try:
        server.wait_workers_ready()
        result = load.run(server.url, load.plan(server.url, THUMBNAILS, 0), CONCURRENCY, DEADLINE_S)
        busy = [a for a in result.attempts if a.status == 503]
        assert busy, "a 2-job queue never filled under 64 concurrent renders"
        assert all(a.retry_after is not None and int(a.retry_after) >= 1 and a.json_error for a in busy), busy[:5]
        assert not [a for a in result.attempts if a.status >= 300 and a.status != 503]
        assert all(final is not None and final.status_code == 200 for _, final in result.finals)
        print(
            f"\nbackpressure: {len(busy)} × 503 over {len(result.attempts)} attempts, all 64 answered in "
            f"{result.wall_s:.1f} s"
        )
    finally:
        server.stop()
