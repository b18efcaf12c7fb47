"""The fixed scenes of `ndfshade bench` (docs/measurements.md, "Measured: speed against accuracy"), built once per run.

Smooth sphere (40962 vertices), coarse sphere (642), the cloth (102400), a grazing light on
the smooth sphere, and an anisotropic NDF on it; square images (512² full, smaller quick).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..imageio import encode_png16
from ..material import Material
from ..mesh.build import build_mesh
from ..mesh.data import MeshData
from ..ndf.presets import beckmann, ggx
from ..scene import Camera, Light, MeshSpec, Scene

FULL_SIZE = 512
QUICK_SIZE = 128
NDF_SIZE = 256
SPHERE_CAMERA = Camera(eye=(0.0, 0.0, 4.0), yfov_deg=30.0)
CLOTH_CAMERA = Camera(eye=(0.0, -2.6, 3.0), target=(0.0, 0.0, -0.1), yfov_deg=38.0)
KEY_LIGHT = Light(vector=(1.0, 1.0, 1.0), intensity=2.5)
FILL_LIGHT = Light(vector=(-0.8, 0.3, 0.5), color=(0.6, 0.7, 1.0), intensity=0.8)
GRAZING_LIGHT = Light(vector=(1.0, 0.15, 0.08), intensity=3.0)  # ~85° from the view direction
BACKGROUND = (0.02, 0.02, 0.025)


@dataclass(frozen=True)
class BenchScene:
    """One benchmark case: scene, material and the mesh object reused by every renderer."""

    name: str
    scene: Scene
    material: Material
    mesh: MeshData


def isotropic_material() -> Material:
    """A tinted-metal Beckmann lobe (seed Fig. 3's f0): isotropic, so no tangents."""
    return Material(
        ndf_image=encode_png16(beckmann(NDF_SIZE, 0.2)), name="beckmann", kd=(0.1, 0.1, 0.1), f0=(1.0, 0.57, 0.57)
    )


def anisotropic_material() -> Material:
    """A GGX lobe stretched along the tangent axis (needs the tangent frame)."""
    return Material(
        ndf_image=encode_png16(ggx(NDF_SIZE, 0.15, 0.4)),
        name="anisotropic ggx",
        kd=(0.1, 0.1, 0.1),
        f0=(1.0, 0.57, 0.57),
        tangent_axis=(1.0, 0.0, 0.0),
    )


def bench_scenes(quick: bool) -> list[BenchScene]:
    """The five scenes at the run's resolution, meshes built once."""
    size = QUICK_SIZE if quick else FULL_SIZE
    smooth = MeshSpec("sphere", (("subdivisions", 6),))
    coarse = MeshSpec("sphere", (("subdivisions", 3),))
    cloth = MeshSpec("cloth", (("resolution", 320),))
    meshes = {spec: build_mesh(spec) for spec in (smooth, coarse, cloth)}

    def case(
        name: str, spec: MeshSpec, lights: tuple[Light, ...], material: Material, camera: Camera = SPHERE_CAMERA
    ) -> BenchScene:
        scene = Scene(mesh=spec, camera=camera, lights=lights, width=size, height=size, background=BACKGROUND)
        return BenchScene(name, scene, material, meshes[spec])

    iso = isotropic_material()
    return [
        case("smooth sphere", smooth, (KEY_LIGHT, FILL_LIGHT), iso),
        case("coarse sphere", coarse, (KEY_LIGHT, FILL_LIGHT), iso),
        case("cloth", cloth, (KEY_LIGHT, FILL_LIGHT), iso, CLOTH_CAMERA),
        case("grazing light", smooth, (GRAZING_LIGHT,), iso),
        case("anisotropic NDF", smooth, (KEY_LIGHT, FILL_LIGHT), anisotropic_material()),
    ]
