"""A server restarted on the same data directory (and database) serves everything it stored before, on each
store backend."""

from __future__ import annotations

import pytest
from live_server import start_server

from .conftest import material_json
from .test_meshes import mesh_file, upload


def test_restart_serves_everything_stored_before(store_env, tmp_path: pytest.TempPathFactory) -> None:
    environment = store_env(tmp_path / "data")
    live = start_server(tmp_path / "data", environment, workers="1")
    try:
        documents = [material_json(preset, name=f"kept {preset}") for preset in ("velvet", "star", "silk")]
        ids = [live.client.post("/api/materials", json=document).json()["id"] for document in documents]
        ndf_pngs = [live.client.get(f"/api/materials/{i}/ndf.png").content for i in ids]
        thumbnail = live.client.get(f"/api/materials/{ids[0]}/thumbnail.png?size=32").content
        mesh_id = upload(live, "ball.off", mesh_file("off")).json()["id"]
        packed = live.client.get(f"/api/meshes/{mesh_id}?attributes=normal").content
        assert (tmp_path / "data" / "store.sqlite3").exists() == (not environment)  # the backend asked for
        live.restart()
        assert live.client.get(f"/api/meshes/{mesh_id}?attributes=normal").content == packed
        assert live.client.get(f"/api/meshes/{mesh_id}").status_code == 200  # not cached: parsed from the store
        for material_id, document, png in zip(ids, documents, ndf_pngs):
            assert live.client.get(f"/api/materials/{material_id}").json() == document
            assert live.client.get(f"/api/materials/{material_id}/ndf.png").content == png
            assert live.client.get(f"/m/{material_id}").status_code == 200
        assert live.client.get(f"/api/materials/{ids[0]}/thumbnail.png?size=32").content == thumbnail
        assert live.client.post("/api/materials", json=documents[1]).status_code == 200  # still known
    finally:
        live.stop()
