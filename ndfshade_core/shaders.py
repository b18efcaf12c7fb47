"""Shader variants (static/shaders/README.md, "The define block") and GLSL source assembly.

A `ShaderVariant` says which terms, lights and attributes a render needs; its
`define_block()` is the only thing that differs between the programs compiled from the one
GLSL source in `static/shaders/`. A program's source is

    #version 300 es
    <variant define block>           (this module; the browser's JS must emit the same text)
    <attribute location block>       (vertex stage only; each platform picks its locations)
    precision highp float; ...
    variant.glsl interface.glsl model.glsl ndf.vert | ndf.frag

`tests/vectors/shader_variants.json` pins variant → define block for both implementations.
"""

from __future__ import annotations

import functools
import threading
from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING, Any, Mapping

from .assets import static_dir
from .errors import InputError
from .scene import MAX_LIGHTS

if TYPE_CHECKING:
    from .material import Material
    from .mesh.data import MeshData
    from .options import RenderOptions
    from .scene import Scene

SHADER_DIR = static_dir() / "shaders"
GL_TIERS = ("ndf", "vertex", "pixel")
VERSION_LINE = "#version 300 es\n"
PRECISION_BLOCK = "precision highp float;\nprecision highp int;\nprecision highp sampler2D;\n"
CHUNKS = {
    "vertex": ("variant.glsl", "interface.glsl", "model.glsl", "ndf.vert"),
    "fragment": ("variant.glsl", "interface.glsl", "model.glsl", "ndf.frag"),
}
ATTRIBUTE_LOCATION_DEFINES = {"position": "POSITION_LOC", "normal": "NORMAL_LOC",
                              "tangent": "TANGENT_LOC", "uv": "TEXCOORD_0_LOC"}


@dataclass(frozen=True)
class ShaderVariant:
    """What one program evaluates; construction normalizes switches that cannot apply.

    tier ndf drops S, so shadowing, fresnel and clamp_s are off there; vertex_ndf_coords
    exists only in the vertex tier, and implies the tangent frame (the seed's per-vertex
    coordinates are the projected (h·t, h·b), whatever the NDF's symmetry); tangent_from_uv
    only with the tangent frame.
    """

    tier: str = "pixel"
    num_lights: int = 1
    shadowing: bool = True
    fresnel: bool = True
    clamp_s: bool = False
    vertex_ndf_coords: bool = False
    anisotropic: bool = True
    tangent_from_uv: bool = False
    diffuse_texture: bool = False
    specular_microfacet: bool = False

    def __post_init__(self) -> None:
        if self.tier not in GL_TIERS:
            raise InputError(f"no GL shader for tier {self.tier!r} (use one of {', '.join(GL_TIERS)})", "tier")
        if not (isinstance(self.num_lights, int) and not isinstance(self.num_lights, bool)
                and 1 <= self.num_lights <= MAX_LIGHTS):
            raise InputError(f"must be 1 to {MAX_LIGHTS}", "lights")
        for switch in fields(self):
            if switch.type in ("bool", bool) and not isinstance(getattr(self, switch.name), bool):
                raise InputError("must be true or false", switch.name)
        drop_s = self.tier == "ndf"
        vertex_ndf_coords = self.vertex_ndf_coords and self.tier == "vertex"
        anisotropic = self.anisotropic or vertex_ndf_coords
        normalized = {
            "shadowing": self.shadowing and not drop_s,
            "fresnel": self.fresnel and not drop_s,
            "clamp_s": self.clamp_s and not drop_s,
            "specular_microfacet": self.specular_microfacet and not drop_s,
            "vertex_ndf_coords": vertex_ndf_coords,
            "anisotropic": anisotropic,
            "tangent_from_uv": self.tangent_from_uv and anisotropic,
        }
        for name, value in normalized.items():
            object.__setattr__(self, name, bool(value))

    def define_block(self) -> str:
        """The `#define` lines selecting this variant, one per line, in a fixed order."""
        names = [f"TIER_{self.tier.upper()}"]
        lines = [f"#define {names[0]} 1", f"#define NUM_LIGHTS {self.num_lights}"]
        switches = [("SHADOWING", self.shadowing), ("FRESNEL", self.fresnel), ("CLAMP_S", self.clamp_s),
                    ("VERTEX_NDF_COORDS", self.vertex_ndf_coords),
                    ("ANISOTROPIC", self.anisotropic), ("ISOTROPIC", not self.anisotropic),
                    ("TANGENT_FROM_UV", self.tangent_from_uv), ("DIFFUSE_TEXTURE", self.diffuse_texture),
                    ("SPECULAR_MICROFACET", self.specular_microfacet)]
        lines += [f"#define {name} 1" for name, on in switches if on]
        return "".join(line + "\n" for line in lines)

    @property
    def attributes(self) -> tuple[str, ...]:
        """Vertex attributes the program reads (names as in `mesh.pack_mesh`)."""
        return (("position", "normal") + (("tangent",) if self.tangent_from_uv else ())
                + (("uv",) if self.diffuse_texture else ()))

    def to_json(self) -> dict[str, Any]:
        """The variant as a JSON object (the keys of the shared test vectors)."""
        return asdict(self)

    @classmethod
    def from_json(cls, obj: Mapping[str, Any]) -> "ShaderVariant":
        """A variant from a JSON object with any subset of the fields."""
        known = {f.name for f in fields(cls)}
        unknown = set(obj) - known
        if unknown:
            raise InputError(f"unknown shader variant fields {sorted(unknown)}", "variant")
        return cls(**obj)


def variant_for(scene: "Scene", material: "Material", options: "RenderOptions",
                mesh: "MeshData | None" = None) -> ShaderVariant:
    """The variant a render of `material` on `scene` (and `mesh`) needs.

    Tangents for an anisotropic NDF (`ndf.symmetry.is_isotropic`) and for a material whose
    `ndf.isotropy` is "anisotropic"; the diffuse texture
    path only when the material has one and the mesh has UVs (as the reference tier does).
    """
    terms = options.terms(material)
    has_uvs = mesh is None or mesh.uvs is not None
    return ShaderVariant(
        tier=options.tier,
        num_lights=len(scene.lights),
        shadowing=terms.shadowing,
        fresnel=terms.fresnel,
        clamp_s=terms.clamp_s,
        vertex_ndf_coords=options.vertex_ndf_coords,
        anisotropic=material.ndf_isotropy == "anisotropic" or not ndf_is_isotropic(material),
        tangent_from_uv=material.tangent_source == "uv",
        diffuse_texture=material.diffuse_texture is not None and has_uvs,
        specular_microfacet=terms.specular_convention == "microfacet",
    )


def ndf_is_isotropic(material: "Material") -> bool:
    """Whether the material's normalized NDF allows the isotropic shortcut (cached per NDF)."""
    key = (material.ndf_image, material.ndf_encoding, material.ndf_normalize)
    with _ISOTROPY_LOCK:
        known = _ISOTROPY.get(key)
    if known is None:
        from .ndf.symmetry import is_isotropic

        known = is_isotropic(material.normalized_ndf().data)
        with _ISOTROPY_LOCK:
            if len(_ISOTROPY) >= _ISOTROPY_CACHE_SIZE:
                del _ISOTROPY[next(iter(_ISOTROPY))]
            _ISOTROPY[key] = known
    return known


_ISOTROPY: dict[tuple[bytes, str, str], bool] = {}
_ISOTROPY_CACHE_SIZE = 64
_ISOTROPY_LOCK = threading.Lock()


def location_block(variant: ShaderVariant, locations: Mapping[str, int]) -> str:
    """`#define POSITION_LOC 0` … for the attributes the variant reads.

    `locations` maps attribute names (position, normal, tangent, uv) to locations.
    """
    missing = [name for name in variant.attributes if name not in locations]
    if missing:
        raise ValueError(f"no attribute location for {', '.join(missing)}")
    return "".join(f"#define {ATTRIBUTE_LOCATION_DEFINES[name]} {int(locations[name])}\n"
                   for name in variant.attributes)


@functools.lru_cache(maxsize=None)
def read_chunk(name: str) -> str:
    """One GLSL chunk from `static/shaders/`."""
    return (SHADER_DIR / name).read_text(encoding="ascii")


def assemble(variant: ShaderVariant, stage: str, locations: Mapping[str, int] | None = None) -> str:
    """The full GLSL ES 3.00 source of one stage ("vertex" or "fragment") of a variant."""
    if stage not in CHUNKS:
        raise ValueError(f"unknown shader stage {stage!r}")
    header = VERSION_LINE + variant.define_block()
    if stage == "vertex":
        header += location_block(variant, locations or {})
    body = "".join(f"// ---- {name}\n{read_chunk(name)}" for name in CHUNKS[stage])
    return header + PRECISION_BLOCK + body
