"""Store benchmark (a script, not a test): material write and read throughput on SQLite and on PostgreSQL.

    .venv/bin/python -m tests.hardening.bench_store [--writes 400] [--threads 1,4]

Writes distinct real materials (16² NDF PNGs) through `Store.put_material` from 1 and from 4
threads, then reads each back with `Store.material_json`, on a SQLite store in a temporary
directory and on a private PostgreSQL (tests/private_postgres.py, default durability settings:
fsync and synchronous_commit on), and prints writes/s and reads/s per backend and the ratio.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

if __package__ in (None, ""):  # run as a file: make `tests.hardening` importable from the repo root
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from ndfshade_core.material import parse_material  # noqa: E402
from ndfshade_server.store import Store  # noqa: E402
from tests.hardening.live import material_json, ndf_png  # noqa: E402
from tests.private_postgres import PostgresInstance, find_bindir  # noqa: E402


def run(store: Store, prefix: str, writes: int, threads: int) -> tuple[float, float]:
    """(writes/s, reads/s) for `writes` distinct materials over `threads` threads."""
    image = ndf_png(16)
    documents = [material_json(name=f"{prefix}-{n}", image=image) for n in range(writes)]
    ids = [parse_material(document).content_id() for document in documents]
    with ThreadPoolExecutor(threads) as pool:
        start = time.perf_counter()
        assert all(pool.map(store.put_material, ids, documents))
        wrote = time.perf_counter() - start
        start = time.perf_counter()
        assert all(pool.map(store.material_json, ids))
        read = time.perf_counter() - start
    return writes / wrote, writes / read


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--writes", type=int, default=400)
    parser.add_argument("--threads", default="1,4")
    args = parser.parse_args()
    bindir = find_bindir()
    if bindir is None:
        print("PostgreSQL is not installed (.ci/install-system-packages installs it)", file=sys.stderr)
        return 3
    postgres = PostgresInstance(bindir)
    try:
        with tempfile.TemporaryDirectory() as directory:
            stores = {"sqlite": Store(directory, ""), "postgresql": Store(directory, postgres.database("bench"))}
            for threads in (int(t) for t in args.threads.split(",")):
                results = {
                    name: run(store, f"{name}-{threads}", args.writes, threads) for name, store in stores.items()
                }
                for name, (writes, reads) in results.items():
                    print(f"{name:10s} {threads} thread(s): {writes:7.0f} writes/s {reads:7.0f} reads/s")
                print(
                    f"postgresql/sqlite {threads} thread(s): "
                    f"writes x{results['postgresql'][0] / results['sqlite'][0]:.2f}"
                    f", reads x{results['postgresql'][1] / results['sqlite'][1]:.2f}"
                )
            for store in stores.values():
                store.close()
    finally:
        postgres.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
