"""Every shader variant compiles and links as GLSL ES 3.00 in a real EGL context.

Mesa accepts `#version 300 es` and applies the ES rules (no implicit int→float, mandatory
precision), so an ES-only mistake fails here before a browser sees it.
"""

from __future__ import annotations

import itertools

import pytest
from OpenGL import GL

from ndfshade_core.render.gl_program import GLShaderError, active_attributes, link_program
from ndfshade_core.render.shaders import GL_TIERS, ShaderVariant, assemble

pytestmark = pytest.mark.gl

LOCATIONS = {"position": 0, "normal": 1, "tangent": 2, "uv": 3}


def all_variants() -> list[ShaderVariant]:
    """Every distinct variant; the light count cycles through 1..4 and the ambient / diffuse /
    specular eliminations through their 8 combinations, so each count and combination compiles;
    every third has an environment (with 1 to 64 samples, or prefiltered every second time)."""
    frames = [(False, False), (True, False), (True, True)]
    seen: dict[ShaderVariant, None] = {}
    products = itertools.product(
        GL_TIERS, [True, False], [True, False], [False, True], [False, True], frames, [False, True]
    )
    for index, (tier, shadowing, fresnel, clamp_s, vndf, (aniso, uv_tangent), texture) in enumerate(products):
        seen[
            ShaderVariant(
                tier=tier,
                num_lights=1 + index % 4,
                shadowing=shadowing,
                fresnel=fresnel,
                clamp_s=clamp_s,
                vertex_ndf_coords=vndf,
                anisotropic=aniso,
                tangent_from_uv=uv_tangent,
                diffuse_texture=texture,
                ambient=bool(index % 8 & 1),
                diffuse=bool(index % 8 & 2),
                specular=bool(index % 8 & 4),
                environment=index % 3 == 0,
                env_samples=1 + index % 64,
                env_prefiltered=index % 6 == 0,
            )
        ] = None
    return list(seen)


def test_every_variant_compiles_and_links_as_es(gl_context):
    variants = all_variants()
    assert len(variants) > 100
    for variant in variants:
        program = link_program(assemble(variant, "vertex", LOCATIONS), assemble(variant, "fragment"))
        try:
            attributes = active_attributes(program)
            # with neither diffuse nor specular (every light 0) nothing reads the normal
            unread = set() if variant.diffuse or variant.specular else {"normal"}
            assert set(attributes) == set(variant.attributes) - unread, variant
            assert all(attributes[name] == LOCATIONS[name] for name in attributes), variant
        finally:
            GL.glDeleteProgram(program)


def test_es_rules_are_enforced_by_this_compiler(gl_context):
    """Guard the guard: an int literal where ES wants a float must fail to compile here."""
    variant = ShaderVariant()
    broken = assemble(variant, "fragment").replace("vec3 colour = u_ka;", "vec3 colour = u_ka; float one = 1;")
    with pytest.raises(GLShaderError, match="fragment"):
        link_program(assemble(variant, "vertex", LOCATIONS), broken)


def test_a_bad_define_block_fails_with_the_shaders_own_message(gl_context):
    source = assemble(ShaderVariant(), "fragment").replace("#define ANISOTROPIC 1\n", "")
    with pytest.raises(GLShaderError, match="ANISOTROPIC"):
        link_program(assemble(ShaderVariant(), "vertex", LOCATIONS), source)


def test_the_browsers_straight_to_screen_fragment_compiles_as_es(gl_context):
    """The editor's view: `#define DISPLAY_OUTPUT`, a tone-map define and display.glsl before
    ndf.frag (static/shaders/README.md), for every tone map."""
    from ndfshade_core.render.display import TONE_MAPS, straight_to_screen_fragment

    for k, variant in enumerate(all_variants()[::7]):
        fragment = straight_to_screen_fragment(variant, TONE_MAPS[k % len(TONE_MAPS)])
        assert "displayEncode(colour, u_display_gain)" in fragment
        program = link_program(assemble(variant, "vertex", LOCATIONS), fragment)
        GL.glDeleteProgram(program)


def test_the_browsers_view_coordinates_fragment_compiles_as_es(gl_context):
    """Painting on the view renders view_coords.frag in place of ndf.frag (static/js/gl/sources.js),
    anisotropic variants only; it links against ndf.vert's outputs in every tier."""
    from ndfshade_core.render.shaders import read_chunk

    ndf_frag = "// ---- ndf.frag\n" + read_chunk("ndf.frag")
    coords = "// ---- view_coords.frag\n" + read_chunk("view_coords.frag")
    variants = [v for v in all_variants() if v.anisotropic]
    for variant in variants[::5] + [v for v in variants if v.vertex_ndf_coords][:4]:
        fragment = assemble(variant, "fragment").replace(ndf_frag, coords)
        assert "u_coords_light" in fragment
        program = link_program(assemble(variant, "vertex", LOCATIONS), fragment)
        GL.glDeleteProgram(program)


def test_the_tone_maps_are_display_glsls():
    import re

    from ndfshade_core.render.display import TONE_MAPS
    from ndfshade_core.render.shaders import read_chunk

    named = re.findall(r"#(?:el)?if defined\(TONE_MAP_(\w+)\)", read_chunk("display.glsl"))
    assert [name.lower() for name in dict.fromkeys(named)] == list(TONE_MAPS)
