"""`ndfshade render` with a scene environment: an image beside the scene file, or a builtin."""

import json

import numpy as np

from ndfshade_core.environment.lighting import Environment
from ndfshade_core.material import load_material
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import load_scene

from .test_cli import files, ndfshade  # noqa: F401  (the fixture)


def test_reference_render_of_an_environment_beside_the_scene(files):  # noqa: F811
    sky = np.random.default_rng(3).random((8, 16, 3)).astype(np.float32)
    (files / "env").mkdir()
    np.save(files / "env" / "sky.npy", sky)
    (files / "e.json").write_text(
        json.dumps(
            {
                "mesh": {"builtin": "sphere", "subdivisions": 3},
                "width": 20,
                "height": 16,
                "lights": [],
                "environment": {"image": "env/sky.npy", "rotation_deg": -30},
            }
        )
    )
    result = ndfshade(
        "render",
        "--scene",
        "e.json",
        "--material",
        "m.json",
        "--tier",
        "reference",
        "--out",
        "o.png",
        "--raw",
        "o.npy",
        cwd=files,
    )
    assert result.returncode == 0, result.stderr
    scene = load_scene(files / "e.json")
    expected = render(
        scene,
        load_material(files / "m.json"),
        RenderOptions(tier="reference"),
        environment=Environment(sky, rotation_deg=-30),
    )
    np.testing.assert_array_equal(np.load(files / "o.npy"), expected)


def test_gl_tiers_render_an_environment_alone_with_its_sample_count(files):  # noqa: F811
    (files / "b.json").write_text(
        json.dumps({"width": 8, "height": 8, "lights": [], "environment": {"builtin": "studio"}})
    )
    result = ndfshade(
        "render",
        "--scene",
        "b.json",
        "--material",
        "m.json",
        "--tier",
        "pixel",
        "--env-samples",
        "4",
        "--explain",
        "--out",
        "o.png",
        "--raw",
        "o.npy",
        cwd=files,
    )
    assert result.returncode == 0, result.stderr
    assert "rendered 8×8 pixel" in result.stderr and "ENV_SAMPLES 4" in result.stdout
    image = np.load(files / "o.npy")
    assert np.isfinite(image).all() and image[..., :3].max() > 0  # lit by the environment alone


def test_missing_environment_file_is_named(files):  # noqa: F811
    (files / "m2.json").write_text(json.dumps({"environment": {"image": "absent.hdr"}}))
    result = ndfshade(
        "render", "--scene", "m2.json", "--material", "m.json", "--tier", "reference", "--out", "o.png", cwd=files
    )
    assert result.returncode == 2 and "environment.image" in result.stderr and "absent.hdr" in result.stderr
