"""`ndfshade export` as a user runs it: a .glb out, the material back with --restore, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

from ndfshade_core.material import canonical_json, load_material, parse_material

from .helpers import EXAMPLES, validate


def ndfshade(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "ndfshade_core.cli", *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )


def test_export_then_restore_gives_the_same_material(tmp_path) -> None:
    example = EXAMPLES[0]
    exported = ndfshade("export", str(example), "--mesh", "torus", "--out", "m.glb", cwd=tmp_path)
    assert exported.returncode == 0, exported.stderr
    assert load_material(example).content_id() in exported.stdout
    [report] = validate([tmp_path / "m.glb"])
    assert (report["numErrors"], report["numWarnings"]) == (0, 0), report["messages"]
    restored = ndfshade("export", "m.glb", "--restore", "--out", "back.json", cwd=tmp_path)
    assert restored.returncode == 0, restored.stderr
    back = parse_material(json.loads((tmp_path / "back.json").read_text()))
    assert canonical_json(back.to_json()) == canonical_json(load_material(example).to_json())


def test_export_on_a_mesh_file(tmp_path) -> None:
    (tmp_path / "t.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    result = ndfshade("export", str(EXAMPLES[0]), "--mesh", "t.obj", "--out", "t.glb", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "3 vertices, 1 triangles" in result.stdout


def test_bad_input_is_one_line_and_status_2(tmp_path) -> None:
    (tmp_path / "junk.glb").write_bytes(b"junk")
    for args, field in [
        (("export", str(EXAMPLES[0]), "--mesh", "missing.obj", "--out", "x.glb"), "--mesh"),
        (("export", "junk.glb", "--restore", "--out", "x.json"), "file"),
        (("export", str(EXAMPLES[0]), "--out", "no/such/dir/x.glb"), "--out"),
    ]:
        result = ndfshade(*args, cwd=tmp_path)
        assert result.returncode == 2, result
        assert result.stderr.count("\n") == 1 and f"error: {field}:" in result.stderr, result.stderr
