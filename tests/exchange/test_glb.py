"""glTF export and import in the core: the round trip restores the material exactly, the file
holds the mesh as the renderers see it, and the PBR approximation follows KHR_materials_anisotropy."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pygltflib
import pytest
from PIL import Image

from ndfshade_core.analysis.fit import Fit, analytic_ndf, fitted_bitmap
from ndfshade_core.errors import InputError
from ndfshade_core.exchange.glb import read_glb, vertex_tangents, write_glb
from ndfshade_core.material import canonical_json, load_material
from ndfshade_core.mesh.builtin import sphere
from ndfshade_core.mesh.data import MeshData
from ndfshade_core.ndf import presets

from .helpers import EXAMPLES, material_from_ndf

SMALL_SPHERE = sphere(3)


def accessor(gltf: pygltflib.GLTF2, index: int, columns: int) -> np.ndarray:
    view = gltf.bufferViews[gltf.accessors[index].bufferView]
    data = gltf.binary_blob()[view.byteOffset : view.byteOffset + view.byteLength]
    dtype = "<u4" if gltf.accessors[index].componentType == pygltflib.UNSIGNED_INT else "<f4"
    return np.frombuffer(data, dtype=dtype).reshape(-1, columns)


def jpeg_bytes() -> bytes:
    out = io.BytesIO()
    Image.fromarray(np.arange(48, dtype=np.uint8).reshape(4, 4, 3) * 5).save(out, "JPEG")
    return out.getvalue()


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.parent.name)
def test_round_trip_restores_the_example_exactly(path) -> None:
    material = load_material(path)
    restored = read_glb(write_glb(material, SMALL_SPHERE))
    assert canonical_json(restored.to_json()) == canonical_json(material.to_json())
    assert restored.content_id() == material.content_id()


def test_round_trip_keeps_a_jpeg_texture_and_the_optional_fields() -> None:
    material = material_from_ndf(
        presets.silk(64),
        diffuse_texture=jpeg_bytes(),
        specular_convention="microfacet",
        ndf_isotropy="anisotropic",
        tangent_source="uv",
        name="jpeg ünïcode",
    )
    data = write_glb(material, SMALL_SPHERE)
    restored = read_glb(data)
    assert canonical_json(restored.to_json()) == canonical_json(material.to_json())
    gltf = pygltflib.GLTF2.load_from_bytes(data)
    texture = gltf.materials[0].pbrMetallicRoughness.baseColorTexture
    assert gltf.images[gltf.textures[texture.index].source].mimeType == "image/jpeg"


def test_mesh_attributes_are_the_renderers() -> None:
    material = load_material(EXAMPLES[0])
    gltf = pygltflib.GLTF2.load_from_bytes(write_glb(material, SMALL_SPHERE))
    attributes = gltf.meshes[0].primitives[0].attributes
    positions = accessor(gltf, attributes.POSITION, 3)
    normals = accessor(gltf, attributes.NORMAL, 3)
    tangents = accessor(gltf, attributes.TANGENT, 4)
    uvs = accessor(gltf, attributes.TEXCOORD_0, 2)
    faces = accessor(gltf, gltf.meshes[0].primitives[0].indices, 1).reshape(-1, 3)
    np.testing.assert_allclose(positions, SMALL_SPHERE.vertices, atol=1e-6)
    np.testing.assert_allclose(normals, SMALL_SPHERE.normals, atol=1e-6)
    np.testing.assert_array_equal(faces, SMALL_SPHERE.faces)
    np.testing.assert_allclose(tangents[:, :3], vertex_tangents(material, SMALL_SPHERE), atol=1e-6)
    assert np.all(tangents[:, 3] == 1.0)  # glTF's bitangent cross(n, t)·w is ndfshade's b = n × t
    np.testing.assert_allclose(uvs[:, 1], 1.0 - SMALL_SPHERE.uvs[:, 1], atol=1e-6)  # glTF's v runs down
    assert gltf.accessors[attributes.POSITION].min == pytest.approx(positions.min(axis=0).tolist())


def spec_ggx(x: np.ndarray, y: np.ndarray, roughness: float, strength: float, rotation: float) -> np.ndarray:
    """D of KHR_materials_anisotropy's reference implementation at (h·t, h·b), n = z."""
    alpha = roughness * roughness
    at, ab = alpha + (1.0 - alpha) * strength * strength, alpha
    c, s = math.cos(rotation), math.sin(rotation)
    t_dot_h, b_dot_h = c * x + s * y, -s * x + c * y  # anisotropicB = cross(n, anisotropicT)
    n_dot_h = np.sqrt(1.0 - x * x - y * y)
    a2 = at * ab
    f2 = (ab * t_dot_h) ** 2 + (at * b_dot_h) ** 2 + (a2 * n_dot_h) ** 2
    return a2 * (a2 / f2) ** 2 / np.pi


@pytest.mark.parametrize(
    "ax, ay, rotation_deg",
    [(0.15, 0.35, 0.0), (0.35, 0.15, 0.0), (0.5, 0.05, 0.0), (0.4, 0.1, 30.0), (0.4, 0.1, -60.0)],
)
def test_exported_roughness_and_anisotropy_are_the_fitted_ggx(ax: float, ay: float, rotation_deg: float) -> None:
    painted = fitted_bitmap(Fit("ggx", ax, ay, rotation_deg, 0.0), 128, 128)
    material = material_from_ndf(painted, f0=(0.04, 0.04, 0.04))
    gltf = pygltflib.GLTF2.load_from_bytes(write_glb(material, SMALL_SPHERE))
    core = gltf.materials[0].pbrMetallicRoughness
    anisotropy = gltf.materials[0].extensions["KHR_materials_anisotropy"]
    fit = gltf.materials[0].extras["ndfshade"]["fit"]
    assert (fit["alpha_x"], fit["alpha_y"]) == pytest.approx((max(ax, ay), min(ax, ay)), rel=0.02)
    rng = np.random.default_rng(1)
    r, phi = np.sqrt(rng.uniform(0, 0.8, 200)), rng.uniform(0, 2 * np.pi, 200)
    x, y = r * np.cos(phi), r * np.sin(phi)
    ours = analytic_ndf("ggx", x, y, fit["alpha_x"], fit["alpha_y"], math.radians(fit["rotation_deg"]))
    gltf_d = spec_ggx(x, y, core.roughnessFactor, anisotropy["anisotropyStrength"], anisotropy["anisotropyRotation"])
    np.testing.assert_allclose(gltf_d, ours, rtol=1e-9)
    np.testing.assert_allclose(gltf_d, analytic_ndf("ggx", x, y, ax, ay, math.radians(rotation_deg)), rtol=0.05)


def test_isotropic_ndf_has_no_anisotropy_and_dielectric_f0_is_specular() -> None:
    material = material_from_ndf(
        presets.beckmann(64, 0.3), f0=(0.08, 0.04, 0.02), ks=(0.5, 0.5, 0.5), kd=(0.3, 0.2, 0.1), ka=(0.1, 0.0, 0.0)
    )
    gltf = pygltflib.GLTF2.load_from_bytes(write_glb(material, SMALL_SPHERE))
    mat = gltf.materials[0]
    assert "KHR_materials_anisotropy" not in mat.extensions
    specular = mat.extensions["KHR_materials_specular"]
    # F0 = min(0.04 · specularColorFactor, 1) · specularFactor = f0 · ks
    f0 = [min(0.04 * c, 1.0) * specular["specularFactor"] for c in specular["specularColorFactor"]]
    assert f0 == pytest.approx([0.04, 0.02, 0.01])
    assert mat.pbrMetallicRoughness.metallicFactor == 0.0
    assert mat.pbrMetallicRoughness.baseColorFactor == pytest.approx([0.3, 0.2, 0.1, 1.0])
    assert mat.emissiveFactor == pytest.approx([0.1, 0.0, 0.0])
    assert gltf.extensionsUsed == ["KHR_materials_specular"]


def test_metal_f0_with_no_diffuse_is_metallic() -> None:
    gltf = pygltflib.GLTF2.load_from_bytes(
        write_glb(load_material(EXAMPLES[0].parent.parent / "brushed-metal/material.json"), SMALL_SPHERE)
    )
    core = gltf.materials[0].pbrMetallicRoughness
    assert core.metallicFactor == 1.0 and core.baseColorFactor == pytest.approx([0.91, 0.92, 0.92, 1.0])
    assert "KHR_materials_specular" not in gltf.materials[0].extensions


def test_mesh_without_uvs_drops_the_texture_but_keeps_it_in_extras() -> None:
    bare = MeshData(SMALL_SPHERE.vertices, SMALL_SPHERE.faces, SMALL_SPHERE.normals, None)
    material = material_from_ndf(presets.beckmann(32, 0.3), diffuse_texture=jpeg_bytes())
    data = write_glb(material, bare)
    gltf = pygltflib.GLTF2.load_from_bytes(data)
    assert gltf.meshes[0].primitives[0].attributes.TEXCOORD_0 is None and not gltf.textures
    assert read_glb(data).diffuse_texture == material.diffuse_texture


def test_over_the_triangle_limit_is_refused_naming_the_mesh() -> None:
    with pytest.raises(InputError) as caught:
        write_glb(load_material(EXAMPLES[0]), SMALL_SPHERE, max_triangles=len(SMALL_SPHERE.faces) - 1)
    assert caught.value.field == "mesh"


def tampered(change) -> bytes:
    gltf = pygltflib.GLTF2.load_from_bytes(write_glb(material_from_ndf(presets.beckmann(32, 0.3)), SMALL_SPHERE))
    change(gltf.materials[0].extras)
    return b"".join(gltf.save_to_bytes())


@pytest.mark.parametrize(
    "data, field",
    [
        (b"not a glb at all", "file"),
        (b"glTF" + bytes(20), "file"),
        (lambda: tampered(lambda extras: extras.clear()), "extras.ndfshade"),
        (lambda: tampered(lambda extras: extras["ndfshade"].update(content_id="0" * 32)), "extras.ndfshade.content_id"),
        (
            lambda: tampered(lambda extras: extras["ndfshade"]["images"].update({"ndf.image": 7})),
            "extras.ndfshade.images.ndf.image",
        ),
        (
            lambda: tampered(lambda extras: extras["ndfshade"]["material"].update(kd=[-1, 0, 0])),
            "extras.ndfshade.material.kd[0]",
        ),
        (lambda: tampered(lambda extras: extras["ndfshade"]["material"].pop("ndf")), "extras.ndfshade.material.ndf"),
    ],
)
def test_bad_glb_is_refused_naming_the_field(data, field: str) -> None:
    with pytest.raises(InputError) as caught:
        read_glb(data() if callable(data) else data)
    assert caught.value.field == field, caught.value
    json.dumps({"error": caught.value.message})  # a one-line, JSON-able message
