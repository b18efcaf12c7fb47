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
from dataclasses import asdict, dataclass, fields, replace
from typing import Any, Iterable, Mapping, Sequence

from ..assets import static_dir
from ..environment.sampling import check_env_samples
from ..errors import InputError
from ..material import Material
from ..mesh.data import MeshData
from ..options import RenderOptions
from ..scene import MAX_LIGHTS, Scene
from ..shading import masking_by_azimuth

SHADER_DIR = static_dir() / "shaders"
GL_TIERS = ("ndf", "vertex", "pixel")
VERSION_LINE = "#version 300 es\n"
PRECISION_BLOCK = "precision highp float;\nprecision highp int;\nprecision highp sampler2D;\n"
CHUNKS = {
    "vertex": ("variant.glsl", "interface.glsl", "model.glsl", "ndf.vert"),
    "fragment": ("variant.glsl", "interface.glsl", "model.glsl", "ndf.frag"),
}
# With ENV, the fragment stage reads the environment after the model (static/shaders/README.md).
ENVIRONMENT_CHUNKS = ("env_map.glsl", "env.glsl")
ATTRIBUTE_LOCATION_DEFINES = {
    "position": "POSITION_LOC",
    "normal": "NORMAL_LOC",
    "tangent": "TANGENT_LOC",
    "uv": "TEXCOORD_0_LOC",
}


@dataclass(frozen=True)
class ShaderVariant:
    """What one program evaluates; construction normalizes switches that cannot apply.

    tier ndf drops S, so shadowing, fresnel and clamp_s are off there; vertex_ndf_coords
    exists only in the vertex tier, and implies the tangent frame (the seed's per-vertex
    coordinates are the projected (h·t, h·b), whatever the NDF's symmetry); tangent_from_uv
    only with the tangent frame, as masking_by_azimuth (the G1 table of NDF masking by azimuth).
    Without the specular term nothing of S or p(h) is evaluated (no G, F, clamp, NDF coordinates
    or tangent frame); without the diffuse term no texture.
    The environment (ENV) needs a diffuse or specular term to light; env_samples, the number
    of NDF samples of its specular term (ENV_SAMPLES), is 0 without one of them, and 0 with
    env_prefiltered (ENV_PREFILTERED: that term as a split sum, `render/env_prefiltered.py`).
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
    ambient: bool = True
    diffuse: bool = True
    specular: bool = True
    specular_microfacet: bool = False
    ndf_masking: bool = False  # G from the NDF's G1 table instead of the V-groove (with shadowing)
    masking_by_azimuth: bool = False  # that table by polar angle and azimuth (anisotropic NDF, tangent frame)
    environment: bool = False
    env_samples: int = 0
    env_prefiltered: bool = False

    def __post_init__(self) -> None:
        if self.tier not in GL_TIERS:
            raise InputError(f"no GL shader for tier {self.tier!r} (use one of {', '.join(GL_TIERS)})", "tier")
        if not (
            isinstance(self.num_lights, int)
            and not isinstance(self.num_lights, bool)
            and 1 <= self.num_lights <= MAX_LIGHTS
        ):
            raise InputError(f"must be 1 to {MAX_LIGHTS}", "lights")
        for switch in fields(self):
            if switch.type in ("bool", bool) and not isinstance(getattr(self, switch.name), bool):
                raise InputError("must be true or false", switch.name)
        check_env_samples(self.env_samples, minimum=0)
        drop_s = self.tier == "ndf" or not self.specular
        vertex_ndf_coords = self.vertex_ndf_coords and self.tier == "vertex" and self.specular
        anisotropic = (self.anisotropic or vertex_ndf_coords) and self.specular
        normalized = {
            "shadowing": self.shadowing and not drop_s,
            "fresnel": self.fresnel and not drop_s,
            "clamp_s": self.clamp_s and not drop_s,
            "specular_microfacet": self.specular_microfacet and not drop_s,
            "ndf_masking": self.ndf_masking and self.shadowing and not drop_s,
            "masking_by_azimuth": (
                self.masking_by_azimuth and self.ndf_masking and self.shadowing and not drop_s and anisotropic
            ),
            "vertex_ndf_coords": vertex_ndf_coords,
            "anisotropic": anisotropic,
            "tangent_from_uv": self.tangent_from_uv and anisotropic,
            "diffuse_texture": self.diffuse_texture and self.diffuse,
        }
        for name, value in normalized.items():
            object.__setattr__(self, name, bool(value))
        # the environment lights only the diffuse and specular terms; its samples are the specular term's
        object.__setattr__(self, "environment", self.environment and (self.diffuse or self.specular))
        env_specular = self.environment and self.specular
        object.__setattr__(self, "env_prefiltered", self.env_prefiltered and env_specular)
        object.__setattr__(self, "env_samples", self.env_samples if env_specular and not self.env_prefiltered else 0)

    def define_block(self) -> str:
        """The `#define` lines selecting this variant, one per line, in a fixed order."""
        names = [f"TIER_{self.tier.upper()}"]
        lines = [f"#define {names[0]} 1", f"#define NUM_LIGHTS {self.num_lights}"]
        switches = [
            ("SHADOWING", self.shadowing and not self.ndf_masking),
            ("SHADOWING_NDF", self.ndf_masking),
            ("MASKING_BY_AZIMUTH", self.masking_by_azimuth),
            ("FRESNEL", self.fresnel),
            ("CLAMP_S", self.clamp_s),
            ("VERTEX_NDF_COORDS", self.vertex_ndf_coords),
            ("ANISOTROPIC", self.anisotropic),
            ("ISOTROPIC", not self.anisotropic),
            ("TANGENT_FROM_UV", self.tangent_from_uv),
            ("DIFFUSE_TEXTURE", self.diffuse_texture),
            ("NO_AMBIENT", not self.ambient),
            ("NO_DIFFUSE", not self.diffuse),
            ("NO_SPECULAR", not self.specular),
            ("SPECULAR_MICROFACET", self.specular_microfacet),
        ]
        lines += [f"#define {name} 1" for name, on in switches if on]
        lines += ["#define ENV 1"] * self.environment
        lines += [f"#define ENV_SAMPLES {self.env_samples}"] * (self.env_samples > 0)
        lines += ["#define ENV_PREFILTERED 1"] * self.env_prefiltered
        return "".join(line + "\n" for line in lines)

    @property
    def attributes(self) -> tuple[str, ...]:
        """Vertex attributes the program reads (names as in `mesh.pack_mesh`)."""
        return (
            ("position", "normal")
            + (("tangent",) if self.tangent_from_uv else ())
            + (("uv",) if self.diffuse_texture else ())
        )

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


def variant_for(
    scene: Scene, material: Material, options: RenderOptions, mesh: MeshData | None = None
) -> ShaderVariant:
    """The variant a render of `material` on `scene` (and `mesh`) needs (`select_variant`)."""
    return select_variant(scene, material, options, mesh).variant


@dataclass(frozen=True)
class VariantSelection:
    """A variant, the scene lights it evaluates (indices into `scene.lights`) and why it dropped terms."""

    variant: ShaderVariant
    lights: tuple[int, ...]
    reasons: tuple[str, ...]


def select_variant(
    scene: Scene, material: Material, options: RenderOptions, mesh: MeshData | None = None
) -> VariantSelection:
    """The variant a render needs (`full_variant`), less every term that is exactly 0 (or 1) here (`eliminate`)."""
    environment = getattr(scene, "environment", None)
    return eliminate(
        full_variant(scene, material, options, mesh),
        ka=material.ka,
        kd=material.kd,
        ks=material.ks,
        f0=material.f0,
        radiances=[light.radiance for light in scene.lights],
        environment_intensity=0.0 if environment is None else environment.intensity,
    )


def explain(
    scene: Scene, material: Material, options: RenderOptions, mesh: MeshData | None = None
) -> dict[str, list[str]]:
    """What a render evaluates, for people: the variant's defines (`TIER_PIXEL`, `NUM_LIGHTS 2`, …)
    and the reason for each term it leaves out; the reference tier evaluates every term (none)."""
    if options.tier not in GL_TIERS:
        return {"defines": [], "reasons": []}
    selection = select_variant(scene, material, options, mesh)
    defines = [line.removeprefix("#define ") for line in selection.variant.define_block().splitlines()]
    defines = [define if define.startswith("NUM_LIGHTS") else define.removesuffix(" 1") for define in defines]
    return {"defines": defines, "reasons": list(selection.reasons)}


def full_variant(
    scene: Scene, material: Material, options: RenderOptions, mesh: MeshData | None = None
) -> ShaderVariant:
    """The variant of the render's switches, every term and light kept.

    Tangents unless the material takes the isotropic shortcut (`Material.uses_isotropic_shortcut`);
    the diffuse texture path only when the material has one and the mesh has UVs (as the reference
    tier does).
    """
    terms = options.terms(material)
    has_uvs = mesh is None or mesh.uvs is not None
    return ShaderVariant(
        tier=options.tier,
        num_lights=max(1, len(scene.lights)),  # an environment alone: one placeholder light, dark (`eliminate`)
        shadowing=terms.shadowing,
        fresnel=terms.fresnel,
        clamp_s=terms.clamp_s,
        vertex_ndf_coords=options.vertex_ndf_coords,
        anisotropic=not material.uses_isotropic_shortcut(),
        tangent_from_uv=material.tangent_source == "uv",
        diffuse_texture=material.diffuse_texture is not None and has_uvs,
        specular_microfacet=terms.specular_convention == "microfacet",
        ndf_masking=terms.masking is not None,
        masking_by_azimuth=masking_by_azimuth(terms.masking),
        environment=getattr(scene, "environment", None) is not None,
        env_samples=options.env_samples,
        env_prefiltered=options.env_method == "prefiltered",
    )


def eliminate(
    full: ShaderVariant,
    *,
    ka: Sequence[float],
    kd: Sequence[float],
    ks: Sequence[float],
    f0: Sequence[float],
    radiances: Sequence[Iterable[float]],
    environment_intensity: float = 0.0,
) -> VariantSelection:
    """`full` without the terms this material and these lights make exact no-ops (docs/tiers.md "Exact eliminations").

    Each is a factor that is exactly 1 or a summand that is exactly 0 for every pixel, so the
    image does not change by a single bit: F = 1 when f0 = (1, 1, 1); kd = 0 zeroes the
    diffuse term (a texture only multiplies kd); ka = 0 the ambient term; ks = 0 the specular
    term; a light with Li = colour × intensity = 0 adds 0 to both. One light stays when all are
    0 (GLSL arrays are never empty), with diffuse and specular off unless an environment lights
    the scene; an environment of intensity 0 adds 0 and goes. The shared vectors
    (`tests/vectors/shader_variants.json`, "selections") pin the result and the reasons.
    """
    reasons: list[str] = []
    lights = tuple(i for i, li in enumerate(radiances) if any(c != 0 for c in li))
    for i in range(len(radiances)):
        if i not in lights:
            reasons.append(f"light {i + 1} dropped: colour × intensity = 0")
    environment = full.environment and environment_intensity != 0
    if full.environment and not environment:
        reasons.append("environment off: intensity = 0")
    dark = not lights and not environment
    if not lights:
        lights = (0,)
        if environment:
            reasons.append("every light is 0: the environment alone lights the scene")
    diffuse = full.diffuse and not dark and any(c != 0 for c in kd)
    specular = full.specular and not dark and any(c != 0 for c in ks)
    if full.diffuse and not diffuse and not dark:
        reasons.append("diffuse off: kd = 0" + (" (texture unused)" if full.diffuse_texture else ""))
    if full.specular and not specular and not dark:
        reasons.append("specular off: ks = 0")
    if dark:
        reasons.append("diffuse and specular off: every light is 0")
    ambient = full.ambient and any(c != 0 for c in ka)
    if full.ambient and not ambient:
        reasons.append("ambient off: ka = 0")
    fresnel = full.fresnel and any(c != 1 for c in f0)
    if specular and full.fresnel and not fresnel:
        reasons.append("Fresnel off: f0 = 1")
    if specular and not full.anisotropic:
        reasons.append("tangent frame off: isotropic NDF")
    variant = replace(
        full,
        num_lights=len(lights),
        ambient=ambient,
        diffuse=diffuse,
        specular=specular,
        fresnel=fresnel,
        environment=environment,
    )
    return VariantSelection(variant, lights, tuple(reasons))


def location_block(variant: ShaderVariant, locations: Mapping[str, int]) -> str:
    """`#define POSITION_LOC 0` … for the attributes the variant reads.

    `locations` maps attribute names (position, normal, tangent, uv) to locations.
    """
    missing = [name for name in variant.attributes if name not in locations]
    if missing:
        raise ValueError(f"no attribute location for {', '.join(missing)}")
    return "".join(
        f"#define {ATTRIBUTE_LOCATION_DEFINES[name]} {int(locations[name])}\n" for name in variant.attributes
    )


@functools.lru_cache(maxsize=None)
def read_chunk(name: str) -> str:
    """One GLSL chunk from `static/shaders/`."""
    return (SHADER_DIR / name).read_text(encoding="ascii")


def stage_chunks(variant: ShaderVariant, stage: str) -> tuple[str, ...]:
    """The chunk files of one stage: `CHUNKS[stage]`, with `ENVIRONMENT_CHUNKS` before ndf.frag when ENV."""
    chunks = CHUNKS[stage]
    if stage == "fragment" and variant.environment:
        return chunks[:-1] + ENVIRONMENT_CHUNKS + chunks[-1:]
    return chunks


def assemble(variant: ShaderVariant, stage: str, locations: Mapping[str, int] | None = None) -> str:
    """The full GLSL ES 3.00 source of one stage ("vertex" or "fragment") of a variant."""
    if stage not in CHUNKS:
        raise ValueError(f"unknown shader stage {stage!r}")
    header = VERSION_LINE + variant.define_block()
    if stage == "vertex":
        header += location_block(variant, locations or {})
    body = "".join(f"// ---- {name}\n{read_chunk(name)}" for name in stage_chunks(variant, stage))
    return header + PRECISION_BLOCK + body
