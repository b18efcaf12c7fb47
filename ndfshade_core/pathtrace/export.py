"""`ndfshade export --mitsuba DIR`: a folder a user renders with Mitsuba 3 directly.

It holds the scene's files (`scene.write_scene_files`: mesh.ply, material.json with ndf.png,
environment.exr), `scene.py`, the scene as a `mitsuba.load_dict` dictionary written as Python
(`description(FOLDER)`, with the camera as a `perspective` sensor), and `render.py`, which
registers the `ndfshade` BSDF and writes `render.exr` (`python render.py [--spp N]`).
"""

from __future__ import annotations

import pprint
from pathlib import Path

from ..environment.lighting import Environment
from ..material import Material
from ..mesh.data import MeshData
from ..options import RenderOptions
from ..scene import Scene
from .defaults import DEFAULT_MAX_DEPTH, DEFAULT_SPP
from .scene import scene_description, sensor_description, write_scene_files

SCENE_TEMPLATE = '''"""The Mitsuba 3 scene of the ndfshade material {name!r} (written by `ndfshade export --mitsuba`).

`description(FOLDER)` is a `mitsuba.load_dict` dictionary; register the `ndfshade` BSDF first
(`ndfshade_core.pathtrace.bsdf.register()`, as render.py does).
"""

import mitsuba as mi


def description(FOLDER):
    return {body}
'''

RUNNER = '''"""Render this folder's Mitsuba 3 scene (scene.py) to render.exr: python render.py [--spp N]."""

import argparse
import sys
from pathlib import Path

FOLDER = Path(__file__).resolve().parent


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--spp", type=int, help="paths per pixel (default: the scene's sampler)")
    parser.add_argument("--out", default=str(FOLDER / "render.exr"), help="the OpenEXR image to write")
    args = parser.parse_args()
    from ndfshade_core.pathtrace.bsdf import register

    print(f"Mitsuba variant {register()}", file=sys.stderr)
    import mitsuba as mi

    sys.path.insert(0, str(FOLDER))
    from scene import description

    scene = mi.load_dict(description(FOLDER))
    image = mi.render(scene, spp=args.spp or 0)
    mi.util.write_bitmap(args.out, image)
    print(args.out, file=sys.stderr)


if __name__ == "__main__":
    main()
'''


def export_mitsuba(
    folder: Path,
    scene: Scene,
    material: Material,
    options: RenderOptions,
    mesh: MeshData,
    environment: Environment | None,
    spp: int = DEFAULT_SPP,
    max_depth: int = DEFAULT_MAX_DEPTH,
) -> list[Path]:
    """Write the folder (module docstring); returns the files written."""
    folder.mkdir(parents=True, exist_ok=True)
    write_scene_files(folder, material, mesh, environment)
    description = scene_description(scene, material, options, mesh, environment)
    description["sensor"] = sensor_description(scene, spp)
    description["integrator"] = {"type": "path", "max_depth": max_depth}
    body = pprint.pformat(description, indent=1, width=100, sort_dicts=False).replace("\n", "\n" + " " * 11)
    (folder / "scene.py").write_text(SCENE_TEMPLATE.format(name=material.name, body=body), encoding="utf-8")
    (folder / "render.py").write_text(RUNNER, encoding="utf-8")
    return sorted(path for path in folder.iterdir() if path.is_file())
