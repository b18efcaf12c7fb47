"""Regenerate examples/: NDF bitmaps, materials, scenes and their reference renders.

Run `python examples/make_examples.py` from the checkout; the README shows the gallery.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ndfshade_core.colour import to_png8
from ndfshade_core.imageio import encode_png8, encode_png16
from ndfshade_core.material import load_material
from ndfshade_core.ndf import presets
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

EXAMPLES = {
    # name: (NDF image, material fields, scene)
    "beckmann": (presets.beckmann(256, 0.2), {"kd": [0.35, 0.08, 0.05], "f0": [0.04, 0.04, 0.04]}, SPHERE),
    "anisotropic-beckmann": (presets.beckmann(256, 0.4, 0.08), {"kd": [0.05, 0.1, 0.3], "f0": [0.9, 0.9, 0.9],
                                                                  "tangent": {"source": "axis", "axis": [0, 1, 0]}}, SPHERE),
    "ggx": (presets.ggx(256, 0.15, 0.35), {"kd": [0.1, 0.1, 0.1], "f0": [1.0, 0.57, 0.57],
                                           "tangent": {"source": "axis", "axis": [1, 0, 0]}}, SPHERE),
    "velvet": (presets.velvet(256), {"kd": [0.6, 0.6, 0.6], "fresnel": False, "ks": [1.5, 1.5, 1.5],
                                     "diffuse_texture": "../textures/red-weave.png"}, CLOTH),
    "star": (presets.star(256), {"kd": [0.6, 0.6, 0.6], "ks": [1.0, 1.0, 1.0], "f0": [0.9, 0.9, 0.9],
                                 "diffuse_texture": "../textures/red-weave.png"}, CLOTH),
    "silk": (presets.silk(256), {"kd": [0.0, 0.0, 0.0], "shadowing": False, "fresnel": False,
                                 "tangent": {"source": "uv", "axis": [0, 1, 0]}}, CLOTH),
    "brushed-metal": (presets.brushed_metal(256), {"kd": [0.02, 0.02, 0.02], "f0": [0.91, 0.92, 0.92],
                                                   "tangent": {"source": "axis", "axis": [0, 1, 0]}}, SPHERE),
}


def red_weave(size: int = 128) -> np.ndarray:
    """A red cloth texture with a simple over-under weave, sRGB uint8."""
    i, j = np.indices((size, size))
    threads = 0.75 + 0.25 * np.sin(i * np.pi / 4) * np.sign(np.sin(j * np.pi / 4))
    rgb = np.stack([0.75 * threads, 0.08 * threads, 0.1 * threads], axis=-1)
    return np.round(np.clip(rgb, 0, 1) * 255).astype(np.uint8)


def main() -> None:
    """Write every example folder and a gallery strip of their renders."""
    (HERE / "textures").mkdir(exist_ok=True)
    (HERE / "textures" / "red-weave.png").write_bytes(encode_png8(red_weave()))
    tiles = []
    for name, (ndf, fields, scene) in EXAMPLES.items():
        folder = HERE / name
        folder.mkdir(exist_ok=True)
        (folder / "ndf.png").write_bytes(encode_png16(ndf))
        material = {"format": "ndfshade.material/1", "name": name.replace("-", " "),
                    "ka": [0.0, 0.0, 0.0], "kd": [0.2, 0.2, 0.2], "ks": [1.0, 1.0, 1.0], "f0": [0.04, 0.04, 0.04],
                    "shadowing": True, "fresnel": True,
                    "ndf": {"image": "ndf.png", "normalize": "luminance", "encoding": "linear"},
                    "diffuse_texture": None, "tangent": {"source": "axis", "axis": [0, 1, 0]}}
        material.update(fields)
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
