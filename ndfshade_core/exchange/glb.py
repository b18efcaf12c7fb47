"""glTF 2.0 binary (.glb) export of a material on a mesh, and the import that restores it.

The file holds the mesh (positions, unit normals, tangents with w = +1 so that glTF's
bitangent cross(n, t)·w is ndfshade's b = n × t, and UVs when the mesh has them, v flipped
to glTF's top-left origin), one material with the standard PBR approximation of `pbr`,
the diffuse texture as base colour texture, and the whole ndfshade material in the
material's `extras.ndfshade`: its JSON with the images taken out, and the glTF image index
of each (the painted NDF rides as a PNG image in the buffer that no texture uses).
`read_glb` puts the images back, so the restored material's canonical JSON and content id
are those of the exported one. pygltflib writes and reads the container and the JSON.
"""

from __future__ import annotations

import base64
from typing import Any

import numpy as np
import pygltflib

from ..errors import InputError
from ..material import Material, data_uri_bytes, parse_material
from ..mesh.data import MeshData
from ..mesh.frame import axis_tangents, uv_tangents
from ..ndf.io import DEFAULT_MAX_PIXELS, PNG_MAGIC
from .pbr import PbrApproximation, approximate

EXTRAS_KEY = "ndfshade"
IMAGE_FIELDS = ("ndf.image", "diffuse_texture")
GENERATOR = "ndfshade"


def vertex_tangents(material: Material, mesh: MeshData) -> np.ndarray:
    """Per-vertex unit tangents by the material's rule (docs/formats.md, "Formats": tangent)."""
    axis = np.asarray(material.tangent_axis, dtype=np.float64)
    if material.tangent_source == "uv":
        return uv_tangents(mesh.vertices, mesh.faces, mesh.normals, mesh.uvs, axis)
    return axis_tangents(mesh.normals, axis)


class _Buffer:
    """The GLB's one binary buffer, built view by view with 4-byte alignment."""

    def __init__(self, gltf: pygltflib.GLTF2) -> None:
        self.gltf = gltf
        self.blob = bytearray()

    def view(self, data: bytes, target: int | None = None) -> int:
        self.blob.extend(b"\0" * (-len(self.blob) % 4))
        self.gltf.bufferViews.append(
            pygltflib.BufferView(buffer=0, byteOffset=len(self.blob), byteLength=len(data), target=target)
        )
        self.blob.extend(data)
        return len(self.gltf.bufferViews) - 1

    def accessor(self, array: np.ndarray, kind: str, bounds: bool = False) -> int:
        if array.dtype == np.uint32:
            component, target = pygltflib.UNSIGNED_INT, pygltflib.ELEMENT_ARRAY_BUFFER
        else:
            array, component, target = array.astype("<f4"), pygltflib.FLOAT, pygltflib.ARRAY_BUFFER
        view = self.view(np.ascontiguousarray(array).tobytes(), target)
        extent = {"min": array.min(axis=0).tolist(), "max": array.max(axis=0).tolist()} if bounds else {}
        self.gltf.accessors.append(
            pygltflib.Accessor(bufferView=view, componentType=component, count=len(array), type=kind, **extent)
        )
        return len(self.gltf.accessors) - 1

    def image(self, data: bytes) -> int:
        mime = "image/png" if data.startswith(PNG_MAGIC) else "image/jpeg"
        self.gltf.images.append(pygltflib.Image(bufferView=self.view(data), mimeType=mime))
        return len(self.gltf.images) - 1


def _unit_f32(vectors: np.ndarray) -> np.ndarray:
    """Unit vectors in float32, renormalized after rounding (the validator checks unit length)."""
    single = vectors.astype(np.float32)
    return single / np.linalg.norm(single, axis=1, keepdims=True)


def _material(pbr: PbrApproximation, name: str, texture: int | None, extras: dict[str, Any]) -> pygltflib.Material:
    extensions: dict[str, Any] = {}
    if pbr.specular_factor is not None and pbr.specular_color is not None:
        extensions["KHR_materials_specular"] = {
            "specularFactor": pbr.specular_factor,
            "specularColorFactor": list(pbr.specular_color),
        }
    if pbr.anisotropic():
        extensions["KHR_materials_anisotropy"] = {
            "anisotropyStrength": pbr.anisotropy_strength,
            "anisotropyRotation": pbr.anisotropy_rotation,
        }
    core = pygltflib.PbrMetallicRoughness(
        baseColorFactor=[*pbr.base_color, 1.0],
        metallicFactor=pbr.metallic,
        roughnessFactor=pbr.roughness,
        baseColorTexture=None if texture is None else pygltflib.TextureInfo(index=texture),
    )
    emissive = list(pbr.emissive) if any(pbr.emissive) else None
    return pygltflib.Material(
        name=name, pbrMetallicRoughness=core, extensions=extensions, extras=extras, emissiveFactor=emissive
    )


def write_glb(material: Material, mesh: MeshData, max_triangles: int | None = None) -> bytes:
    """The .glb of `material` on `mesh` (refused, naming `mesh`, above `max_triangles`). An NDF
    the renderers treat as isotropic (`Material.uses_isotropic_shortcut`) gets no anisotropy."""
    if max_triangles is not None and len(mesh.faces) > max_triangles:
        raise InputError(f"the mesh has {len(mesh.faces)} triangles, above the export limit of {max_triangles}", "mesh")
    pbr = approximate(material, material.uses_isotropic_shortcut())
    gltf = pygltflib.GLTF2(asset=pygltflib.Asset(version="2.0", generator=GENERATOR))
    buffer = _Buffer(gltf)
    attributes = pygltflib.Attributes(
        POSITION=buffer.accessor(mesh.vertices, pygltflib.VEC3, bounds=True),
        NORMAL=buffer.accessor(_unit_f32(mesh.normals), pygltflib.VEC3),
        TANGENT=buffer.accessor(
            np.concatenate(
                [_unit_f32(vertex_tangents(material, mesh)), np.ones((len(mesh.vertices), 1), np.float32)], axis=1
            ),
            pygltflib.VEC4,
        ),
    )
    if mesh.uvs is not None:
        attributes.TEXCOORD_0 = buffer.accessor(
            np.stack([mesh.uvs[:, 0], 1.0 - mesh.uvs[:, 1]], axis=1), pygltflib.VEC2
        )
    indices = buffer.accessor(mesh.faces.reshape(-1).astype(np.uint32), pygltflib.SCALAR)

    document = material.to_json()
    images: dict[str, int | None] = {
        "ndf.image": buffer.image(data_uri_bytes(document["ndf"]["image"])),
        "diffuse_texture": None,
    }
    document["ndf"]["image"] = None
    texture = None
    if material.diffuse_texture is not None:
        images["diffuse_texture"] = buffer.image(data_uri_bytes(document["diffuse_texture"]))
        document["diffuse_texture"] = None
        if mesh.uvs is not None:  # without UVs the texture cannot be mapped; it still rides in extras
            gltf.samplers.append(
                pygltflib.Sampler(
                    magFilter=pygltflib.LINEAR,
                    minFilter=pygltflib.LINEAR,
                    wrapS=pygltflib.REPEAT,
                    wrapT=pygltflib.REPEAT,
                )
            )
            gltf.textures.append(pygltflib.Texture(sampler=0, source=images["diffuse_texture"]))
            texture = 0
    extras = {
        EXTRAS_KEY: {
            "material": document,
            "images": images,
            "content_id": material.content_id(),
            "fit": pbr.fit.to_json(),
        }
    }
    gltf.materials.append(_material(pbr, material.name, texture, extras))
    gltf.meshes.append(
        pygltflib.Mesh(
            name=material.name,
            primitives=[
                pygltflib.Primitive(attributes=attributes, indices=indices, material=0, mode=pygltflib.TRIANGLES)
            ],
        )
    )
    gltf.nodes.append(pygltflib.Node(mesh=0, name=material.name))
    gltf.scenes.append(pygltflib.Scene(nodes=[0]))
    gltf.scene = 0
    gltf.extensionsUsed = sorted(gltf.materials[0].extensions)
    gltf.buffers.append(pygltflib.Buffer(byteLength=len(buffer.blob)))
    gltf.set_binary_blob(bytes(buffer.blob))
    return b"".join(gltf.save_to_bytes())


def read_glb(data: bytes, max_pixels: int = DEFAULT_MAX_PIXELS) -> Material:
    """The ndfshade material a .glb written by `write_glb` carries, validated like material JSON.

    Refuses, naming the field, a file that is not a GLB, one without an ndfshade material in
    its extras, and one whose restored material does not have the content id it was exported with.
    """
    if len(data) < 12 or data[:4] != b"glTF" or int.from_bytes(data[4:8], "little") != 2:
        raise InputError("not a glTF 2.0 binary (.glb) file", "file")
    try:
        gltf = pygltflib.GLTF2.load_from_bytes(data)
    except Exception as exc:  # pygltflib raises IOError, struct.error, JSON and key errors alike
        raise InputError(f"not a readable glTF binary (.glb) file: {exc}", "file") from None
    if gltf is None:
        raise InputError("not a readable glTF binary (.glb) file", "file")
    found = next(
        (m.extras[EXTRAS_KEY] for m in gltf.materials if isinstance(m.extras, dict) and EXTRAS_KEY in m.extras), None
    )
    if (
        not isinstance(found, dict)
        or not isinstance(found.get("material"), dict)
        or not isinstance(found.get("images"), dict)
    ):
        raise InputError("the file carries no ndfshade material (materials[].extras.ndfshade)", "extras.ndfshade")
    document = found["material"]
    blob = gltf.binary_blob() or b""
    for name in IMAGE_FIELDS:
        index = found["images"].get(name)
        if index is None:
            continue
        image = _image_bytes(gltf, blob, index, f"extras.ndfshade.images.{name}")
        target = document.get("ndf") if name == "ndf.image" else document
        if not isinstance(target, dict):
            raise InputError("must be an object", "extras.ndfshade.material.ndf")
        prefix = "data:image/png;base64," if image.startswith(PNG_MAGIC) else "data:image/jpeg;base64,"
        target["image" if name == "ndf.image" else "diffuse_texture"] = prefix + base64.b64encode(image).decode("ascii")
    material = _parse_nested(document, max_pixels)
    if found.get("content_id") is not None and material.content_id() != found["content_id"]:
        raise InputError(
            f"the restored material's id {material.content_id()} is not the exported {found['content_id']!r}",
            "extras.ndfshade.content_id",
        )
    return material


def _image_bytes(gltf: pygltflib.GLTF2, blob: bytes, index: Any, field: str) -> bytes:
    if not isinstance(index, int) or not 0 <= index < len(gltf.images) or gltf.images[index].bufferView is None:
        raise InputError("must name an image stored in the file's buffer", field)
    view = gltf.bufferViews[gltf.images[index].bufferView]
    start = view.byteOffset or 0
    if start + view.byteLength > len(blob):
        raise InputError("the image's buffer view lies outside the buffer", field)
    return bytes(blob[start : start + view.byteLength])


def _parse_nested(document: dict, max_pixels: int) -> Material:
    try:
        return parse_material(document, max_pixels=max_pixels)
    except InputError as exc:
        field = "extras.ndfshade.material" + (f".{exc.field}" if exc.field else "")
        raise InputError(exc.message, field) from None
