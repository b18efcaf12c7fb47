"""POST /api/infer: paint by example over HTTP, and its error answers."""

from __future__ import annotations

import base64
import io

import numpy as np
import pytest
from live_server import LiveServer

from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material, parse_material
from ndfshade_core.ndf import presets
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import parse_scene

SCENE = {"mesh": {"builtin": "sphere", "subdivisions": 4}, "width": 48, "height": 48}


def _npy_uri(array: np.ndarray) -> str:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return "data:application/x-npy;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


@pytest.fixture(scope="module")
def target() -> tuple[dict, str]:
    material = Material(ndf_image=encode_png16(presets.ggx(32, 0.2, 0.4)), kd=(0.1, 0.1, 0.1))
    image = render(parse_scene(SCENE), material, RenderOptions(tier="reference"))
    return material.to_json(), _npy_uri(image)


def test_infer_answers_a_material_that_re_renders_the_target(server: LiveServer, target) -> None:
    material, image = target
    answer = server.client.post(
        "/api/infer", json={"scene": SCENE, "material": material, "image": image, "size": 32}, timeout=120
    )
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["report"]["psnr_db"] >= 35.0
    assert 0.5 < body["report"]["disk_fraction_constrained"] <= 1.0
    parse_material(body["material"])


@pytest.mark.parametrize(
    "change, field",
    [
        ({"image": "not a uri"}, "image"),
        ({"image": _npy_uri(np.zeros((8, 8, 3), np.float32))}, "image"),
        ({"size": 4096}, "size"),
        ({"scene": SCENE | {"width": 1024, "height": 1024}}, "scene.width"),
        ({"extra": 1}, "extra"),
        ({"sphere": [1, 2]}, "sphere"),
        ({"sphere": [24, 24, 0]}, "sphere[2]"),
    ],
)
def test_bad_infer_request_is_400_naming_the_field(server: LiveServer, target, change: dict, field: str) -> None:
    material, image = target
    answer = server.client.post("/api/infer", json={"scene": SCENE, "material": material, "image": image} | change)
    assert answer.status_code == 400, answer.text
    assert answer.json()["field"] == field


def test_infer_takes_a_photographed_sphere_of_another_size(server: LiveServer, target) -> None:
    """The target need not be the scene's size with `sphere`: a 40×48 far-camera render, its circle given."""
    material, _ = target
    far = {"mesh": {"builtin": "sphere", "subdivisions": 5}, "camera": {"eye": [0, 0, 100], "yfov_deg": 1.4323}}
    photo = render(
        parse_scene(far | {"width": 48, "height": 40}), parse_material(material), RenderOptions(tier="reference")
    )
    body = {"scene": SCENE, "material": material, "image": _npy_uri(photo), "size": 32, "sphere": [24, 20, 16]}
    answer = server.client.post("/api/infer", json=body, timeout=120)
    assert answer.status_code == 200, answer.text
    assert answer.json()["report"]["psnr_db"] >= 30.0


def test_infer_merl_fits_an_uploaded_measurement(server: LiveServer, tmp_path) -> None:
    """A MERL file of an analytic GGX (α 0.3, G = 1) uploaded and fitted with G = 1 (with the default
    V-groove G the fit reads α 0.349: that G's shortfall at large θh widens the lobe)."""
    from core.merl_writer import write_merl

    write_merl(tmp_path / "ggx.binary", "ggx", 0.3, (0.2, 0.1, 0.05), (1.0, 0.8, 0.6), 0.04)
    with open(tmp_path / "ggx.binary", "rb") as handle:
        answer = server.client.post(
            "/api/infer/merl",
            files={"file": ("ggx.binary", handle)},
            data={"size": "64", "shadowing": "false"},
            timeout=120,
        )
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert body["report"]["alpha"]["ggx"] == pytest.approx(0.3, rel=0.05)
    parse_material(body["material"])


def test_infer_merl_refuses_a_file_that_is_not_merl(server: LiveServer) -> None:
    answer = server.client.post("/api/infer/merl", files={"file": ("x.binary", b"\x5a\x00\x00\x00" * 3 + bytes(64))})
    assert answer.status_code == 400, answer.text
    assert answer.json()["field"] == "file" and "is 76 bytes" in answer.json()["error"]
