"""kill -9 the server during a stream of material writes: every acknowledged write survives, byte for byte.

Each cycle starts the server on the same data dir, lets WRITERS threads post distinct
materials, SIGKILLs the server mid-stream, and restarts it. Every write that was answered
2xx (in any cycle) must then read back as exactly the canonical JSON of what was sent,
and SQLite must report an intact database. Orphaned render workers must exit on their own. Runs on
each store backend (on PostgreSQL the killed server's open transactions are rolled back by the database).
"""

from __future__ import annotations

import os
import sqlite3
import threading
import time
from pathlib import Path

import httpx
from live_server import LiveServer, start_server
from queue_workers import start_workers

from ndfshade_core.material import canonical_json, parse_material

from .live import material_json, ndf_png

CYCLES = 3
WRITERS = 4
# per cycle: kill once this many writes are acknowledged. WRITERS writes are in flight at every kill whatever
# the count, so a few dozen per cycle catch a lost or torn write as well as hundreds; the counts grow so
# each kill finds a bigger store than the last.
KILL_AFTER_WRITES = (25, 50, 100)
STREAM_TIMEOUT_S = 30.0
ORPHAN_EXIT_S = 20.0


def write_stream(
    server: LiveServer,
    prefix: str,
    stop: threading.Event,
    acknowledged: dict[str, bytes],
    lock: threading.Lock,
    interrupted: list[str],
) -> None:
    """Post distinct materials until the server dies or `stop` is set; record each 2xx answer
    (and, in `interrupted`, the write that was in flight when the server died)."""
    image = ndf_png(16)
    index = 0
    with httpx.Client(base_url=server.url, timeout=30.0) as client:
        while not stop.is_set():
            document = material_json(name=f"{prefix}-{index}", image=image)
            index += 1
            try:
                response = client.post("/api/materials", json=document)
            except httpx.TransportError:
                interrupted.append(document["name"])  # in flight when the server died: not acknowledged
                return
            assert response.status_code in (200, 201), response.text
            expected = canonical_json(parse_material(document).to_json())
            with lock:
                acknowledged[response.json()["id"]] = expected


def alive(pid: int) -> bool:
    """True while `pid` runs (an exited process awaiting its reaper counts as gone)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def kill_cycle(
    server: LiveServer, cycle: int, acknowledged: dict[str, bytes], lock: threading.Lock, interrupted: list[str]
) -> int:
    """Stream writes into `server`, SIGKILL it once KILL_AFTER_WRITES[cycle] are acknowledged (writes
    are still in flight then); returns how many writes this cycle acknowledged."""
    server.wait_workers_ready(("ingest",))  # material writes need only the ingest pool
    workers = server.worker_pids()
    before = len(acknowledged)
    stop = threading.Event()
    threads = [
        threading.Thread(target=write_stream, args=(server, f"c{cycle}w{n}", stop, acknowledged, lock, interrupted))
        for n in range(WRITERS)
    ]
    for thread in threads:
        thread.start()
    deadline = time.monotonic() + STREAM_TIMEOUT_S
    while len(acknowledged) - before < KILL_AFTER_WRITES[cycle] and time.monotonic() < deadline:
        time.sleep(0.01)
    server.kill()
    stop.set()
    for thread in threads:
        thread.join(timeout=60)
    deadline = time.monotonic() + ORPHAN_EXIT_S
    while any(alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(alive(pid) for pid in workers), f"render workers {workers} outlived the killed server"
    return len(acknowledged) - before


def test_acknowledged_writes_survive_kill_9(store_env, tmp_path: Path) -> None:
    data_dir = tmp_path / "data"
    environment = store_env(data_dir)
    acknowledged: dict[str, bytes] = {}
    lock = threading.Lock()
    per_cycle: list[int] = []
    servers: list[LiveServer] = []
    interrupted: list[str] = []
    # PostgreSQL: ingest jobs go to a queue worker, which outlives the killed servers
    queue_workers = start_workers(("ingest",), {**os.environ, **environment}, tmp_path) if environment else []
    try:
        for cycle in range(CYCLES):
            servers.append(start_server(data_dir, environment, queue_workers=(), workers=1))
            per_cycle.append(kill_cycle(servers[-1], cycle, acknowledged, lock, interrupted))
        assert all(count >= wanted for count, wanted in zip(per_cycle, KILL_AFTER_WRITES)), per_cycle
        assert interrupted, "no write was in flight at any kill"
        if not environment:  # SQLite: the file itself must be intact
            db = sqlite3.connect(data_dir / "store.sqlite3")
            try:
                assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
            finally:
                db.close()
        servers.append(start_server(data_dir, environment, queue_workers=(), workers=1))
        with servers[-1].new_client() as client:
            for material_id, expected in acknowledged.items():
                response = client.get(f"/api/materials/{material_id}")
                assert response.status_code == 200, (material_id, response.text)
                assert response.content == expected, material_id
    finally:
        for server in servers:
            server.stop()
        for worker in queue_workers:
            worker.stop()
    print(
        f"\nkill -9: {CYCLES} cycles, {len(acknowledged)} acknowledged writes checked (per cycle {per_cycle}), "
        f"{len(interrupted)} writes in flight at the kills"
    )
