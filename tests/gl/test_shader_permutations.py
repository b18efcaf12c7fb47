"""A variant's program holds the code of exactly the terms it uses (static/shaders/README.md).

Two views of the same fact: the preprocessed source (what the GLSL compiler sees) lacks
the functions and inputs of unused terms, and the linked program reports no such active
attribute or uniform.
"""

from __future__ import annotations

import pytest
from OpenGL import GL

from ndfshade_core.render.gl_program import active_attributes, active_uniforms, link_program
from ndfshade_core.render.shaders import ShaderVariant, assemble

from .glsl_preprocess import expand, identifiers

pytestmark = pytest.mark.gl

LOCATIONS = {"position": 0, "normal": 1, "tangent": 2, "uv": 3}


def program_identifiers(variant: ShaderVariant) -> set[str]:
    """Identifiers of both stages after preprocessing."""
    return identifiers(expand(assemble(variant, "vertex", LOCATIONS))) | identifiers(
        expand(assemble(variant, "fragment"))
    )


def linked_interface(variant: ShaderVariant) -> tuple[set[str], set[str]]:
    """(active attributes, active uniform names without array suffixes) of the program."""
    program = link_program(assemble(variant, "vertex", LOCATIONS), assemble(variant, "fragment"))
    try:
        return set(active_attributes(program)), {name.split("[")[0] for name in active_uniforms(program)}
    finally:
        GL.glDeleteProgram(program)


FULL = ShaderVariant(
    tier="pixel", shadowing=True, fresnel=True, clamp_s=True, tangent_from_uv=True, diffuse_texture=True
)


def test_the_full_variant_has_every_term():
    names = program_identifiers(FULL)
    assert {
        "vgrooveShadowing",
        "schlickFresnel",
        "sFactor",
        "u_f0",
        "axisTangent",
        "tangentOrAxis",
        "tangent",
        "uv",
        "u_diffuse_texture",
        "ndfCoords",
        "clamp",
    } <= names


@pytest.mark.parametrize(
    "change, absent",
    [
        ({"fresnel": False}, {"schlickFresnel", "u_f0"}),
        ({"shadowing": False}, {"vgrooveShadowing"}),
        ({"tier": "ndf"}, {"sFactor", "schlickFresnel", "vgrooveShadowing", "u_f0", "v_specular"}),
        (
            {"anisotropic": False},
            {"tangent", "v_tangent", "axisTangent", "tangentOrAxis", "u_tangent_axis", "ndfCoords"},
        ),
        ({"tangent_from_uv": False}, {"tangent", "v_tangent", "tangentOrAxis"}),
        ({"diffuse_texture": False}, {"uv", "v_uv", "u_diffuse_texture"}),
        ({"tier": "vertex", "vertex_ndf_coords": True}, {"v_tangent", "ndfCoordsIsotropic"}),
    ],
)
def test_switching_a_term_off_removes_its_code(change, absent):
    variant = ShaderVariant(**{**FULL.to_json(), **change})
    assert not absent & program_identifiers(variant)


ENVIRONMENT_NAMES = {
    "envShade",
    "envRadiance",
    "envTexcoord",
    "u_env",
    "u_env_irradiance",
    "u_env_sparse",
    "u_env_samples",
    "envFrame",
}


def test_no_environment_means_no_environment_code():
    assert not ENVIRONMENT_NAMES & program_identifiers(FULL)
    assert not ENVIRONMENT_NAMES & program_identifiers(ShaderVariant(environment=False, env_samples=64))


def test_the_environment_brings_its_code_and_samples_only_with_a_specular_term():
    with_samples = program_identifiers(ShaderVariant(environment=True, env_samples=16))
    assert {"envShade", "envRadiance", "u_env", "u_env_irradiance", "u_env_sparse", "u_env_samples"} <= with_samples
    isotropic = program_identifiers(ShaderVariant(environment=True, env_samples=16, anisotropic=False))
    assert "envFrame" in isotropic and "envFrame" not in with_samples
    diffuse_only = program_identifiers(ShaderVariant(environment=True, env_samples=16, specular=False))
    assert {"envShade", "u_env_irradiance"} <= diffuse_only
    assert not {"u_env_samples", "u_env_texel_solid_angle", "envFrame"} & diffuse_only


def test_prefiltered_reads_its_map_and_table_instead_of_samples():
    prefiltered = program_identifiers(ShaderVariant(environment=True, env_samples=16, env_prefiltered=True))
    assert {
        "envShade",
        "u_env_prefiltered",
        "u_env_directional",
        "envDirectionalCoords",
        "envPrefilteredMean",
    } <= prefiltered
    assert not {"u_env_samples", "u_env_texel_solid_angle"} & prefiltered
    assert "u_env_prefiltered" not in program_identifiers(ShaderVariant(environment=True, env_samples=16))


def test_clamp_s_off_removes_the_clamp():
    source = expand(assemble(ShaderVariant(clamp_s=False), "fragment"))
    assert "clamp(s," not in source.replace(" ", "")
    assert "clamp(s," in expand(assemble(ShaderVariant(clamp_s=True), "fragment")).replace(" ", "")


def test_per_pixel_tiers_have_no_per_vertex_varyings():
    assert not {"v_specular", "v_ndf_coords"} & program_identifiers(ShaderVariant(tier="pixel"))
    assert "v_ndf_coords" not in program_identifiers(ShaderVariant(tier="vertex"))


def test_linked_programs_agree(gl_context):
    attributes, uniforms = linked_interface(FULL)
    assert attributes == {"position", "normal", "tangent", "uv"}
    assert {"u_f0", "u_tangent_axis", "u_diffuse_texture"} <= uniforms
    attributes, uniforms = linked_interface(ShaderVariant(fresnel=False, anisotropic=False))
    assert attributes == {"position", "normal"}
    assert not {"u_f0", "u_tangent_axis", "u_diffuse_texture"} & uniforms


def test_ndf_masking_brings_only_its_own_table(gl_context):
    """Isotropic NDFs keep the 91-angle uniform; only an anisotropic NDF's table by azimuth brings the
    texture, the azimuth and (in the vertex tier) the per-vertex tangent frame."""
    by_theta = ShaderVariant(ndf_masking=True, anisotropic=False)
    by_azimuth = ShaderVariant(tier="vertex", ndf_masking=True, masking_by_azimuth=True)
    table_code = {"u_g1_table", "ndfMaskingByAzimuth", "maskingAzimuth"}
    assert {"u_g1", "ndfMasking"} <= program_identifiers(by_theta) and not table_code & program_identifiers(by_theta)
    assert table_code <= program_identifiers(by_azimuth) and not {"u_g1", "ndfMasking"} & program_identifiers(
        by_azimuth
    )
    assert "u_g1_table" in linked_interface(by_azimuth)[1] and "u_g1" in linked_interface(by_theta)[1]
    # the tangent frame alone (VERTEX_NDF_COORDS on an isotropic NDF) keeps the table by θ
    assert not table_code & program_identifiers(ShaderVariant(tier="vertex", ndf_masking=True, vertex_ndf_coords=True))
