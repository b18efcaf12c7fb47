"""The `ndfshade` CLI as a user runs it: outputs, and one-line errors with non-zero status."""

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from ndfshade_core.imageio import encode_png16
from ndfshade_core.ndf import presets


def ndfshade(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "ndfshade_core.cli", *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )


@pytest.fixture()
def files(tmp_path):
    (tmp_path / "lobe.png").write_bytes(encode_png16(presets.beckmann(64, 0.2)))
    (tmp_path / "m.json").write_text(json.dumps({"format": "ndfshade.material/1", "ndf": {"image": "lobe.png"}}))
    (tmp_path / "s.json").write_text(
        json.dumps({"mesh": {"builtin": "sphere", "subdivisions": 3}, "width": 40, "height": 30})
    )
    return tmp_path


def test_render_reference_writes_png_and_raw(files):
    result = ndfshade(
        "render",
        "--scene",
        "s.json",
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
    raw = np.load(files / "o.npy")
    assert raw.shape == (30, 40, 4) and raw.dtype == np.float32
    assert Image.open(files / "o.png").size == (40, 30)
    assert raw[..., 3].max() == 1.0 and raw[0, 0, 3] == 0.0


def test_normalize_prints_scale_and_integral(files):
    result = ndfshade("normalize", "lobe.png", "--out", "n.npy", cwd=files)
    assert result.returncode == 0, result.stderr
    assert "scale:" in result.stdout and "integral:" in result.stdout
    data = np.load(files / "n.npy")
    assert data.shape == (64, 64, 3)


@pytest.mark.parametrize(
    "args,message",
    [
        (["render", "--scene", "absent.json", "--material", "m.json", "--out", "o.png"], "cannot read scene file"),
        (["render", "--scene", "s.json", "--material", "s.json", "--out", "o.png"], "unknown field"),
        (["normalize", "m.json", "--out", "n.npy"], "unsupported NDF image format"),
        (
            [
                "render",
                "--scene",
                "s.json",
                "--material",
                "m.json",
                "--tier",
                "reference",
                "--out",
                "/nonexistent/o.png",
            ],
            "cannot write output",
        ),
    ],
)
def test_errors_are_one_line_and_non_zero(files, args, message):
    result = ndfshade(*args, cwd=files)
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr


def test_every_subcommand_has_help(files):
    for command in ("render", "normalize", "thumbnails", "bench", "serve"):
        assert ndfshade(command, "--help", cwd=files).returncode == 0
