"""The shared shader-variant vectors: variant description → exact `#define` block.

`tests/vectors/shader_variants.json` is written by this module from `ndfshade_core.render.shaders`
(`python tests/gl/test_shader_variants.py --write` after a deliberate change); the
browser's JS assembler is checked against the same file by its node test.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.render.shaders import (
    ATTRIBUTE_LOCATION_DEFINES,
    CHUNKS,
    ENVIRONMENT_CHUNKS,
    PRECISION_BLOCK,
    VERSION_LINE,
    ShaderVariant,
    assemble,
    eliminate,
)

VECTOR_FILE = Path(__file__).resolve().parents[1] / "vectors" / "shader_variants.json"

# Inputs as a caller would describe them (partial, some with switches that cannot apply).
CASE_INPUTS = [
    {},
    {"tier": "pixel", "num_lights": 4},
    {"tier": "pixel", "shadowing": False},
    {"tier": "pixel", "fresnel": False},
    {"tier": "pixel", "shadowing": False, "fresnel": False, "clamp_s": True},
    {"tier": "pixel", "anisotropic": False},
    {"tier": "pixel", "anisotropic": False, "tangent_from_uv": True},
    {"tier": "pixel", "tangent_from_uv": True, "diffuse_texture": True, "num_lights": 2},
    {"tier": "pixel", "vertex_ndf_coords": True},
    {"tier": "vertex"},
    {"tier": "vertex", "num_lights": 3, "clamp_s": True},
    {"tier": "vertex", "vertex_ndf_coords": True},
    {"tier": "vertex", "vertex_ndf_coords": True, "anisotropic": False},
    {"tier": "vertex", "vertex_ndf_coords": True, "tangent_from_uv": True, "diffuse_texture": True},
    {"tier": "vertex", "fresnel": False, "anisotropic": False, "diffuse_texture": True},
    {"tier": "ndf"},
    {"tier": "ndf", "shadowing": True, "fresnel": True, "clamp_s": True, "vertex_ndf_coords": True},
    {"tier": "ndf", "anisotropic": False, "num_lights": 2},
    {"tier": "ndf", "tangent_from_uv": True, "diffuse_texture": True},
    {"tier": "pixel", "ambient": False, "diffuse": False, "diffuse_texture": True},
    {"tier": "vertex", "specular": False, "vertex_ndf_coords": True, "tangent_from_uv": True, "clamp_s": True},
    {"tier": "pixel", "ndf_masking": True},
    {"tier": "vertex", "ndf_masking": True, "fresnel": False},
    {"tier": "pixel", "ndf_masking": True, "shadowing": False},
    {"tier": "ndf", "ndf_masking": True},
    {"tier": "pixel", "ndf_masking": True, "masking_by_azimuth": True},
    {"tier": "vertex", "ndf_masking": True, "masking_by_azimuth": True, "tangent_from_uv": True},
    {"tier": "pixel", "ndf_masking": True, "masking_by_azimuth": True, "anisotropic": False},
    {"tier": "vertex", "masking_by_azimuth": True, "environment": True, "env_samples": 16},
    {"tier": "pixel", "ndf_masking": True, "masking_by_azimuth": True, "environment": True, "env_samples": 16},
    {"tier": "ndf", "specular": False, "diffuse": False, "ambient": False, "num_lights": 3},
    {"tier": "pixel", "specular_microfacet": True},
    {"tier": "vertex", "specular_microfacet": True, "num_lights": 2},
    {"tier": "ndf", "specular_microfacet": True},
    {"tier": "pixel", "environment": True, "env_samples": 64},
    {"tier": "vertex", "environment": True, "env_samples": 16, "vertex_ndf_coords": True, "tangent_from_uv": True},
    {"tier": "ndf", "environment": True, "env_samples": 256, "anisotropic": False, "num_lights": 2},
    {"tier": "pixel", "environment": True, "env_samples": 64, "specular": False},
    {"tier": "pixel", "environment": True, "env_samples": 64, "specular": False, "diffuse": False},
    {"tier": "pixel", "environment": False, "env_samples": 64},
    {"tier": "pixel", "environment": True, "env_samples": 64, "env_prefiltered": True},
    {"tier": "ndf", "environment": True, "env_prefiltered": True, "anisotropic": False},
    {"tier": "vertex", "environment": True, "env_samples": 16, "env_prefiltered": True, "specular": False},
    {"tier": "pixel", "environment": False, "env_prefiltered": True},
]

# Exact eliminations (`shaders.eliminate`): the full variant, the material's numbers and the
# lights' radiance Li → the variant, the lights kept and the reasons, in both languages.
_BASE = {"ka": [0.01, 0.01, 0.02], "kd": [0.3, 0.2, 0.1], "ks": [1, 1, 1], "f0": [0.9, 0.6, 0.04]}
SELECTION_INPUTS = [
    {"full": {}, **_BASE, "radiances": [[2, 2, 2]]},
    {"full": {}, **_BASE, "f0": [1, 1, 1], "radiances": [[2, 2, 2]]},
    {"full": {"tier": "ndf"}, **_BASE, "f0": [1, 1, 1], "radiances": [[2, 2, 2]]},
    {"full": {"fresnel": False}, **_BASE, "f0": [1, 1, 1], "radiances": [[2, 2, 2]]},
    {"full": {"diffuse_texture": True}, **_BASE, "kd": [0, 0, 0], "radiances": [[1, 0, 0]]},
    {"full": {"tier": "vertex"}, **_BASE, "kd": [0, 0, 0], "ka": [0, 0, 0], "radiances": [[1, 1, 1]]},
    {
        "full": {"tier": "vertex", "vertex_ndf_coords": True, "tangent_from_uv": True},
        **_BASE,
        "ks": [0, 0, 0],
        "radiances": [[1, 1, 1], [0.5, 0.5, 0.5]],
    },
    {"full": {"anisotropic": False}, **_BASE, "radiances": [[0, 0, 0], [1, 1, 1], [0, 0, 0], [0.2, 0, 0.1]]},
    {"full": {"num_lights": 2, "diffuse_texture": True}, **_BASE, "radiances": [[0, 0, 0], [0, 0, 0]]},
    {
        "full": {"tier": "pixel"},
        "ka": [0, 0, 0],
        "kd": [0, 0, 0],
        "ks": [0, 0, 0],
        "f0": [1, 1, 1],
        "radiances": [[1, 1, 1]],
    },
    {"full": {"environment": True, "env_samples": 32}, **_BASE, "radiances": [[0, 0, 0]], "environment_intensity": 1.5},
    {"full": {"environment": True, "env_samples": 32}, **_BASE, "radiances": [[1, 1, 1]], "environment_intensity": 0},
    {"full": {"environment": True, "env_samples": 32}, **_BASE, "radiances": [[0, 0, 0]], "environment_intensity": 0},
    {
        "full": {"environment": True, "env_samples": 8},
        **_BASE,
        "ks": [0, 0, 0],
        "radiances": [[2, 2, 2]],
        "environment_intensity": 1,
    },
    # nearly but not exactly off: nothing may go (a rule of "close enough" is not exact)
    {"full": {}, **_BASE, "f0": [0.99, 0.99, 0.99], "radiances": [[2, 2, 2]]},
    {"full": {}, **_BASE, "f0": [1, 1, 0.999999], "radiances": [[2, 2, 2]]},
    {
        "full": {"environment": True, "env_samples": 8},
        "ka": [1e-6, 0, 0],
        "kd": [0, 1e-6, 0],
        "ks": [0, 0, 1e-6],
        "f0": [0.9, 0.6, 0.04],
        "radiances": [[1e-6, 0, 0], [0, 0, 1e-9]],
        "environment_intensity": 1e-6,
    },
]


def build_vectors() -> dict:
    """The vector file's content, computed from the Python assembler."""
    cases = []
    for given in CASE_INPUTS:
        variant = ShaderVariant.from_json(given)
        cases.append(
            {
                "input": given,
                "variant": variant.to_json(),
                "defines": variant.define_block(),
                "attributes": list(variant.attributes),
            }
        )
    selections = []
    for given in SELECTION_INPUTS:
        full = ShaderVariant.from_json({**given["full"], "num_lights": len(given["radiances"])})
        chosen = eliminate(
            full,
            ka=given["ka"],
            kd=given["kd"],
            ks=given["ks"],
            f0=given["f0"],
            radiances=given["radiances"],
            environment_intensity=given.get("environment_intensity", 0),
        )
        selections.append(
            {
                "input": given,
                "variant": chosen.variant.to_json(),
                "defines": chosen.variant.define_block(),
                "lights": list(chosen.lights),
                "reasons": list(chosen.reasons),
            }
        )
    return {
        "format": "ndfshade.shader-variants/1",
        "assembly": {
            "version_line": VERSION_LINE,
            "precision_block": PRECISION_BLOCK,
            "chunks": {stage: list(names) for stage, names in CHUNKS.items()},
            "environment_chunks": list(ENVIRONMENT_CHUNKS),
            "attribute_location_defines": ATTRIBUTE_LOCATION_DEFINES,
            "chunk_separator": "// ---- {name}\n",
        },
        "cases": cases,
        "selections": selections,
    }


def test_vector_file_matches_the_python_assembler():
    assert json.loads(VECTOR_FILE.read_text(encoding="utf-8")) == build_vectors()


def test_define_block_text_is_exact():
    variant = ShaderVariant(tier="vertex", num_lights=2, fresnel=False, vertex_ndf_coords=True, tangent_from_uv=True)
    assert variant.define_block() == (
        "#define TIER_VERTEX 1\n#define NUM_LIGHTS 2\n#define SHADOWING 1\n"
        "#define VERTEX_NDF_COORDS 1\n#define ANISOTROPIC 1\n#define TANGENT_FROM_UV 1\n"
    )
    assert variant.attributes == ("position", "normal", "tangent")


def test_switches_that_cannot_apply_are_normalized_away():
    ndf = ShaderVariant(tier="ndf", shadowing=True, fresnel=True, clamp_s=True, vertex_ndf_coords=True)
    assert (ndf.shadowing, ndf.fresnel, ndf.clamp_s, ndf.vertex_ndf_coords) == (False, False, False, False)
    assert ShaderVariant(tier="pixel", vertex_ndf_coords=True).vertex_ndf_coords is False
    isotropic = ShaderVariant(anisotropic=False, tangent_from_uv=True)
    assert isotropic.tangent_from_uv is False and "tangent" not in isotropic.attributes
    # the seed's per-vertex coordinates are (h·t, h·b): they bring the tangent frame along
    assert ShaderVariant(tier="vertex", vertex_ndf_coords=True, anisotropic=False).anisotropic is True
    assert ShaderVariant(tier="ndf", shadowing=True) == ShaderVariant(tier="ndf", shadowing=False)
    # without the specular term nothing of S or p(h) remains; without diffuse, no texture
    bare = ShaderVariant(tier="vertex", specular=False, vertex_ndf_coords=True, tangent_from_uv=True)
    assert (bare.shadowing, bare.fresnel, bare.vertex_ndf_coords, bare.anisotropic, bare.tangent_from_uv) == (
        False,
    ) * 5
    assert ShaderVariant(diffuse=False, diffuse_texture=True).attributes == ("position", "normal")


def test_selections_cover_every_elimination_and_reason():
    reasons = {reason.split(":")[0] for case in build_vectors()["selections"] for reason in case["reasons"]}
    assert {
        "Fresnel off",
        "diffuse off",
        "ambient off",
        "specular off",
        "light 1 dropped",
        "diffuse and specular off",
        "tangent frame off",
    } <= reasons


@pytest.mark.parametrize(
    "fields, field",
    [
        ({"tier": "reference"}, "tier"),
        ({"num_lights": 0}, "lights"),
        ({"num_lights": 5}, "lights"),
        ({"colour": 1}, "variant"),
        ({"fresnel": "yes"}, "fresnel"),
        ({"num_lights": True}, "lights"),
    ],
)
def test_bad_variants_are_refused_naming_the_field(fields, field):
    with pytest.raises(InputError) as caught:
        ShaderVariant.from_json(fields)
    assert caught.value.field == field


def test_program_source_order_is_version_defines_locations_precision_chunks():
    variant = ShaderVariant(diffuse_texture=True)
    source = assemble(variant, "vertex", {"position": 0, "normal": 1, "uv": 5})
    lines = source.splitlines()
    assert lines[0] == "#version 300 es"
    defines_end = 1 + len(variant.define_block().splitlines())
    assert "\n".join(lines[1:defines_end]) + "\n" == variant.define_block()
    assert lines[defines_end : defines_end + 3] == [
        "#define POSITION_LOC 0",
        "#define NORMAL_LOC 1",
        "#define TEXCOORD_0_LOC 5",
    ]
    assert lines[defines_end + 3] == "precision highp float;"
    assert "#define POSITION_LOC" not in assemble(variant, "fragment")
    with pytest.raises(ValueError, match="uv"):
        assemble(variant, "vertex", {"position": 0, "normal": 1})


def test_glsl_files_are_ascii_for_webgl():
    from ndfshade_core.render.shaders import SHADER_DIR

    for path in sorted(SHADER_DIR.iterdir()):
        if path.suffix in (".glsl", ".vert", ".frag"):
            path.read_bytes().decode("ascii")  # WebGL refuses non-ASCII shader source


if __name__ == "__main__":
    if sys.argv[1:] == ["--write"]:
        VECTOR_FILE.write_text(json.dumps(build_vectors(), indent=1) + "\n", encoding="utf-8")
        print(f"wrote {VECTOR_FILE}")
    else:
        print(__doc__)
