"""Load benchmark (a script, not a test): thumbnails and material writes against a loopback server.

    .venv/bin/python -m tests.hardening.bench_load [--url URL] [--thumbnails 64] [--writes 200]

Without --url it starts `ndfshade serve` on a temporary data dir (NDFSHADE_* limits from the
environment apply). Prints per kind: requests, attempts, 503s, throughput and p50/p99 latency
of successful attempts. Retries 503s after their Retry-After like the load test does.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

if __package__ in (None, ""):  # run as a file: make `tests.hardening` importable from the repo root
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # and `live_server`, as pytest makes it

from live_server import start_server  # noqa: E402

from tests.hardening import load  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--url", help="a running server (default: start one on a temporary data dir)")
    parser.add_argument("--thumbnails", type=int, default=64)
    parser.add_argument("--writes", type=int, default=200)
    parser.add_argument("--concurrency", type=int, default=64)
    parser.add_argument("--workers", type=int, default=2, help="render workers of the started server")
    parser.add_argument("--deadline", type=float, default=120.0, help="seconds before giving up on retries")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="ndfshade-bench-") as scratch:
        server = None
        url = args.url
        if url is None:
            server = start_server(Path(scratch) / "data", workers=args.workers)
            server.wait_workers_ready()
            url = server.url
        try:
            result = load.run(url, load.plan(url, args.thumbnails, args.writes), args.concurrency, args.deadline)
        finally:
            if server is not None:
                server.stop()
    failed = sum(1 for _, final in result.finals if final is None or final.status_code >= 300)
    print(
        f"ndfshade load: {args.thumbnails} thumbnails + {args.writes} writes, concurrency {args.concurrency}, "
        f"{result.wall_s:.2f} s wall, {failed} failed, "
        f"{sum(1 for _, f in result.finals if f is not None and f.status_code < 300) / result.wall_s:.1f} "
        "successful requests/s overall (per-kind req/s below are over the same wall time)"
    )
    print(f"{'kind':<10} {'requests':>8} {'attempts':>8} {'503s':>6} {'req/s':>8} {'p50 ms':>8} {'p99 ms':>8}")
    for kind, row in result.summary().items():
        print(
            f"{kind:<10} {row['requests']:>8} {row['attempts']:>8} {row['busy_503']:>6} "
            f"{row['throughput_per_s']:>8.1f} {row['p50_ms']:>8.1f} {row['p99_ms']:>8.1f}"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
