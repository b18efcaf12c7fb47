"""`ndfshade bench --quick` runs end to end and writes JSON, Markdown and a plot.

Speed targets are reported by the bench itself (ratios measured in one run), not asserted
here; this checks that every row is measured and every error is finite where it must be.
"""

from __future__ import annotations

import json

import pytest
from PIL import Image

from ndfshade_core.cli import main

pytestmark = pytest.mark.gl


def test_quick_bench_writes_every_table(tmp_path, capsys):
    paths = {
        name: tmp_path / f"bench.{suffix}" for name, suffix in (("json", "json"), ("markdown", "md"), ("plot", "png"))
    }
    assert main(["bench", "--quick", *[f"--{name}={path}" for name, path in paths.items()]]) == 0
    result = json.loads(paths["json"].read_text())
    scenes = {row["scene"] for row in result["rows"]}
    assert scenes == {"smooth sphere", "coarse sphere", "cloth", "grazing light", "anisotropic NDF"}
    for scene in scenes:
        names = {row["name"] for row in result["rows"] if row["scene"] == scene}
        assert {
            "reference",
            "ndf",
            "vertex",
            "pixel",
            "pyrender default shader (1 spp, float)",
            "unlit one-texture-fetch draw",
        } <= names
    for row in result["rows"]:
        assert row["ms"] > 0
        if row["kind"] == "tier" and row["name"] != "reference":
            assert row["nonfinite"] == 0 and row["psnr_db"] > 10.0
    pixel = next(r for r in result["rows"] if r["scene"] == "smooth sphere" and r["name"] == "pixel")
    assert pixel["psnr_db"] > 45.0  # an accuracy claim, not a timing one
    assert [row["baseline"] for row in result["cpu"]] == ["numpy.sum", "trimesh.load"]
    assert {t["target"].split(",")[0] for t in result["targets"]} >= {
        "pixel tier PSNR on the smooth sphere",
        "PLY ingest / trimesh.load",
    }
    table = paths["markdown"].read_text()
    assert table == capsys.readouterr().out and "| smooth sphere" in table
    assert Image.open(paths["plot"]).size[0] > 300


def test_the_environment_bench_measures_prefiltered_beside_each_sample_count(tmp_path):
    from ndfshade_core.bench.environment import PREFILTERED, SAMPLE_COUNTS, env_markdown, run_env_bench, write_env_plot
    from ndfshade_core.bench.scenes import SPHERE_CAMERA, isotropic_material
    from ndfshade_core.environment.spec import EnvironmentSpec
    from ndfshade_core.scene import Light, MeshSpec, Scene

    scene = Scene(
        mesh=MeshSpec("sphere", (("subdivisions", 3),)),
        camera=SPHERE_CAMERA,
        lights=(Light(intensity=0.0),),
        width=24,
        height=24,
        environment=EnvironmentSpec(builtin="overcast", background="environment"),
    )
    result = run_env_bench(quick=True, cases=[("tiny sphere, overcast, isotropic", scene, isotropic_material())])
    assert [row["samples"] for row in result["rows"]] == [*SAMPLE_COUNTS, PREFILTERED]
    prefiltered = result["rows"][-1]
    assert prefiltered["build_ms"] >= 0 and prefiltered["ms"] > 0 and 20 < prefiltered["psnr_db"] < 200
    assert {t["target"] for t in result["targets"]} >= {
        "prefiltered ≥ 30 dB on every case",
        "prefiltered ≥ 35 dB on isotropic case",
    }
    table = env_markdown(result)
    assert "| prefiltered | prefiltered build | prefiltered / N = 64 time |" in table
    assert f"{prefiltered['psnr_db']:.1f} dB" in table
    write_env_plot(result, tmp_path / "env.png")
    assert Image.open(tmp_path / "env.png").size[0] > 100


def test_the_environment_targets_judge_prefiltered_on_the_isotropic_cases_alone():
    from ndfshade_core.bench.environment import PREFILTERED, env_targets

    rows = [
        {"case": f"sphere, studio, {lobe}", "samples": n, "psnr_db": db}
        for lobe, pre in (("isotropic", 36.0), ("anisotropic", 24.0))
        for n, db in ((64, 40.0), (PREFILTERED, pre))
    ]
    worst = {t["target"]: (t["worst_db"], t["met"]) for t in env_targets(rows)}
    assert worst["prefiltered ≥ 35 dB on isotropic case"] == (36.0, True)  # "anisotropic" ends in "isotropic" too
    assert worst["prefiltered ≥ 30 dB on every case"] == (24.0, False)
    assert worst["N = 64 ≥ 35 dB on every case"] == (40.0, True)
