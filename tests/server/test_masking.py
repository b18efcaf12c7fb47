"""Against a live server: POST /api/masking, the G1 table that `"shadowing": "ndf"` renders with."""

from __future__ import annotations

import numpy as np
from live_server import LiveServer

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material, parse_material
from ndfshade_core.ndf.presets import ggx

from .conftest import material_json


def test_masking_table_is_the_cores_and_bad_input_names_the_field(server: LiveServer) -> None:
    material = material_json("beckmann", size=64)
    answer = server.client.post("/api/masking", json={"material": material})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["angles_deg"] == list(range(91))
    np.testing.assert_allclose(body["g1"], parse_material(material).masking_table(), rtol=0, atol=1e-15)
    assert "g1_by_azimuth" not in body  # an isotropic NDF: by θ alone
    assert abs(body["g1"][0] - 1) < 1e-3 and body["g1"][90] < 1e-12 and np.all(np.diff(body["g1"]) <= 1e-12)
    for obj, field in (
        ({"material": {**material, "shadowing": "smith"}}, "material.shadowing"),
        ({"material": material, "tier": "pixel"}, "tier"),
        ({}, "material"),
    ):
        refused = server.client.post("/api/masking", json=obj)
        assert refused.status_code == 400 and refused.json()["field"] == field, refused.text
    assert server.client.get("/healthz").status_code == 200


def test_an_anisotropic_ndf_gets_its_table_by_azimuth(server: LiveServer) -> None:
    material = Material(ndf_image=encode_png16(ggx(32, 0.5, 0.12))).to_json()
    body = server.client.post("/api/masking", json={"material": material}).json()
    table = np.array(parse_material(material).masking_table())
    assert table.shape == (91, 36) and body["azimuths_deg"] == [10.0 * j for j in range(36)]
    np.testing.assert_allclose(body["g1_by_azimuth"], table, rtol=0, atol=1e-15)
    np.testing.assert_allclose(body["g1"], table.mean(axis=1), rtol=1e-12)
    assert np.ptp(table[80]) > 0.05, "G1 at 80° must change with the azimuth"
