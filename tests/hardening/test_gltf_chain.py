"""A glTF parent chain 2000 nodes deep (a 103 KB GLB) is ingested, not left to hold the ingest worker
(issue 23, item 5: before its tree was flattened, its cost grew with the cube of the depth and it ran
into the 60 s ingest timeout while material writes queued behind it)."""

from __future__ import annotations

import numpy as np
from live_server import LiveServer

from ndfshade_core.mesh.packing import packed_header

from . import hostile
from .live import material_json


def test_a_2000_node_chain_is_ingested_with_its_transforms(live_server: LiveServer) -> None:
    chain = hostile.glb_node_chain(2000, translation=0.001)
    assert len(chain) < 110 * 1024
    with live_server.new_client(timeout=120) as client:
        uploaded = client.post("/api/meshes", files={"file": ("chain.glb", chain)})
        assert uploaded.status_code == 201, uploaded.text
        assert uploaded.json()["face_count"] == 1
        packed = client.get(f"/api/meshes/{uploaded.json()['id']}")
        written = client.post("/api/materials", json=material_json(name="after the chain"))
    assert packed.status_code == 200, packed.text
    header, length = packed_header(packed.content)
    start = 4 + length + header["attributes"]["position"]["offset"]
    positions = np.frombuffer(packed.content, "<f4", count=9, offset=start).reshape(3, 3)
    assert np.isclose(positions[:, 0].max(), 3.0, atol=1e-4), positions  # 2000 × 0.001 + the triangle's 1
    assert written.status_code == 201, written.text
