"""Thumbnails: PNG bytes from the warm renderer, and the batch CLI with its error handling."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from PIL import Image

from ndfshade_core.cli import main
from ndfshade_core.errors import InputError
from ndfshade_core.render.thumbnails import render_thumbnail, thumbnail_scene

from .scenes import anisotropic_material

pytestmark = pytest.mark.gl


def test_render_thumbnail_gives_a_png_of_the_size_asked():
    from ndfshade_core.render.gl import warm_renderer

    png = render_thumbnail(anisotropic_material(), size=48, mesh="sphere")
    renderer = warm_renderer()
    again = render_thumbnail(anisotropic_material(), size=48, mesh="sphere")
    image = np.asarray(Image.open(io.BytesIO(png)))
    assert image.shape == (48, 48, 3) and png == again and warm_renderer() is renderer
    assert image[0, 0].tolist() == image[-1, -1].tolist() and image.max() > 100  # background corners, lit sphere


@pytest.mark.parametrize("size, mesh, field", [(8, "sphere", "size"), (64, "teapot", "mesh")])
def test_bad_thumbnail_requests_name_the_field(size, mesh, field):
    with pytest.raises(InputError) as caught:
        thumbnail_scene(size, mesh)
    assert caught.value.field == field


def test_cli_writes_each_thumbnail_and_reports_a_bad_material(tmp_path, capsys, repo_root):
    good = repo_root / "examples" / "ggx" / "material.json"
    bad = tmp_path / "broken.json"
    bad.write_text(json.dumps({"format": "ndfshade.material/1", "ndf": {"image": "missing.png"}}))
    out = tmp_path / "thumbs"
    status = main(["thumbnails", str(good), str(bad), "--out", str(out), "--size", "32"])
    assert status == 2
    assert Image.open(out / "ggx.png").size == (32, 32)
    assert not (out / "broken.png").exists()
    assert "broken.json" in capsys.readouterr().err


def test_cli_refuses_clashing_output_names(tmp_path, repo_root, capsys):
    first = repo_root / "examples" / "ggx" / "material.json"
    copy = tmp_path / "ggx.json"
    copy.write_text(first.read_text().replace('"ndf.png"', json.dumps(str(first.parent / "ndf.png"))))
    assert main(["thumbnails", str(first), str(copy), "--out", str(tmp_path / "t")]) == 2
    assert "rename one" in capsys.readouterr().err
