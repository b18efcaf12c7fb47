"""Regenerate examples/: NDF bitmaps, materials, scenes and their reference renders.

Run `python examples/make_examples.py` from the checkout; the README shows the gallery.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ndfshade_core import library
from ndfshade_core.colour import to_png8
from ndfshade_core.imageio import encode_png8, encode_png16
from ndfshade_core.material import load_material
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import load_scene

HERE = Path(__file__).resolve().parent
SPHERE = {"mesh": {"builtin": "sphere", "subdivisions": 6},
          "camera": {"eye": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0], "yfov_deg": 30},
          "lights": [{"type": "directional", "direction": [1, 1, 1], "color": [1, 1, 1], "intensity": 2.5}],
          "width": 256, "height": 256, "background": [0.02, 0.02, 0.025]}
CLOTH = {"mesh": {"builtin": "cloth", "resolution": 320},
         "camera": {"eye": [0, -2.6, 3.0], "target": [0, 0, -0.1], "up": [0, 1, 0], "yfov_deg": 38},
         "lights": [{"type": "directional", "direction": [-0.6, 1.0, 0.7], "color": [1, 1, 1], "intensity": 2.5},
                    {"type": "directional", "direction": [0.8, -0.3, 0.5], "color": [0.6, 0.7, 1.0], "intensity": 1.0}],
         "width": 256, "height": 256, "background": [0.02, 0.02, 0.025]}

# the scene each library example (ndfshade_core.library: NDF formula and material fields) is rendered in
SCENES = {"beckmann": SPHERE, "anisotropic-beckmann": SPHERE, "ggx": SPHERE, "velvet": CLOTH, "star": CLOTH,
          "silk": CLOTH, "brushed-metal": SPHERE}


def main() -> None:
    """Write every example folder and a gallery strip of their renders."""
    (HERE / "textures").mkdir(exist_ok=True)
    (HERE / "textures" / "red-weave.png").write_bytes(encode_png8(library.red_weave()))
    tiles = []
    for example in library.EXAMPLES:
        name, ndf, scene = example.id, example.ndf(), SCENES[example.id]
        folder = HERE / name
        folder.mkdir(exist_ok=True)
        (folder / "ndf.png").write_bytes(encode_png16(ndf))
        material = library.example_json(example)
        (folder / "material.json").write_text(json.dumps(material, indent=2) + "\n")
        (folder / "scene.json").write_text(json.dumps(scene, indent=2) + "\n")
        loaded_scene = load_scene(folder / "scene.json")
        image = render(loaded_scene, load_material(folder / "material.json"), RenderOptions(tier="reference"))
        rgb8 = to_png8(image[..., :3], loaded_scene.exposure)
        (folder / "render.png").write_bytes(encode_png8(rgb8))
        ndf_preview = to_png8(ndf / ndf.max())
        tiles.append(np.concatenate([rgb8, _resize(ndf_preview, rgb8.shape[0])], axis=0))
        print(f"wrote {folder.relative_to(HERE.parent)}")
    (HERE / "gallery.png").write_bytes(encode_png8(np.concatenate(tiles, axis=1)))


def _resize(image: np.ndarray, size: int) -> np.ndarray:
    """Nearest-neighbour resize of a square preview to size×size."""
    index = np.arange(size) * image.shape[0] // size
    return image[index][:, index]


if __name__ == "__main__":
    main()
