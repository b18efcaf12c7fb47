"""Exact term elimination (`shaders.eliminate`): each dropped term leaves the GL image
bit-identical and the reference within float64 rounding, and its code is gone from the source."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.render import RenderOptions, gl, render
from ndfshade_core.render.raster import rasterize
from ndfshade_core.render.reference import shade_covered
from ndfshade_core.render.shaders import VariantSelection, assemble, full_variant, select_variant
from ndfshade_core.scene import Light

from .glsl_preprocess import expand, identifiers
from .scenes import TWO_LIGHTS, anisotropic_material, checker_png, sphere_scene

pytestmark = pytest.mark.gl

DARK = Light(vector=(0.0, 1.0, 1.0), color=(0.5, 0.2, 0.1), intensity=0.0)
BLACK = Light(type="point", vector=(2.0, -1.0, 3.0), color=(0.0, 0.0, 0.0), intensity=3.0)

# name, material fields, scene lights, the reason, identifiers the variant's source must lack
CASES = [
    ("fresnel", {"f0": (1.0, 1.0, 1.0)}, TWO_LIGHTS, "Fresnel off: f0 = 1", {"schlickFresnel", "u_f0"}),
    ("diffuse", {"kd": (0.0, 0.0, 0.0)}, TWO_LIGHTS, "diffuse off: kd = 0", {"diffuseTerm", "u_kd"}),
    (
        "diffuse with texture",
        {"kd": (0.0, 0.0, 0.0), "diffuse_texture": checker_png()},
        TWO_LIGHTS,
        "diffuse off: kd = 0 (texture unused)",
        {"diffuseTerm", "u_kd", "u_diffuse_texture"},
    ),
    ("ambient", {"ka": (0.0, 0.0, 0.0)}, TWO_LIGHTS, "ambient off: ka = 0", {"u_ka"}),
    (
        "specular",
        {"ks": (0.0, 0.0, 0.0)},
        TWO_LIGHTS,
        "specular off: ks = 0",
        {"ndfLookup", "specularFactor", "u_ks", "u_ndf", "v_specular", "u_tangent_axis"},
    ),
    ("dark lights", {}, (DARK, TWO_LIGHTS[0], BLACK), "light 3 dropped: colour × intensity = 0", set()),
    (
        "every light dark",
        {},
        (DARK, BLACK),
        "diffuse and specular off: every light is 0",
        {"diffuseTerm", "ndfLookup", "u_kd", "u_ks"},
    ),
]


def _full_selection(scene, material, options, mesh=None) -> VariantSelection:
    return VariantSelection(full_variant(scene, material, options, mesh), tuple(range(len(scene.lights))), ())


@pytest.mark.parametrize("tier", ["ndf", "vertex", "pixel"])
@pytest.mark.parametrize("name, fields, lights, reason, gone", CASES, ids=[c[0] for c in CASES])
def test_gl_image_is_bit_identical_without_the_term(monkeypatch, tier, name, fields, lights, reason, gone):
    scene = sphere_scene(48, lights=lights)
    material = anisotropic_material(**fields)
    options = RenderOptions(tier=tier)
    selection = select_variant(scene, material, options, build_mesh(scene.mesh))
    full = full_variant(scene, material, options, build_mesh(scene.mesh))
    if tier != "ndf" or name != "fresnel":  # the ndf tier has no F to drop
        assert reason in selection.reasons
        assert selection.variant != full
    eliminated = render(scene, material, options)
    monkeypatch.setattr(gl, "select_variant", _full_selection)
    kept = render(scene, material, options)
    assert kept[..., :3].max() > 0
    assert np.array_equal(eliminated, kept)
    locations = {"position": 0, "normal": 1, "tangent": 2, "uv": 3}
    for stage in ("vertex", "fragment"):
        locations = {"position": 0, "normal": 1, "tangent": 2, "uv": 3}
        source = _evaluated(assemble(selection.variant, stage, locations))
        assert not gone & source, f"{stage} still has {gone & source}"
    if tier == "pixel":  # the same names do occur where the term is evaluated
        full_source = set().union(*(_evaluated(assemble(full, s, locations)) for s in ("vertex", "fragment")))
        assert gone - {"v_specular"} <= full_source


def _evaluated(source: str) -> set[str]:
    """Identifiers of the preprocessed stage that it declares as uniforms or that `main` reaches
    through the functions it calls (model.glsl's other helpers stay defined, uncalled)."""
    code = expand(source)
    uniforms = {line.split()[2].rstrip(";").split("[")[0] for line in code.splitlines() if line.startswith("uniform ")}
    bodies = {}
    for match in re.finditer(r"^\w+\s+(\w+)\s*\([^)]*\)\s*\{", code, re.M):
        depth, end = 1, match.end()
        while depth:
            depth += {"{": 1, "}": -1}.get(code[end], 0)
            end += 1
        bodies[match.group(1)] = identifiers(code[match.end() : end])
    reached, todo = set(), ["main"]
    while todo:
        name = todo.pop()
        if name not in reached:
            reached.add(name)
            todo += [callee for callee in bodies[name] if callee in bodies]
    return uniforms | set().union(*(bodies[name] | {name} for name in reached))


def test_dropped_lights_keep_the_others_in_order():
    scene = sphere_scene(16, lights=(DARK, TWO_LIGHTS[0], BLACK, TWO_LIGHTS[1]))
    selection = select_variant(scene, anisotropic_material(), RenderOptions(tier="pixel"))
    assert selection.lights == (1, 3) and selection.variant.num_lights == 2


@pytest.mark.parametrize("name, fields, lights, reason, gone", CASES[:1] + CASES[5:6], ids=["fresnel", "lights"])
def test_reference_agrees_to_float64_rounding(name, fields, lights, reason, gone):
    """The reference evaluates every term; with F off (f0 = 1) or the dark lights removed it
    gives the same float64 image to rounding (ka, kd, ks = 0 multiply to exact zeros)."""
    scene = sphere_scene(40, lights=lights)
    material = anisotropic_material(**fields)
    mesh = build_mesh(scene.mesh)
    gbuffer = rasterize(mesh.vertices, mesh.faces, scene.camera, scene.width, scene.height)
    full = shade_covered(scene, material, RenderOptions(tier="reference"), mesh, gbuffer)  # float64
    selection = select_variant(scene, material, RenderOptions(tier="pixel"))
    reduced_scene = replace(scene, lights=tuple(scene.lights[i] for i in selection.lights))
    reduced = shade_covered(
        reduced_scene, material, RenderOptions(tier="reference", fresnel=selection.variant.fresnel), mesh, gbuffer
    )
    assert full.dtype == np.float64 and full.max() > 0
    assert np.max(np.abs(full - reduced) / np.maximum(np.abs(full), 1e-300)) <= 1e-12
