"""`ndfshade render --tier ndf|vertex|pixel --raw`: unclamped float32 linear RGB + coverage."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ndfshade_core.cli import main

pytestmark = pytest.mark.gl


@pytest.mark.parametrize("tier", ["ndf", "vertex", "pixel"])
def test_raw_output_is_float_and_unclamped(tmp_path, repo_root, tier):
    scene = json.loads((repo_root / "examples" / "ggx" / "scene.json").read_text())
    scene.update(width=40, height=32, mesh={"builtin": "sphere", "subdivisions": 3})
    scene["lights"][0]["intensity"] = 500.0
    scene_path = tmp_path / "scene.json"
    scene_path.write_text(json.dumps(scene))
    raw = tmp_path / "image.npy"
    status = main(
        [
            "render",
            "--scene",
            str(scene_path),
            "--material",
            str(repo_root / "examples" / "ggx" / "material.json"),
            "--tier",
            tier,
            "--out",
            str(tmp_path / "image.png"),
            "--raw",
            str(raw),
        ]
    )
    assert status == 0
    image = np.load(raw)
    assert image.dtype == np.float32 and image.shape == (32, 40, 4)
    assert image[..., :3].max() > 100.0 and set(np.unique(image[..., 3])) == {0.0, 1.0}
    assert np.all(image[image[..., 3] == 0, :3] == np.float32(scene["background"]))


def test_explain_prints_the_variant_and_why_terms_are_left_out(tmp_path, repo_root, capsys):
    material = json.loads((repo_root / "examples" / "ggx" / "material.json").read_text())
    material.update(ka=[0, 0, 0], f0=[1, 1, 1])
    material["ndf"]["image"] = str(repo_root / "examples" / "ggx" / material["ndf"]["image"])
    scene = json.loads((repo_root / "examples" / "ggx" / "scene.json").read_text())
    scene.update(width=24, height=24, mesh={"builtin": "sphere", "subdivisions": 2})
    scene["lights"].append({"type": "directional", "direction": [0, 1, 0], "intensity": 0.0})
    paths = {name: tmp_path / f"{name}.json" for name in ("scene", "material")}
    paths["scene"].write_text(json.dumps(scene))
    paths["material"].write_text(json.dumps(material))
    args = [
        "render",
        "--scene",
        str(paths["scene"]),
        "--material",
        str(paths["material"]),
        "--out",
        str(tmp_path / "i.png"),
    ]
    assert main(args + ["--tier", "pixel", "--explain"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("variant: TIER_PIXEL, NUM_LIGHTS 1, SHADOWING, ") and "FRESNEL" not in lines[0]
    assert "NO_AMBIENT" in lines[0]
    assert {
        "Fresnel off: f0 = 1",
        "ambient off: ka = 0",
        f"light {len(scene['lights'])} dropped: colour × intensity = 0",
    } <= set(lines)
    assert main(args + ["--tier", "reference", "--explain"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "variant: none (reference: every term, float64)",
        "nothing left out",
    ]


def test_tier_auto_picks_a_tier_for_the_budget_and_says_why(tmp_path, repo_root, capsys):
    scene = json.loads((repo_root / "examples" / "ggx" / "scene.json").read_text())
    scene.update(width=32, height=32, mesh={"builtin": "sphere", "subdivisions": 2})
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    args = [
        "render",
        "--scene",
        str(tmp_path / "scene.json"),
        "--material",
        str(repo_root / "examples" / "ggx" / "material.json"),
        "--tier",
        "auto",
        "--out",
        str(tmp_path / "i.png"),
    ]
    assert main(args + ["--budget-db", "0"]) == 0
    assert "auto: ndf: predicted" in capsys.readouterr().err
    assert main(args + ["--budget-db", "200"]) == 0
    err = capsys.readouterr().err
    assert "auto: pixel: no tier meets 200 dB" in err and "rendered 32×32 pixel" in err
    assert main(args + ["--budget-db", "-3"]) == 2
    assert "budget_db: must be" in capsys.readouterr().err


def studio_render_args(tmp_path, repo_root) -> list[str]:
    """`ndfshade render --explain` arguments for the ggx example on a 24² sphere under the studio."""
    scene = json.loads((repo_root / "examples" / "ggx" / "scene.json").read_text())
    scene.update(
        width=24,
        height=24,
        mesh={"builtin": "sphere", "subdivisions": 2},
        environment={"builtin": "studio", "background": "colour"},
    )
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    return [
        "render",
        "--scene",
        str(tmp_path / "scene.json"),
        "--material",
        str(repo_root / "examples" / "ggx" / "material.json"),
        "--out",
        str(tmp_path / "i.png"),
        "--explain",
    ]


def test_env_samples_reach_the_renderer_and_bad_counts_are_one_line_errors(tmp_path, repo_root, capsys):
    args = studio_render_args(tmp_path, repo_root)
    images = []
    for count in ("2", "64"):
        assert main(args + ["--env-samples", count, "--raw", str(tmp_path / f"{count}.npy")]) == 0
        assert f"ENV_SAMPLES {count}" in capsys.readouterr().out
        images.append(np.load(tmp_path / f"{count}.npy"))
    assert not np.array_equal(*images)
    assert main(args + ["--env-samples", "0"]) != 0
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and "env_samples" in error[0]


def test_env_method_prefiltered_reaches_the_renderer_and_a_bad_method_is_refused(tmp_path, repo_root, capsys):
    args = studio_render_args(tmp_path, repo_root)
    images = []
    for method in ("sampled", "prefiltered"):
        assert main(args + ["--env-method", method, "--raw", str(tmp_path / f"{method}.npy")]) == 0
        out = capsys.readouterr().out
        assert ("ENV_PREFILTERED" in out) == (method == "prefiltered") and ("ENV_SAMPLES" in out) == (
            method == "sampled"
        )
        images.append(np.load(tmp_path / f"{method}.npy"))
    assert not np.array_equal(*images)
    with pytest.raises(SystemExit):
        main(args + ["--env-method", "mixed"])
