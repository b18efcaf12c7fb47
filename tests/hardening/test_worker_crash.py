"""SIGKILL a render worker mid-render: that request gets a clear 503, the next one succeeds, the server lives.

The render pool has one worker, so the request after the crash can only succeed on a
replacement process. The worker is stopped (SIGSTOP) before the render is sent, so it is
still mid-job when the pool reports it busy and the kill lands: events, not a clock, decide
the order. Recovery time is measured from the kill to the first successful render after it.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path
from typing import Any

import httpx
from live_server import start_server

from .live import material_json

BUSY_TIMEOUT_S = 30.0
RENDER = {"scene": {"mesh": {"builtin": "sphere"}, "width": 256, "height": 256}, "tier": "reference"}


def test_killed_render_worker_fails_only_its_request(tmp_path: Path) -> None:
    server = start_server(tmp_path / "data", workers=1)
    try:
        server.wait_workers_ready()
        [victim] = server.render_worker_pids()
        with server.new_client(timeout=120) as client:
            stored = client.post("/api/materials", json=material_json(name="crash"))
            assert stored.status_code == 201, stored.text
            material_id = stored.json()["id"]
            answer: dict[str, Any] = {}

            def render() -> None:
                with server.new_client(timeout=120) as own:
                    answer["response"] = own.post("/api/render", json={**RENDER, "material": material_json()})

            os.kill(victim, signal.SIGSTOP)  # it cannot finish the render before the kill
            worker = threading.Thread(target=render)
            worker.start()
            deadline = time.monotonic() + BUSY_TIMEOUT_S
            while client.get("/healthz").json()["workers"]["busy"] == 0:
                assert time.monotonic() < deadline, "the render never started"
                time.sleep(0.05)
            os.kill(victim, signal.SIGKILL)
            killed_at = time.monotonic()
            worker.join(timeout=120)

            failed: httpx.Response = answer["response"]
            assert failed.status_code == 503, failed.text
            assert failed.headers["content-type"].startswith("application/json")
            assert "worker" in failed.json()["error"]
            assert int(failed.headers["retry-after"]) >= 1

            following = client.get(f"/api/materials/{material_id}/thumbnail.png", params={"size": 64})
            recovery_s = time.monotonic() - killed_at
            assert following.status_code == 200, following.text
            assert following.content.startswith(b"\x89PNG")
            health = client.get("/healthz").json()["workers"]
        replacements = server.render_worker_pids()
        assert victim not in replacements and len(replacements) == 1
        assert health["restarts"] == 1 and health["alive"] == 1
        print(
            f"\nworker crash: recovered in {recovery_s:.2f} s (kill → next render answered 200; "
            f"pool respawn {health['last_restart_s']} s)"
        )
    finally:
        server.stop()
