"""Environment uploads and their use in POST /api/render, against a real server and store."""

from __future__ import annotations

import io
import json

import imagecodecs
import numpy as np
import OpenEXR
from live_server import LiveServer

from ndfshade_core.environment.lighting import Environment
from ndfshade_core.material import parse_material
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import parse_scene

from .conftest import material_json
from .test_render import decode_image

# A smooth, asymmetric sky: the reference refines its quadrature wherever the map has edges, which
# a noise map has everywhere (a 24 px render took minutes); rotated, every texel still shows.
ROWS, COLS = np.mgrid[0:16, 0:32]
SKY = (
    1.0
    + 0.4 * np.sin(2 * np.pi * (COLS + 0.5) / 32)[..., None] * np.array([1.0, 0.6, 0.3])
    + 0.3 * np.cos(np.pi * (ROWS + 0.5) / 16)[..., None]
).astype(np.float32)
SCENE = {"width": 24, "height": 24, "mesh": {"builtin": "sphere", "subdivisions": 3}, "lights": []}


def exr(pixels: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    with OpenEXR.File(
        {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, {"RGB": pixels.astype(np.float16)}
    ) as image:
        image.write(buffer)
    return buffer.getvalue()


def test_upload_metadata_radiance_and_render(server: LiveServer) -> None:
    data = exr(SKY)
    answer = server.client.post("/api/environments", files={"file": ("sky.exr", data)})
    assert answer.status_code == 201, answer.text
    info = answer.json()
    assert (info["format"], info["width"], info["height"]) == ("exr", 32, 16)
    assert info["image"] == f"env:{info['id']}"
    again = server.client.post("/api/environments", files={"file": ("other-name.bin", data)})
    assert again.status_code == 200 and again.json()["id"] == info["id"]
    stored = server.client.get(f"/api/environments/{info['id']}")
    assert stored.status_code == 200 and stored.json()["bytes"] == len(data)

    radiance = server.client.get(f"/api/environments/{info['id']}/radiance")
    header, pixels = decode_image(radiance.content)
    assert header["channels"] == 3
    np.testing.assert_array_equal(pixels, SKY.astype(np.float16).astype(np.float32))
    assert (
        server.client.get(
            f"/api/environments/{info['id']}/radiance", headers={"if-none-match": radiance.headers["etag"]}
        ).status_code
        == 304
    )

    # 16 px: the reference's quadrature costs pixels x NDF blocks, and this compares two of them exactly
    scene = {
        **SCENE,
        "width": 16,
        "height": 16,
        "environment": {"image": info["image"], "rotation_deg": 40, "intensity": 1.5},
    }
    material = material_json("ggx", kd=(0.3, 0.1, 0.1))
    rendered = server.client.post("/api/render", json={"scene": scene, "material": material, "tier": "reference"})
    assert rendered.status_code == 200, rendered.text
    _, image = decode_image(rendered.content)
    stand_in = {**scene, "environment": {"builtin": "studio"}}  # replaced by the upload's radiance below
    expected = render(
        parse_scene(stand_in),
        parse_material(material),
        RenderOptions(tier="reference"),
        environment=Environment(SKY.astype(np.float16).astype(np.float32), 1.5, 40.0),
    )
    np.testing.assert_array_equal(image, expected)


def test_cube_maps_answer_their_panorama_size_and_other_aspects_a_warning(server: LiveServer) -> None:
    buffer = io.BytesIO()
    cube = np.ones((6 * 8, 8, 3), np.float16)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage, "envmap": OpenEXR.ENVMAP_CUBE}
    with OpenEXR.File(header, {"RGB": cube}) as image:
        image.write(buffer)
    answer = server.client.post("/api/environments", files={"file": ("cube.exr", buffer.getvalue())})
    assert answer.status_code == 201, answer.text
    assert (answer.json()["width"], answer.json()["height"], answer.json()["warnings"]) == (32, 16, [])
    square = server.client.post("/api/environments", files={"file": ("square.exr", exr(SKY[:, :16]))})
    assert square.status_code == 201 and "not 2:1" in square.json()["warnings"][0], square.text
    assert "not 2:1" in server.client.get(f"/api/environments/{square.json()['id']}").json()["warnings"][0]


def test_builtins_are_listed_and_served(server: LiveServer) -> None:
    listed = server.client.get("/api/environments").json()
    assert listed["builtins"] == ["studio", "overcast", "sunset"] and "hdr" in listed["formats"]
    header, pixels = decode_image(server.client.get("/api/builtin-environments/sunset/radiance").content)
    assert (header["width"], header["height"]) == (512, 256) and pixels.max() > 1000


def test_hdr_upload_and_hostile_ones(server: LiveServer) -> None:
    hdr = imagecodecs.rgbe_encode(np.repeat(SKY, 4, axis=1), rle=True)
    assert server.client.post("/api/environments", files={"file": ("a.hdr", hdr)}).status_code == 201
    for data, words in (
        (hdr[: len(hdr) // 2], "could not be decoded"),
        (b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 90000 +X 90000\n", "above the limit"),
        (b"<svg/>", "unsupported"),
    ):
        answer = server.client.post("/api/environments", files={"file": ("x.hdr", data)})
        assert answer.status_code == 400 and words in answer.json()["error"], answer.text
        assert answer.json()["field"] == "file"
    assert server.client.get("/healthz").status_code == 200


def test_render_names_a_missing_upload_and_refuses_paths(server: LiveServer) -> None:
    material = material_json("ggx")
    missing = server.client.post(
        "/api/render",
        json={
            "scene": {**SCENE, "environment": {"image": "env:" + "0" * 32}},
            "material": material,
            "tier": "reference",
        },
    )
    assert missing.status_code == 404 and missing.json()["field"] == "scene.environment.image"
    path = server.client.post(
        "/api/render",
        json={"scene": {**SCENE, "environment": {"image": "/etc/passwd"}}, "material": material, "tier": "reference"},
    )
    assert path.status_code == 400 and path.json()["field"] == "scene.environment.image"
    gl = server.client.post(
        "/api/render",
        json={"scene": {**SCENE, "environment": {"builtin": "studio"}}, "material": material, "tier": "pixel"},
    )
    assert gl.status_code == 200, (
        gl.text
    )  # the GL tiers light with the environment alone (docs/environment.md "Environment lighting")
    head = gl.content[4 : 4 + int.from_bytes(gl.content[:4], "little")]
    assert "ENV" in json.loads(head)["variant"]["defines"]


def test_env_method_prefiltered_is_rendered_as_the_core_renders_it(server: LiveServer) -> None:
    """`env_method` reaches the GL renderer: prefiltered draws ENV_PREFILTERED and the very image the
    core renders with it (a split sum, not the samples); a bad value or one with `auto` is a 400 naming it."""
    material = material_json("ggx")
    scene = {**SCENE, "environment": {"builtin": "studio"}}
    images = {}
    for method in ("sampled", "prefiltered"):
        answer = server.client.post(
            "/api/render", json={"scene": scene, "material": material, "tier": "pixel", "env_method": method}
        )
        assert answer.status_code == 200, answer.text
        header, images[method] = decode_image(answer.content)
        assert ("ENV_PREFILTERED" in header["variant"]["defines"]) == (method == "prefiltered")
    expected = render(
        parse_scene(scene), parse_material(material), RenderOptions(tier="pixel", env_method="prefiltered")
    )
    np.testing.assert_allclose(images["prefiltered"], expected, atol=1e-5)
    assert not np.allclose(images["prefiltered"], images["sampled"], atol=1e-3)
    for body in ({"tier": "pixel", "env_method": "mipmapped"}, {"tier": "auto", "env_method": "prefiltered"}):
        refused = server.client.post("/api/render", json={"scene": scene, "material": material, **body})
        assert refused.status_code == 400 and refused.json()["field"] == "env_method", refused.text
