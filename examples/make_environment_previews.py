"""Regenerate examples/environments/: each builtin environment as a tone-mapped panorama and a
glossy sphere lit by it alone (reference tier). Run `python examples/make_environment_previews.py`."""

from __future__ import annotations

from pathlib import Path

from ndfshade_core.environment.builtin import builtin_radiance
from ndfshade_core.environment.spec import BUILTIN_NAMES
from ndfshade_core.imageio import encode_png8, encode_png16, write_bytes_atomic
from ndfshade_core.material import Material
from ndfshade_core.ndf import presets
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.render.gl_display import display_pixels
from ndfshade_core.scene import parse_scene

OUT = Path(__file__).resolve().parent / "environments"
SIZE = 160
MATERIAL = Material(ndf_image=encode_png16(presets.beckmann(128, 0.15)), kd=(0.05, 0.05, 0.05), f0=(0.95, 0.64, 0.54))


def main() -> None:
    OUT.mkdir(exist_ok=True)
    for name in BUILTIN_NAMES:
        write_bytes_atomic(OUT / f"{name}.png", encode_png8(display_pixels(builtin_radiance(name))))
        scene = parse_scene({"mesh": {"builtin": "sphere", "subdivisions": 6}, "width": SIZE, "height": SIZE,
                             "lights": [], "environment": {"builtin": name}})
        image = render(scene, MATERIAL, RenderOptions(tier="reference"))
        write_bytes_atomic(OUT / f"{name}-sphere.png", encode_png8(display_pixels(image)))
        print(f"{name}: {OUT / name}.png, -sphere.png")


if __name__ == "__main__":
    main()
