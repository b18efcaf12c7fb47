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
    paths = {name: tmp_path / f"bench.{suffix}" for name, suffix in (("json", "json"), ("markdown", "md"),
                                                                      ("plot", "png"))}
    assert main(["bench", "--quick", *[f"--{name}={path}" for name, path in paths.items()]]) == 0
    result = json.loads(paths["json"].read_text())
    scenes = {row["scene"] for row in result["rows"]}
    assert scenes == {"smooth sphere", "coarse sphere", "cloth", "grazing light", "anisotropic NDF"}
    for scene in scenes:
        names = {row["name"] for row in result["rows"] if row["scene"] == scene}
        assert {"reference", "ndf", "vertex", "pixel", "pyrender default shader (1 spp, float)",
                "unlit one-texture-fetch draw"} <= names
    for row in result["rows"]:
        assert row["ms"] > 0
        if row["kind"] == "tier" and row["name"] != "reference":
            assert row["nonfinite"] == 0 and row["psnr_db"] > 10.0
    pixel = next(r for r in result["rows"] if r["scene"] == "smooth sphere" and r["name"] == "pixel")
    assert pixel["psnr_db"] > 45.0  # an accuracy claim, not a timing one
    assert [row["baseline"] for row in result["cpu"]] == ["numpy.sum", "trimesh.load"]
    assert {t["target"].split(",")[0] for t in result["targets"]} >= {"pixel tier PSNR on the smooth sphere",
                                                                       "PLY ingest / trimesh.load"}
    table = paths["markdown"].read_text()
    assert table == capsys.readouterr().out and "| smooth sphere" in table
    assert Image.open(paths["plot"]).size[0] > 300
