"""Material and scene JSON: validation naming the field, canonical form, content ids, meshes."""

import base64
import io
import json

import numpy as np
import png
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import MATERIAL_FORMAT, load_material, parse_material
from ndfshade_core.mesh.builtin import BUILDERS
from ndfshade_core.ndf import presets
from ndfshade_core.scene import load_scene, parse_scene, scene_to_json

from .helpers import material_from_ndf

PNG = encode_png16(presets.beckmann(32, 0.3))
URI = "data:image/png;base64," + base64.b64encode(PNG).decode()


def document(**overrides):
    base = {
        "format": MATERIAL_FORMAT,
        "name": "test",
        "ka": [0, 0, 0],
        "kd": [0.5, 0.5, 0.5],
        "ks": [1, 1, 1],
        "f0": [1, 0.57, 0.57],
        "shadowing": True,
        "fresnel": True,
        "ndf": {"image": URI, "normalize": "luminance", "encoding": "linear"},
        "diffuse_texture": None,
        "tangent": {"source": "axis", "axis": [0, 1, 0]},
    }
    base.update(overrides)
    return base


def test_round_trip_is_exact():
    material = parse_material(document())
    again = parse_material(json.loads(json.dumps(material.to_json())))
    assert again == material
    assert again.content_id() == material.content_id()
    assert len(material.content_id()) == 32


def test_same_pixels_same_id_different_ndf_different_id():
    material = parse_material(document())
    # same pixels, different compression → different bytes, same id
    reader = png.Reader(bytes=PNG)
    width, height, rows, _ = reader.asDirect()
    recompressed = io.BytesIO()
    png.Writer(width, height, greyscale=False, bitdepth=16, compression=1).write(recompressed, rows)
    assert recompressed.getvalue() != PNG
    other_bytes = parse_material(
        document(ndf={"image": "data:image/png;base64," + base64.b64encode(recompressed.getvalue()).decode()})
    )
    assert other_bytes.content_id() == material.content_id()
    different = parse_material(
        document(
            ndf={
                "image": "data:image/png;base64," + base64.b64encode(encode_png16(presets.beckmann(32, 0.31))).decode()
            }
        )
    )
    assert different.content_id() != material.content_id()
    renamed = parse_material(document(name="other"))
    assert renamed.content_id() != material.content_id()


def test_isotropy_override_round_trips_and_its_default_leaves_ids_alone():
    plain = parse_material(document())
    auto = parse_material(document(ndf={"image": URI, "isotropy": "auto"}))
    forced = parse_material(document(ndf={"image": URI, "isotropy": "anisotropic"}))
    assert plain.ndf_isotropy == auto.ndf_isotropy == "auto" and forced.ndf_isotropy == "anisotropic"
    # "auto" is omitted from the JSON, so materials saved before the field keep their ids
    assert "isotropy" not in plain.to_json()["ndf"] and auto.content_id() == plain.content_id()
    assert forced.to_json()["ndf"]["isotropy"] == "anisotropic" and forced.content_id() != plain.content_id()
    assert parse_material(json.loads(json.dumps(forced.to_json()))) == forced


def test_derived_results_are_read_past_and_leave_the_id_alone():
    plain = parse_material(document())
    fit = {"ggx": {"alpha_x": 0.3, "alpha_y": 0.3, "rotation_deg": 0.0, "relative_l2": 0.01}}
    downloaded = parse_material(document(derived={"fit": fit}))
    assert downloaded == plain and downloaded.content_id() == plain.content_id()
    assert "derived" not in downloaded.to_json()


@pytest.mark.parametrize(
    "overrides,field",
    [
        ({"colour": 1}, "colour"),
        ({"derived": []}, "derived"),
        ({"derived": {"albedo": 1}}, "derived.albedo"),
        ({"format": "ndfshade.material/2"}, "format"),
        ({"ka": [0, 0]}, "ka"),
        ({"kd": [0, "a", 0]}, "kd[1]"),
        ({"ks": [0, float("nan"), 0]}, "ks[1]"),
        ({"ks": [0, float("inf"), 0]}, "ks[1]"),
        ({"f0": [1.5, 0, 0]}, "f0[0]"),
        ({"kd": [-0.1, 0, 0]}, "kd[0]"),
        ({"shadowing": "yes"}, "shadowing"),
        ({"name": 5}, "name"),
        ({"name": "x" * 201}, "name"),
        ({"ndf": {"image": URI, "extra": 1}}, "ndf.extra"),
        ({"ndf": {"image": URI, "normalize": "max"}}, "ndf.normalize"),
        ({"ndf": {"image": URI, "encoding": "gamma"}}, "ndf.encoding"),
        ({"ndf": {"image": URI, "isotropy": "isotropic"}}, "ndf.isotropy"),
        ({"ndf": {"image": URI, "isotropy": True}}, "ndf.isotropy"),
        ({"ndf": {"image": "data:image/gif;base64,AAAA"}}, "ndf.image"),
        ({"ndf": {"image": "data:image/png;base64,@@@"}}, "ndf.image"),
        ({"ndf": {"image": "data:image/png;base64," + base64.b64encode(b"hello").decode()}}, "ndf.image"),
        ({"ndf": {"image": "file:///etc/passwd"}}, "ndf.image"),
        ({"ndf": {"image": "http://example.com/x.png"}}, "ndf.image"),
        ({"ndf": {"image": "/etc/passwd"}}, "ndf.image"),
        ({"ndf": {}}, "ndf.image"),
        ({"tangent": {"source": "normal"}}, "tangent.source"),
        ({"tangent": {"axis": [0, 0, 0]}}, "tangent.axis"),
        ({"diffuse_texture": 3}, "diffuse_texture"),
    ],
)
def test_validation_names_the_field(overrides, field):
    with pytest.raises(InputError) as error:
        parse_material(document(**overrides))
    assert error.value.field == field


def test_all_zero_ndf_is_rejected_at_parse_time():
    empty = "data:image/png;base64," + base64.b64encode(encode_png16(np.zeros((8, 8, 3)))).decode()
    with pytest.raises(InputError, match="integral over the unit disk is 0"):
        parse_material(document(ndf={"image": empty}))


def test_material_file_with_relative_image_path(tmp_path):
    (tmp_path / "lobe.png").write_bytes(PNG)
    (tmp_path / "m.json").write_text(json.dumps(document(ndf={"image": "lobe.png"})))
    material = load_material(tmp_path / "m.json")
    assert material.ndf_image == PNG
    assert material.to_json()["ndf"]["image"].startswith("data:image/png;base64,")


def test_bad_json_file_is_one_line(tmp_path):
    (tmp_path / "m.json").write_text("{nope")
    with pytest.raises(InputError, match="not valid JSON") as error:
        load_material(tmp_path / "m.json")
    assert "\n" not in str(error.value)


def test_scene_defaults_and_round_trip(tmp_path):
    scene = parse_scene(
        {
            "mesh": {"builtin": "sphere", "subdivisions": 6},
            "lights": [{"type": "directional", "direction": [1, 1, 1], "color": [1, 1, 1], "intensity": 2.0}],
            "width": 256,
            "height": 128,
        }
    )
    assert parse_scene(scene_to_json(scene)) == scene
    (tmp_path / "s.json").write_text(json.dumps(scene_to_json(scene)))
    assert load_scene(tmp_path / "s.json") == scene


@pytest.mark.parametrize(
    "obj,field",
    [
        ({"width": 0}, "width"),
        ({"height": 5000}, "height"),
        ({"lights": []}, "lights"),
        ({"lights": [{"type": "spot"}]}, "lights[0].type"),
        ({"lights": [{"direction": [0, 0, 0]}]}, "lights[0].direction"),
        ({"lights": [{"direction": [0, 0, 1], "intensity": 2e6}]}, "lights[0].intensity"),
        ({"mesh": {"builtin": "teapot"}}, "mesh.builtin"),
        ({"mesh": {"builtin": "sphere", "subdivisions": 9}}, "mesh.subdivisions"),
        ({"mesh": {"builtin": "sphere", "radius": 1, "size": 2}}, "mesh.size"),
        ({"camera": {"eye": [0, 0, 0], "target": [0, 0, 0]}}, "camera.target"),
        ({"camera": {"up": [0, 0, 1]}}, "camera.up"),
        ({"camera": {"yfov_deg": 180}}, "camera.yfov_deg"),
        ({"mesh": {"path": "x.obj"}}, "mesh.path"),
        ({"fog": 1}, "fog"),
    ],
)
def test_scene_validation_names_the_field(obj, field):
    with pytest.raises(InputError) as error:
        parse_scene(obj)
    assert error.value.field == field


@pytest.mark.parametrize(
    "name,kwargs,vertices",
    [
        ("sphere", {"subdivisions": 3}, 642),
        ("sphere", {"subdivisions": 6}, 40962),
        ("torus", {}, 129 * 49),
        ("plane", {"segments": 4}, 25),
        ("cloth", {}, 102400),
    ],
)
def test_builtin_meshes(name, kwargs, vertices):
    mesh = BUILDERS[name](**kwargs)
    assert mesh.vertices.shape == (vertices, 3)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, rtol=1e-12)
    assert mesh.uvs is not None and mesh.faces.max() < vertices
    # counter-clockwise faces agree with the normals
    v, f = mesh.vertices, mesh.faces
    face_normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.mean(np.einsum("ij,ij->i", face_normals, mesh.normals[f].mean(1)) > 0) > 0.999


def test_helper_material_defaults():
    material = material_from_ndf(presets.ggx(16, 0.3))
    assert material.tangent_source == "axis" and material.ndf_normalize == "luminance"


def test_float_ndf_embeds_as_png_unless_that_would_change_it(tmp_path):
    np.save(tmp_path / "lobe.npy", presets.beckmann(32, 0.3)[..., 0] * 50)
    for mode in ("luminance", "none"):
        (tmp_path / "m.json").write_text(json.dumps(document(ndf={"image": "lobe.npy", "normalize": mode})))
        material = load_material(tmp_path / "m.json")
        if mode == "luminance":
            embedded = parse_material(material.to_json())
            np.testing.assert_allclose(
                embedded.normalized_ndf().data,
                material.normalized_ndf().data,
                rtol=1e-3,
                atol=1e-3 * material.normalized_ndf().peak,
            )
        else:
            with pytest.raises(InputError, match="cannot be embedded"):
                material.to_json()
