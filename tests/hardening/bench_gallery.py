"""Gallery benchmark (a script, not a test): page latency of `GET /api/materials` over 10 000 stored materials.

    .venv/bin/python -m tests.hardening.bench_gallery [--materials 10000] [--requests 300]

Fills a temporary store with real materials (distinct names, so distinct content ids; every
fourth a remix of an earlier one) through `Store.put_material`, starts `ndfshade serve` on it
and times, from a keep-alive loopback client: the first page (limit 24), pages at random
cursors deep in the gallery (limit 24 and 100), and a walk through the whole gallery with
limit 100. Prints median and p95 per kind, in milliseconds.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):  # run as a file: make `tests.hardening` importable from the repo root
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # and `live_server`, as pytest makes it

from live_server import start_server  # noqa: E402

from ndfshade_core.material import parse_material  # noqa: E402
from ndfshade_server.pages.gallery import encode_cursor  # noqa: E402
from ndfshade_server.store import Store  # noqa: E402
from tests.hardening.live import material_json, ndf_png  # noqa: E402


def fill(data_dir: Path, count: int, rng: random.Random) -> list[str]:
    """Store `count` materials, oldest first; every fourth names a random earlier one as its parent."""
    store = Store(data_dir)
    image = ndf_png(16)
    ids: list[str] = []
    for index in range(count):
        material = parse_material(material_json(name=f"bench {index}", image=image))
        parent = ids[rng.randrange(len(ids))] if ids and index % 4 == 0 else None
        store.put_material(material.content_id(), material.to_json(), parent)
        ids.append(material.content_id())
    return ids


def timed(client, path: str, params: dict) -> float:
    start = time.perf_counter()
    answer = client.get(path, params=params)
    elapsed = (time.perf_counter() - start) * 1000
    assert answer.status_code == 200, answer.text
    return elapsed


def summary(label: str, samples: list[float]) -> str:
    ordered = sorted(samples)
    p95 = ordered[min(len(ordered) - 1, int(0.95 * len(ordered)))]
    return f"{label:<34} {len(samples):>6} {statistics.median(samples):>9.2f} {p95:>9.2f} {ordered[-1]:>9.2f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--materials", type=int, default=10_000)
    parser.add_argument("--requests", type=int, default=300, help="timed requests per kind")
    args = parser.parse_args(argv)
    rng = random.Random(14)
    with tempfile.TemporaryDirectory(prefix="ndfshade-gallery-bench-") as scratch:
        data_dir = Path(scratch) / "data"
        start = time.perf_counter()
        fill(data_dir, args.materials, rng)
        print(f"stored {args.materials} materials in {time.perf_counter() - start:.1f} s")
        store = Store(data_dir)
        keys = [(m["created"], m["id"]) for m in store.materials_page(None, args.materials)]
        server = start_server(data_dir, workers=1)
        server.wait_workers_ready()  # warming GL workers would compete with the timed requests
        try:
            with server.new_client() as client:
                for _ in range(20):  # warm the connection and SQLite's page cache
                    timed(client, "/api/materials", {"limit": 24})
                rows = {
                    "first page, limit 24": [
                        timed(client, "/api/materials", {"limit": 24}) for _ in range(args.requests)
                    ],
                    "random cursor, limit 24": [
                        timed(client, "/api/materials", {"limit": 24, "cursor": encode_cursor(rng.choice(keys))})
                        for _ in range(args.requests)
                    ],
                    "random cursor, limit 100": [
                        timed(client, "/api/materials", {"limit": 100, "cursor": encode_cursor(rng.choice(keys))})
                        for _ in range(args.requests)
                    ],
                }
                walk, cursor = [], None
                while True:
                    started = time.perf_counter()
                    page = client.get("/api/materials", params={"limit": 100, **({"cursor": cursor} if cursor else {})})
                    walk.append((time.perf_counter() - started) * 1000)
                    cursor = page.json()["next_cursor"]
                    if cursor is None:
                        break
                rows["whole gallery, limit 100 per page"] = walk
        finally:
            server.stop()
    print(f"GET /api/materials over {args.materials} materials (loopback, keep-alive; ms)")
    print(f"{'kind':<34} {'n':>6} {'median':>9} {'p95':>9} {'max':>9}")
    for label, samples in rows.items():
        print(summary(label, samples))
    return 0


if __name__ == "__main__":
    sys.exit(main())
