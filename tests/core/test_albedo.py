"""Directional albedo (ndfshade_core.analysis.albedo) against independent integrals and bounds."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from ndfshade_core import shading
from ndfshade_core.analysis.albedo import directional_albedo, view_direction
from ndfshade_core.errors import InputError
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material, content_id, parse_material
from ndfshade_core.ndf.presets import beckmann
from ndfshade_core.ndf.sampling import sample_bilinear

from .test_ndf_normalize import rim_only


def material(image: np.ndarray, **fields) -> Material:
    return Material(ndf_image=encode_png16(image), **fields)


@pytest.mark.parametrize("convention, expected", [("microfacet", 1.0), ("seed", 4.0 / math.pi)])
def test_normal_incidence_albedo_of_a_normalized_ndf_follows_the_convention(convention, expected):
    m = material(beckmann(64, 0.2), kd=(0.0,) * 3, shadowing=False, fresnel=False, specular_convention=convention)
    albedo = directional_albedo(m, angles_deg=[0.0])
    np.testing.assert_allclose(albedo.specular[0], expected, atol=1e-3)
    np.testing.assert_array_equal(albedo.diffuse[0], 0.0)


def hemisphere_albedo(m: Material, theta_deg: float, samples: int = 600) -> np.ndarray:
    """∫ f(l,v)(n·l) dl by midpoint quadrature over (θl, φl), through shading.radiance."""
    theta = (np.arange(samples) + 0.5) * (np.pi / 2) / samples
    phi = (np.arange(2 * samples) + 0.5) * np.pi / samples
    tt, pp = np.meshgrid(theta, phi, indexing="ij")
    l = np.stack([np.sin(tt) * np.cos(pp), np.sin(tt) * np.sin(pp), np.cos(tt)], axis=-1).reshape(-1, 3)
    n = np.broadcast_to([0.0, 0.0, 1.0], l.shape)
    t = np.broadcast_to([1.0, 0.0, 0.0], l.shape)
    b = np.broadcast_to([0.0, 1.0, 0.0], l.shape)
    v = np.broadcast_to(view_direction(theta_deg), l.shape)
    ndf = m.normalized_ndf().data
    terms = shading.Terms(shadowing=m.shadowing, fresnel=m.fresnel, specular_convention=m.specular_convention)
    lo = shading.radiance(
        n,
        t,
        b,
        v,
        [(l, np.ones(3))],
        np.zeros(3),
        np.asarray(m.kd),
        np.asarray(m.ks),
        np.asarray(m.f0),
        lambda x, y: sample_bilinear(ndf, x, y),
        terms,
    )
    weight = (np.sin(tt) * (np.pi / 2) / samples * np.pi / samples).reshape(-1)
    return np.einsum("ic,i->c", lo, weight)


@pytest.mark.parametrize("theta", [0.0, 40.0, 70.0])
def test_albedo_matches_an_integral_over_light_directions(theta):
    # every term on: V-groove G, Schlick F, diffuse; an anisotropic tinted lobe
    image = beckmann(48, 0.35, 0.2) * np.array([1.0, 0.6, 0.3])
    m = material(image, kd=(0.1, 0.2, 0.3), ks=(0.9, 0.8, 0.7), f0=(0.5, 0.3, 0.9), ndf_normalize="per-channel")
    albedo = directional_albedo(m, angles_deg=[theta])
    np.testing.assert_allclose(albedo.total[0], hemisphere_albedo(m, theta), rtol=3e-3)


def test_diffuse_albedo_is_kd():
    albedo = directional_albedo(material(beckmann(16, 0.3), kd=(0.1, 0.5, 0.9)), angles_deg=[0.0, 60.0])
    np.testing.assert_allclose(albedo.diffuse, [[0.1, 0.5, 0.9]] * 2, rtol=1e-4)


def test_energy_gain_is_reported_with_angle_and_value_and_not_for_a_passive_material():
    gaining = directional_albedo(material(beckmann(32, 0.2), kd=(0.2,) * 3, fresnel=False), angles_deg=[0.0, 30.0])
    angle, value = gaining.energy_gain()
    assert value == pytest.approx(gaining.total.max()) and value > 1.0
    assert angle in (0.0, 30.0) and gaining.to_json()["energy_gain"]["value"] == value
    passive = directional_albedo(
        material(beckmann(32, 0.2), specular_convention="microfacet"), angles_deg=[0.0, 45.0, 80.0]
    )
    assert passive.energy_gain() is None and passive.to_json()["energy_gain"] is None


def single_texel(size: int) -> np.ndarray:
    image = np.zeros((size, size, 3))
    image[size // 2, size // 2] = 1.0
    return image


@pytest.mark.parametrize("make", [lambda: single_texel(512), lambda: rim_only(64)], ids=["single-texel", "rim-only"])
@pytest.mark.parametrize("convention", ["seed", "microfacet"])
@pytest.mark.parametrize("shadowing", [True, False])
def test_albedo_stays_finite_at_grazing_angles_and_extreme_ndfs(make, convention, shadowing):
    m = material(make(), shadowing=shadowing, specular_convention=convention)
    albedo = directional_albedo(m, angles_deg=[0.0, 60.0, 85.0, 89.0, 89.99])
    assert np.all(np.isfinite(albedo.total)) and np.all(albedo.total >= 0.0)


def test_specular_convention_field_is_validated_named_and_left_out_at_its_default():
    seed = material(beckmann(8, 0.4))
    document = seed.to_json()
    assert "specular_convention" not in document
    microfacet = parse_material(document | {"specular_convention": "microfacet"})
    assert microfacet.specular_convention == "microfacet"
    assert microfacet.to_json()["specular_convention"] == "microfacet"
    assert content_id(parse_material(document)) == content_id(seed) != content_id(microfacet)
    with pytest.raises(InputError) as error:
        parse_material(document | {"specular_convention": "walter"})
    assert error.value.field == "specular_convention"


def test_cli_albedo_prints_both_conventions_and_warns(tmp_path, capsys):
    from ndfshade_core.cli import main

    (tmp_path / "ndf.png").write_bytes(encode_png16(beckmann(32, 0.2)))
    path = tmp_path / "m.json"
    path.write_text(
        '{"format": "ndfshade.material/1", "ndf": {"image": "ndf.png"}, "kd": [0, 0, 0], '
        '"ks": [1, 1, 1], "fresnel": false, "shadowing": false}'
    )
    assert main(["albedo", str(path), "--angles", "0", "--json"]) == 0
    seed = json.loads(capsys.readouterr().out)
    assert seed["specular"][0][0] == pytest.approx(4 / math.pi, abs=1e-3) and seed["energy_gain"]["angle_deg"] == 0
    assert main(["albedo", str(path), "--angles", "0", "--convention", "microfacet"]) == 0
    out = capsys.readouterr().out
    assert "microfacet" in out and "1.0000" in out
    assert main(["albedo", str(path), "--angles", "0,91"]) == 2
    assert "--angles" in capsys.readouterr().err
