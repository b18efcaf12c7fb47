"""The Khronos glTF-Validator (npm gltf-validator, run by node) on exported files: the seed's
examples on every builtin mesh, and the variants the export branches on, with 0 errors and
0 warnings. Each file's summary is printed (pytest -s shows it)."""

from __future__ import annotations

from ndfshade_core.exchange.glb import write_glb
from ndfshade_core.material import load_material
from ndfshade_core.mesh.build import build_mesh
from ndfshade_core.mesh.data import MeshData
from ndfshade_core.ndf import presets
from ndfshade_core.scene import MeshSpec

from .helpers import EXAMPLES, material_from_ndf, validate
from .test_glb import jpeg_bytes

BUILTINS = {
    "sphere": MeshSpec(),
    "torus": MeshSpec("torus", ()),
    "plane": MeshSpec("plane", (("segments", 8),)),
    "cloth": MeshSpec("cloth", (("resolution", 40),)),
}


def test_exported_examples_pass_the_khronos_validator(tmp_path) -> None:
    paths = []
    for mesh_name, spec in BUILTINS.items():
        mesh = build_mesh(spec)
        for example in EXAMPLES:
            path = tmp_path / f"{example.parent.name}-{mesh_name}.glb"
            path.write_bytes(write_glb(load_material(example), mesh))
            paths.append(path)
    sphere = build_mesh(BUILTINS["sphere"])
    bare = MeshData(sphere.vertices, sphere.faces, sphere.normals, None)
    variants = {
        "jpeg-texture": (material_from_ndf(presets.silk(64), diffuse_texture=jpeg_bytes(), ka=(0.2, 0.1, 0.0)), sphere),
        "no-uvs-texture": (material_from_ndf(presets.beckmann(32, 0.3), diffuse_texture=jpeg_bytes()), bare),
        "no-specular": (material_from_ndf(presets.ggx(64, 0.3, 0.1), ks=(0.0, 0.0, 0.0)), sphere),
    }
    for name, (material, mesh) in variants.items():
        path = tmp_path / f"{name}.glb"
        path.write_bytes(write_glb(material, mesh))
        paths.append(path)

    reports = validate(paths)
    assert len(reports) == len(paths)
    for report in reports:
        codes = sorted({m["code"] for m in report["messages"]})
        print(
            f"{report['path'].rsplit('/', 1)[-1]:34s} validator {report['validatorVersion']}: "
            f"{report['numErrors']} errors, {report['numWarnings']} warnings, {report['numInfos']} infos "
            f"{codes}"
        )
    bad = [
        (r["path"], [m for m in r["messages"] if m["severity"] <= 1])
        for r in reports
        if r["numErrors"] or r["numWarnings"]
    ]
    assert not bad, bad


def test_validator_catches_a_broken_file(tmp_path) -> None:
    """Control: the same run reports errors for a file that breaks the rules (a tangent with w = 0)."""
    data = bytearray(write_glb(material_from_ndf(presets.beckmann(32, 0.3)), build_mesh(BUILTINS["sphere"])))
    import pygltflib

    gltf = pygltflib.GLTF2.load_from_bytes(bytes(data))
    view = gltf.bufferViews[gltf.accessors[gltf.meshes[0].primitives[0].attributes.TANGENT].bufferView]
    blob = bytearray(gltf.binary_blob())
    blob[view.byteOffset + 12 : view.byteOffset + 16] = bytes(4)  # first tangent's w = 0.0
    gltf.set_binary_blob(bytes(blob))
    path = tmp_path / "broken.glb"
    path.write_bytes(b"".join(gltf.save_to_bytes()))
    [report] = validate([path])
    assert report["numErrors"] >= 1, report
    assert "ACCESSOR_INVALID_SIGN" in {m["code"] for m in report["messages"]}
