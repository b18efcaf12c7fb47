"""The hostile-input corpus: every case gets a JSON 4xx naming the field, stores nothing, and the server lives.

One server runs for the module with lowered byte limits (so the over-size cases stay
cheap); a valid material is stored first so query-parameter cases hit a real id. A TCP
listener stands in for any network resource a glTF might name: it must never be dialled.
"""

from __future__ import annotations

import base64
import http.client
import io
import json
import socket
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlsplit

import httpx
import numpy as np
import pytest
from live_server import LiveServer, start_server

from ndfshade_core.imageio import encode_png8

from . import hostile
from .live import cache_files, material_json, ndf_png, png_uri, store_counts

KIB = 1024
LIMITS = {
    "NDFSHADE_MESH_BYTES": str(256 * KIB),
    "NDFSHADE_JSON_BYTES": str(1024 * KIB),
    "NDFSHADE_IMAGE_BYTES": str(128 * KIB),
    "NDFSHADE_ENVIRONMENT_BYTES": str(256 * KIB),
    "NDFSHADE_ENVIRONMENT_SAMPLE_BYTES": str(1024 * KIB),
}
PASSWD_MARK = b"root:x:0:0"

Spec = dict[str, Any]


@dataclass(frozen=True)
class Case:
    """One hostile request; `build(context)` gives the request, `field` the field the error must name."""

    name: str
    build: Callable[[dict[str, Any]], Spec]
    field: str | None = None
    status: int | None = None

    def __str__(self) -> str:
        return self.name


def post_material(name: str, document: Any, field: str | None, status: int | None = 400) -> Case:
    return Case(
        f"material-{name}", lambda _: {"method": "POST", "path": "/api/materials", "json": document}, field, status
    )


def post_material_text(name: str, text: bytes, field: str | None, status: int | None = 400) -> Case:
    return Case(
        f"material-{name}",
        lambda _: {
            "method": "POST",
            "path": "/api/materials",
            "content": text,
            "headers": {"content-type": "application/json"},
        },
        field,
        status,
    )


def with_fields(**fields: Any) -> dict[str, Any]:
    """A valid material with some fields replaced (None deletes)."""
    document = material_json(name="hostile")
    for key, value in fields.items():
        if value is None:
            document.pop(key, None)
        else:
            document[key] = value
    return document


def with_ndf(**fields: Any) -> dict[str, Any]:
    document = with_fields()
    document["ndf"] = {**document["ndf"], **fields}
    return document


def upload(
    name: str,
    filename: str,
    data: bytes | Callable[[dict[str, Any]], bytes],
    status: int | None = None,
    field: str | None = "file",
) -> Case:
    def build(context: dict[str, Any]) -> Spec:
        payload = data(context) if callable(data) else data
        return {"method": "POST", "path": "/api/meshes", "files": {"file": (filename, payload)}}

    return Case(f"mesh-{name}", build, field, status)


def uploads(
    name: str,
    parts: list[tuple[str, bytes]] | Callable[[dict[str, Any]], list[tuple[str, bytes]]],
    fields: dict[str, str] | None = None,
    field: str | None = "file",
    status: int | None = 400,
) -> Case:
    """A multi-part mesh upload: several `file` parts and option form fields."""

    def build(context: dict[str, Any]) -> Spec:
        files = parts(context) if callable(parts) else parts
        return {
            "method": "POST",
            "path": "/api/meshes",
            "files": [("file", part) for part in files],
            "data": fields or {},
        }

    return Case(f"mesh-{name}", build, field, status)


def get(
    name: str,
    path: str,
    params: dict[str, str] | None = None,
    field: str | None = None,
    status: int | None = None,
    raw: bool = False,
) -> Case:
    """A GET; `{material}`, `{base}` and `{host}` in the path and the parameter values name the corpus' server."""

    def build(context: dict[str, Any]) -> Spec:
        filled = (
            None
            if params is None
            else {
                key: value.replace("{base}", context["base"])
                .replace("{host}", context["host"])
                .replace("{material}", context["material"])
                for key, value in params.items()
            }
        )
        return {"method": "GET", "path": path.format(**context), "params": filled, "raw": raw}

    return Case(name, build, field, status)


def render(name: str, change: Callable[[dict[str, Any]], None], field: str | None, status: int = 400) -> Case:
    def build(_: dict[str, Any]) -> Spec:
        body = {
            "scene": {"mesh": {"builtin": "sphere"}, "width": 32, "height": 32},
            "material": material_json(name="render"),
            "tier": "pixel",
        }
        change(body)
        return {"method": "POST", "path": "/api/render", "json": body}

    return Case(f"render-{name}", build, field, status)


def jpeg_uri(data: bytes) -> str:
    return "data:image/jpeg;base64," + base64.b64encode(data).decode()


def nested(depth: int) -> str:
    """JSON text of `depth` nested arrays (built as text: encoders recurse too)."""
    return "[" * depth + "0" + "]" * depth


def trap_uri(context: dict[str, Any]) -> bytes:
    return hostile.gltf_bytes(f"http://127.0.0.1:{context['trap']}/x.bin")


VALID_PNG = ndf_png(32)
BAD_IDS = {
    "dotdot": "%2e%2e",
    "dotdot-passwd": "%2e%2e%2f%2e%2e%2fetc%2fpasswd",
    "long": "a" * 1000,
    "nonhex": "g" * 32,
    "uppercase": "ABCDEF0123456789ABCDEF0123456789",
    "short": "0" * 31,
    "long33": "0" * 33,
    "nul": "%00" + "0" * 29,
}
TRIANGLE, FACES = hostile.TRIANGLE, hostile.TRIANGLE_FACES
MODEL, BINARY = hostile.gltf_with_bin()
ZIP = hostile.zip_of("x.bin", BINARY)
COLLINEAR = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.0)]
NAN_VERTICES = [(float("nan"), 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]

MESH_CASES = [
    upload("ply-ascii-truncated", "t.ply", hostile.ply_ascii(TRIANGLE, FACES, declared=(8, 12))),
    upload("ply-binary-truncated", "t.ply", hostile.ply_binary(TRIANGLE, FACES, declared=(3000, 1000))),
    upload("ply-header-cut", "t.ply", hostile.ply_ascii(TRIANGLE, FACES)[:40]),
    upload("stl-binary-truncated", "t.stl", hostile.stl_binary([TRIANGLE], declared=100000)),
    upload("stl-ascii-truncated", "t.stl", hostile.stl_ascii_truncated()),
    upload("off-truncated", "t.off", hostile.off(TRIANGLE, [], declared=(8, 12))),
    upload("obj-nan", "t.obj", hostile.obj(NAN_VERTICES, FACES)),
    upload("obj-inf", "t.obj", b"v inf 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
    upload("obj-overflow", "t.obj", b"v 1e300 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
    upload("ply-nan", "t.ply", hostile.ply_binary(NAN_VERTICES, FACES)),
    upload("obj-index-out-of-range", "t.obj", hostile.obj(TRIANGLE, [(0, 1, 99)])),
    upload("obj-index-zero", "t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
    upload("ply-index-out-of-range", "t.ply", hostile.ply_ascii(TRIANGLE, [(0, 1, 7)])),
    upload("off-negative-index", "t.off", hostile.off(TRIANGLE, [(0, 1, -5)])),
    upload("obj-no-faces", "t.obj", hostile.obj(TRIANGLE, [])),
    upload("obj-only-degenerate", "t.obj", hostile.obj(COLLINEAR + TRIANGLE, [(0, 1, 2), (3, 3, 4)])),
    upload("stl-only-degenerate", "t.stl", hostile.stl_binary([COLLINEAR, [TRIANGLE[0]] * 3])),
    upload("zip-as-zip", "mesh.zip", hostile.zip_of("t.obj", hostile.obj(TRIANGLE, FACES))),
    upload("zip-as-obj", "mesh.obj", hostile.zip_of("t.obj", hostile.obj(TRIANGLE, FACES))),
    upload("gltf-file-uri", "t.gltf", hostile.gltf_bytes("file:///etc/passwd")),
    upload("gltf-absolute-path", "t.gltf", hostile.gltf_bytes("/etc/passwd")),
    upload("gltf-parent-path", "t.gltf", hostile.gltf_bytes("../secret.bin")),
    upload("gltf-http-uri", "t.gltf", trap_uri),
    upload(
        "gltf-image-file-uri",
        "t.gltf",
        hostile.gltf_bytes(
            "data:application/octet-stream;base64," + base64.b64encode(bytes(36)).decode(),
            image_uri="file:///etc/passwd",
        ),
    ),
    upload("glb-external-buffer", "t.glb", hostile.glb(hostile.gltf("/etc/passwd"))),
    upload("glb-truncated", "t.glb", hostile.glb(hostile.gltf(), bytes(36))[:30]),
    upload("glb-node-cycle", "t.glb", hostile.glb_node_cycle()),
    upload("gltf-not-json", "t.gltf", b'{"asset": '),
    upload("unknown-extension", "t.fbx", hostile.obj(TRIANGLE, FACES)),
    upload("no-extension", "mesh", hostile.obj(TRIANGLE, FACES)),
    upload("empty", "t.obj", b""),
    upload("over-size", "t.obj", b"v 0 0 0\n" * (256 * KIB // 8 + 1), status=413, field=None),
    uploads("multi-missing-buffer", [("t.gltf", MODEL), ("y.bin", BINARY)]),
    uploads("multi-name-collision", [("t.gltf", MODEL), ("x.bin", BINARY), ("x.bin", BINARY)]),
    uploads("multi-traversal-name", [("t.gltf", MODEL), ("../x.bin", BINARY)]),
    uploads("multi-absolute-name", [("t.gltf", MODEL), ("/etc/x.bin", BINARY)]),
    uploads("multi-backslash-name", [("t.gltf", MODEL), ("..\\x.bin", BINARY)]),
    uploads("multi-drive-name", [("t.gltf", MODEL), ("C:x.bin", BINARY)]),
    uploads("multi-two-meshes", [("t.gltf", MODEL), ("u.gltf", MODEL), ("x.bin", BINARY)]),
    uploads("multi-no-mesh", [("x.bin", BINARY), ("notes.txt", b"x")]),
    uploads("multi-parent-uri", [("t.gltf", hostile.gltf_bytes("../x.bin")), ("x.bin", BINARY)]),
    uploads("multi-encoded-parent-uri", [("t.gltf", hostile.gltf_bytes("..%2Fx.bin")), ("x.bin", BINARY)]),
    uploads("multi-file-uri", [("t.gltf", hostile.gltf_bytes("file:///x.bin")), ("x.bin", BINARY)]),
    uploads("multi-http-uri", lambda context: [("t.gltf", trap_uri(context)), ("x.bin", BINARY)]),
    uploads("multi-zip-part", [("t.gltf", MODEL), ("x.bin", BINARY), ("x.zip", ZIP)]),
    uploads("multi-zip-as-buffer", [("t.gltf", MODEL), ("x.bin", ZIP)]),
    uploads("multi-too-many-files", [("t.gltf", MODEL), *[(f"{i}.bin", BINARY) for i in range(64)]]),
    uploads(
        "multi-over-size",
        [("t.gltf", MODEL), ("x.bin", bytes(200 * KIB)), ("y.bin", bytes(60 * KIB))],
        status=413,
        field=None,
    ),
    *[
        uploads(f"option-{name}-{value}", [("t.obj", hostile.obj(TRIANGLE, FACES))], {name: value}, field=name)
        for name, value in (
            ("up_axis", "x"),
            ("up_axis", "-y"),
            ("recenter", "1"),
            ("flip_normals", "yes"),
            ("smooth_angle_deg", "nan"),
            ("smooth_angle_deg", "inf"),
            ("smooth_angle_deg", "181"),
            ("smooth_angle_deg", "-0.5"),
            ("smooth_angle_deg", "1e400"),
        )
    ],
]

MATERIAL_CASES = [
    post_material_text(
        "nan-literal", json.dumps(with_fields(ka=[0, 0, 0])).replace("[0, 0, 0]", "[NaN, 0, 0]").encode(), "body"
    ),
    post_material_text(
        "infinity-literal",
        json.dumps(with_fields(ks=[1, 1, 1])).replace("[1, 1, 1]", "[Infinity, 1, 1]").encode(),
        "body",
    ),
    post_material_text(
        "overflowing-number",
        json.dumps(with_fields(ks=[1, 1, 1])).replace("[1, 1, 1]", "[1e999, 1, 1]").encode(),
        "ks[0]",
    ),
    post_material_text("not-json", b'{"format": ', "body"),
    post_material_text("not-utf8", b"\xff\xfe{}", "body"),
    post_material_text("empty-body", b"", "body"),
    post_material("array-body", [1, 2, 3], None),
    post_material("wrong-type-ka", with_fields(ka="red"), "ka"),
    post_material("wrong-type-shadowing", with_fields(shadowing="yes"), "shadowing"),
    post_material("wrong-type-name", with_fields(name=5), "name"),
    post_material("wrong-type-ndf", with_fields(ndf=[]), "ndf"),
    post_material("bool-as-number", with_fields(kd=[True, 0, 0]), "kd[0]"),
    post_material("negative-ks", with_fields(ks=[-1, 0, 0]), "ks[0]"),
    post_material("f0-above-one", with_fields(f0=[2, 0, 0]), "f0[0]"),
    post_material("zero-tangent-axis", with_fields(tangent={"axis": [0, 0, 0]}), "tangent.axis"),
    post_material("unknown-field", with_fields(evil=1), "evil"),
    post_material("unknown-ndf-field", with_ndf(extra=True), "ndf.extra"),
    post_material("unknown-format-version", with_fields(format="ndfshade.material/2"), "format"),
    post_material("missing-format", with_fields(format=None), "format"),
    post_material("missing-ndf", with_fields(ndf=None), "ndf"),
    post_material("unknown-normalize", with_ndf(normalize="bogus"), "ndf.normalize"),
    post_material("huge-array", with_fields(ka=[0.0] * 20000), "ka"),
    post_material("four-vector", with_fields(ka=[0, 0, 0, 0]), "ka"),
    post_material_text("nesting-1000", json.dumps(with_fields(ka="@")).replace('"@"', nested(1000)).encode(), None),
    post_material("name-too-long", with_fields(name="x" * 201), "name"),
    post_material("non-png-data-uri", with_ndf(image=png_uri(b"GIF89a" + bytes(64))), "ndf.image"),
    post_material(
        "jpeg-data-uri",
        with_ndf(image="data:image/jpeg;base64," + base64.b64encode(b"\xff\xd8\xff").decode()),
        "ndf.image",
    ),
    post_material(
        "svg-data-uri",
        with_ndf(image="data:image/svg+xml;base64," + base64.b64encode(b"<svg onload=alert(1)>").decode()),
        "ndf.image",
    ),
    post_material("invalid-base64", with_ndf(image="data:image/png;base64,@@@@"), "ndf.image"),
    post_material("truncated-png", with_ndf(image=png_uri(VALID_PNG[: len(VALID_PNG) // 2])), "ndf.image"),
    post_material("corrupt-png", with_ndf(image=png_uri(hostile.corrupt_idat(VALID_PNG))), "ndf.image"),
    post_material("file-uri-image", with_ndf(image="file:///etc/passwd"), "ndf.image"),
    post_material("http-uri-image", with_ndf(image="http://127.0.0.1:9/x.png"), "ndf.image"),
    post_material("absolute-path-image", with_ndf(image="/etc/passwd"), "ndf.image"),
    post_material("relative-path-image", with_ndf(image="../../etc/passwd"), "ndf.image"),
    post_material("path-diffuse-texture", with_fields(diffuse_texture="/etc/passwd"), "diffuse_texture"),
    post_material(
        "jpeg-diffuse-header-5000",
        with_fields(diffuse_texture=jpeg_uri(hostile.jpeg_header_bomb(5000, 5000))),
        "diffuse_texture",
    ),
    post_material(
        "jpeg-diffuse-header-40000",
        with_fields(diffuse_texture=jpeg_uri(hostile.jpeg_header_bomb(40000, 40000))),
        "diffuse_texture",
    ),
    post_material(
        "jpeg-diffuse-truncated",
        with_fields(diffuse_texture=jpeg_uri(b"\xff\xd8\xff\xe0" + bytes(40))),
        "diffuse_texture",
    ),
    post_material("jpeg-diffuse-holding-png", with_fields(diffuse_texture=jpeg_uri(VALID_PNG)), "diffuse_texture"),
    post_material("jpg-media-type", with_fields(diffuse_texture="data:image/jpg;base64,/9j/"), "diffuse_texture"),
    post_material("all-zero-ndf", with_ndf(image=png_uri(encode_png8(np.zeros((16, 16, 3), np.uint8)))), "ndf.image"),
    post_material("png-header-20000", with_ndf(image=png_uri(hostile.png_header_bomb())), "ndf.image"),
    post_material("png-bomb-20000", with_ndf(image=png_uri(hostile.png_real_bomb())), "ndf.image"),
    post_material("image-over-limit", with_ndf(image=png_uri(VALID_PNG + bytes(200 * KIB))), "ndf.image"),
    Case(
        "material-declared-length-over-limit",
        lambda _: {
            "method": "POST",
            "path": "/api/materials",
            "content": b"{}",
            "raw": True,
            "headers": {"content-type": "application/json", "content-length": str(10**12)},
        },
        "body",
        413,
    ),
    post_material_text("body-over-limit", json.dumps(with_fields(name="x" * (1100 * KIB))).encode(), "body", 413),
]

ID_CASES = [
    get("id-literal-dotdot", "/api/materials/../../etc/passwd", raw=True),
    get("id-static-dotdot", "/static/../../../../etc/passwd", raw=True),
    get("id-static-encoded-dotdot", "/static/..%2f..%2f..%2f..%2fetc%2fpasswd", raw=True),
    *[
        get(f"id-material-{label}", f"/api/materials/{bad}", raw=True, field=None if "%2f" in bad else "material_id")
        for label, bad in BAD_IDS.items()
    ],
    get("id-ndf-png-nonhex", f"/api/materials/{BAD_IDS['nonhex']}/ndf.png", field="material_id"),
    get("id-thumbnail-uppercase", f"/api/materials/{BAD_IDS['uppercase']}/thumbnail.png", field="material_id"),
    get("id-mesh-dotdot", f"/api/meshes/{BAD_IDS['dotdot']}", raw=True, field="mesh_id"),
    get("id-mesh-long", f"/api/meshes/{BAD_IDS['long']}", field="mesh_id"),
    get("id-share-page-uppercase", f"/m/{BAD_IDS['uppercase']}", field="material_id"),
    get("id-share-page-long", f"/m/{BAD_IDS['long']}", field="material_id"),
    get("id-unknown-material", "/api/materials/" + "0" * 32, status=404, field="id"),
    get("id-unknown-mesh", "/api/meshes/" + "0" * 32, status=404, field="id"),
]

THUMBNAIL = "/api/materials/{material}/thumbnail.png"
QUERY_CASES = [
    *[
        get(f"query-size-{value}", THUMBNAIL, {"size": value}, "size", 400)
        for value in ("0", "15", "1025", "-1", "abc", "1e3", "256.5", "")
    ],
    get("query-mesh-unknown", THUMBNAIL, {"mesh": "unknown"}, "mesh", 400),
    get("query-mesh-path", THUMBNAIL, {"mesh": "../../etc/passwd"}, "mesh", 400),
    get("query-tier-unknown", THUMBNAIL, {"tier": "unknown"}, "tier", 400),
    get("query-tier-reference", THUMBNAIL, {"tier": "reference"}, "tier", 400),
    *[
        get(f"query-env-samples-{value}", THUMBNAIL, {"env_samples": value}, "env_samples", 400)
        for value in ("0", "257", "-1", "abc", "1e3", "64.5", "")
    ],
    get("query-builtin-unknown", "/api/builtin-meshes/teapot", None, "name", 400),
    get("query-builtin-subdivisions-99", "/api/builtin-meshes/sphere", {"subdivisions": "99"}, None, 400),
    get("query-builtin-subdivisions-abc", "/api/builtin-meshes/sphere", {"subdivisions": "abc"}, "subdivisions", 400),
    get("query-builtin-radius-nan", "/api/builtin-meshes/sphere", {"radius": "nan"}, None, 400),
    get("query-builtin-cloth-huge", "/api/builtin-meshes/cloth", {"resolution": "100000"}, None, 400),
    get("query-builtin-unknown-param", "/api/builtin-meshes/sphere", {"evil": "1"}, "evil", 400),
    get("query-attributes-unknown", "/api/builtin-meshes/sphere", {"attributes": "evil"}, "attributes", 400),
    get(
        "query-tangent-axis-nan",
        "/api/builtin-meshes/sphere",
        {"attributes": "tangent", "tangent_axis": "nan,0,0"},
        None,
        400,
    ),
    get(
        "query-tangent-axis-zero",
        "/api/builtin-meshes/sphere",
        {"attributes": "tangent", "tangent_axis": "0,0,0"},
        "tangent_axis",
        400,
    ),
]

EXPORT = "/api/materials/{material}/export.glb"
EXPORT_CASES = [
    get("export-mesh-unknown", EXPORT, {"mesh": "teapot"}, "mesh", 400),
    get("export-mesh-path", EXPORT, {"mesh": "../../etc/passwd"}, "mesh", 400),
    get("export-mesh-not-stored", EXPORT, {"mesh": "0" * 32}, "mesh", 404),
    get("export-material-not-stored", "/api/materials/" + "0" * 32 + "/export.glb", None, "id", 404),
    get("export-subdivisions-99", EXPORT, {"mesh": "sphere", "subdivisions": "99"}, None, 400),
    get("export-parameter-on-upload", EXPORT, {"mesh": "0" * 32, "radius": "2"}, "radius", 400),
    get(
        "export-torus-over-triangle-limit", EXPORT, {"mesh": "torus", "segments": "1024", "rings": "1024"}, "mesh", 400
    ),
]

RENDER_CASES = [
    render("huge-image", lambda body: body["scene"].update(width=100000, height=100000), "scene.width"),
    render("unknown-tier", lambda body: body.update(tier="unknown"), "tier"),
    render("ndf-coords-wrong-tier", lambda body: body.update(vertex_ndf_coords=True), "vertex_ndf_coords"),
    render("missing-scene", lambda body: body.pop("scene"), "scene"),
    render("unknown-mesh-id", lambda body: body["scene"].update(mesh={"id": "0" * 32}), "scene.mesh.id", 404),
    render("nan-material", lambda body: body["material"].update(kd="NaN"), "material.kd"),
]

SHARE = "{base}/m/{material}"
GALLERY_CASES = [
    *[
        get(f"gallery-limit-{label}", "/api/materials", {"limit": value}, "limit", 400)
        for label, value in (
            ("0", "0"),
            ("101", "101"),
            ("negative", "-5"),
            ("text", "ten"),
            ("float", "2.5"),
            ("huge", "1" + "0" * 30),
            ("empty", ""),
        )
    ],
    *[
        get(f"gallery-cursor-{label}", "/api/materials", {"cursor": value}, "cursor", 400)
        for label, value in (
            ("short", "abc"),
            ("long", "A" * 33),
            ("not-base64", "!" * 32),
            ("nul", "\0" * 32),
            ("padded", "A" * 30 + "=="),
            ("sql", "' OR 1=1 --" + "A" * 21),
            ("future", "f" * 32),
            ("nan", "_" * 11 + "A" * 21),
            ("unicode", "é" * 32),
        )
    ],
    get("gallery-remixes-cursor-future", "/api/materials/{material}/remixes", {"cursor": "f" * 32}, "cursor", 400),
    get("gallery-remixes-limit-0", "/api/materials/{material}/remixes", {"limit": "0"}, "limit", 400),
    get("gallery-remixes-unknown", "/api/materials/" + "0" * 32 + "/remixes", None, "id", 404),
    get("gallery-remixes-bad-id", "/api/materials/" + "g" * 32 + "/remixes", None, "material_id", 400),
    Case(
        "material-parent-unknown",
        lambda _: {
            "method": "POST",
            "path": "/api/materials",
            "params": {"parent": "0" * 32},
            "json": material_json(name="orphan"),
        },
        "parent",
        404,
    ),
    *[
        Case(
            f"material-parent-{label}",
            lambda _, value=value: {
                "method": "POST",
                "path": "/api/materials",
                "params": {"parent": value},
                "json": material_json(name="orphan"),
            },
            "parent",
            400,
        )
        for label, value in (("short", "0" * 31), ("uppercase", "A" * 32), ("dotdot", "../../x"))
    ],
    *[
        get(f"oembed-url-{label}", "/oembed", {"url": url}, "url", 400)
        for label, url in (
            ("other-host", "https://evil.example/m/{material}"),
            ("no-scheme", "//evil.example/m/x"),
            ("javascript", "javascript:alert(1)"),
            ("file", "file:///etc/passwd"),
            ("data", "data:text/html,<script>alert(1)</script>"),
            ("other-path", "{base}/api/materials/{material}"),
            ("embed-path", "{base}/embed/{material}"),
            ("query", SHARE + "?x=1"),
            ("script-fragment", SHARE + "#<script>alert(1)</script>"),
            ("quote-fragment", SHARE + '#view="onload="alert(1)'),
            ("userinfo", "http://user:pw@{host}/m/{material}"),
            ("bad-port", "http://{host}:x/m/y"),
            ("traversal", "{base}/m/../m/{material}"),
            ("long", SHARE + "#view=" + "a" * 9000),
        )
    ],
    get("oembed-url-unknown-material", "/oembed", {"url": "{base}/m/" + "0" * 32}, "url", 404),
    get("oembed-url-missing", "/oembed", None, "url", 400),
    *[
        get(f"oembed-{name}-{value}", "/oembed", {"url": SHARE, name: value}, name, 400)
        for name, value in (
            ("format", "xml"),
            ("format", "JSON"),
            ("format", ""),
            ("maxwidth", "0"),
            ("maxwidth", "-1"),
            ("maxwidth", "wide"),
            ("maxheight", "1e3"),
            ("maxheight", "nan"),
        )
    ],
]


def environment(name: str, data: bytes, field: str | None = "file", status: int | None = 400) -> Case:
    return Case(
        f"environment-{name}",
        lambda _: {"method": "POST", "path": "/api/environments", "files": {"file": ("sky.hdr", data)}},
        field,
        status,
    )


def exr_of(pixels: np.ndarray) -> bytes:
    import OpenEXR

    buffer = io.BytesIO()
    with OpenEXR.File(
        {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, {"RGB": pixels}
    ) as image:
        image.write(buffer)
    return buffer.getvalue()


def exr_with_channels(count: int, width: int = 256, height: int = 128) -> bytes:
    """A valid float EXR holding R, G, B and `count` − 3 more channels (8 MiB of samples at 64: over the
    corpus' 1 MiB)."""
    import OpenEXR

    planes = {
        "RGB": np.ones((height, width, 3), np.float32),
        **{f"pass{i:03d}": np.zeros((height, width), np.float32) for i in range(count - 3)},
    }
    buffer = io.BytesIO()
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, planes) as image:
        image.write(buffer)
    return buffer.getvalue()


def npy_of(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def with_bad_texel(value: float, dtype: type = np.float32) -> np.ndarray:
    pixels = np.ones((8, 16, 3), dtype)
    pixels[3, 5, 1] = value
    return pixels


def environment_uri(data: bytes) -> str:
    return "data:application/octet-stream;base64," + base64.b64encode(data).decode()


def render_environment(name: str, value: Any, field: str | None, status: int = 400, **scene: Any) -> Case:
    def change(body: dict[str, Any]) -> None:
        body["scene"].update(environment=value, lights=[], **scene)
        body["tier"] = "reference"

    return render(f"environment-{name}", change, field, status)


GOOD_EXR = exr_of(np.ones((8, 16, 3), np.float16))
RLE_HDR = hostile.hdr(b"-Y 4 +X 16", bytes([2, 2, 0, 16]) + bytes([0x88, 0x40]) * 4)  # runs, then cut short
ENVIRONMENT_CASES = [
    environment("hdr-truncated-rle", RLE_HDR),
    environment("hdr-truncated-flat", hostile.hdr(b"-Y 4 +X 16", bytes(4 * 16 * 2))),
    environment("hdr-huge-dimensions", hostile.hdr(b"-Y 100000 +X 200000")),
    environment("hdr-lying-small", hostile.hdr(b"-Y 2 +X 8", bytes(4 * 8 * 2 - 3))),
    environment("hdr-no-header-end", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n" + b"A" * 70000),
    environment("hdr-flipped-orientation", hostile.hdr(b"+Y 4 +X 16", bytes(4 * 16 * 4))),
    environment("hdr-xyze", hostile.hdr(b"-Y 4 +X 16", bytes(4 * 16 * 4), fmt=b"32-bit_rle_xyze")),
    environment("hdr-zero-size", hostile.hdr(b"-Y 0 +X 16")),
    environment("exr-truncated", GOOD_EXR[: len(GOOD_EXR) - 24]),
    environment("exr-header-only", hostile.exr_header([hostile.exr_window(0, 0, 15, 7)])),
    environment("exr-huge-window", hostile.exr_header([hostile.exr_window(0, 0, 99999, 99999)])),
    environment("exr-inverted-window", hostile.exr_header([hostile.exr_window(10, 10, 0, 0)])),
    environment("exr-overflowing-window", hostile.exr_header([hostile.exr_window(-(2**31), 0, 2**31 - 1, 0)])),
    environment(
        "exr-attribute-past-end", hostile.exr_header([hostile.exr_window(0, 0, 3, 3)])[:-10] + b"\xff\xff\x00\x00"
    ),
    environment("exr-no-window", hostile.exr_header([(b"comment", b"string", b"hello")])),
    environment("exr-multipart", hostile.exr_header([hostile.exr_window(0, 0, 3, 3)], flags=2 | 0x1000)),
    environment("exr-channel-bomb", exr_with_channels(64)),
    environment("exr-nan", exr_of(with_bad_texel(np.nan))),
    environment("exr-inf", exr_of(with_bad_texel(np.inf, np.float16))),
    environment("exr-minus-inf", exr_of(with_bad_texel(-np.inf))),
    environment("npy-nan", npy_of(with_bad_texel(np.nan))),
    environment("npy-huge-value", npy_of(with_bad_texel(1e30, np.float64))),
    environment("npy-integers", npy_of(np.ones((8, 16, 3), np.int32))),
    environment("npy-pickled-objects", npy_of(np.array([[{"a": 1}]], dtype=object))),
    environment("npy-4d", npy_of(np.ones((2, 8, 16, 3), np.float32))),
    environment(
        "npy-huge-shape-header",
        b"\x93NUMPY\x01\x00v\x00{'descr': '<f4', 'fortran_order': False, "
        b"'shape': (90000, 90000, 3), }" + b" " * 50 + b"\n",
    ),
    environment("png-header-20000", hostile.png_header_bomb()),
    environment("png-bomb-20000", hostile.png_real_bomb()),
    environment("png-amplification-4096x2048", hostile.png_black_1bit(4096, 2048)),
    environment("jpeg-header-40000", hostile.jpeg_header_bomb(40000, 40000)),
    environment("gif", b"GIF89a" + bytes(64)),
    environment("svg", b"<svg onload=alert(1)>"),
    environment("empty", b""),
    environment("over-size", hostile.hdr(b"-Y 4 +X 16", bytes(300 * KIB)), status=413),
    get("id-environment-nonhex", f"/api/environments/{BAD_IDS['nonhex']}", field="environment_id"),
    get("id-environment-radiance-long", f"/api/environments/{BAD_IDS['long']}/radiance", field="environment_id"),
    get("id-unknown-environment", "/api/environments/" + "0" * 32, status=404, field="id"),
    get("id-unknown-environment-radiance", "/api/environments/" + "0" * 32 + "/radiance", status=404, field="id"),
    get("query-builtin-environment-unknown", "/api/builtin-environments/beach/radiance", None, "name", 400),
    render_environment("unknown-upload", {"image": "env:" + "0" * 32}, "scene.environment.image", 404),
    render_environment("path", {"image": "/etc/passwd"}, "scene.environment.image"),
    render_environment("file-uri", {"image": "file:///etc/passwd"}, "scene.environment.image"),
    render_environment(
        "data-uri-nan", {"image": environment_uri(exr_of(with_bad_texel(np.nan)))}, "scene.environment.image"
    ),
    render_environment(
        "data-uri-huge-header", {"image": environment_uri(hostile.hdr(b"-Y 9000 +X 9000"))}, "scene.environment.image"
    ),
    render_environment("data-uri-not-base64", {"image": "data:image/x-hdr;base64,@@@"}, "scene.environment.image"),
    render_environment("both-sources", {"image": "env:" + "0" * 32, "builtin": "studio"}, "scene.environment"),
    render_environment("reference-over-pixel-limit", {"builtin": "studio"}, "scene.width", width=300, height=300),
    render_environment("unknown-builtin", {"builtin": "beach"}, "scene.environment.builtin"),
    render_environment("negative-intensity", {"builtin": "studio", "intensity": -1}, "scene.environment.intensity"),
    render_environment(
        "rotation-out-of-range", {"builtin": "studio", "rotation_deg": 1e9}, "scene.environment.rotation_deg"
    ),
    render_environment(
        "unknown-background", {"builtin": "studio", "background": "<b>"}, "scene.environment.background"
    ),
]

CASES = (
    MESH_CASES
    + MATERIAL_CASES
    + ID_CASES
    + QUERY_CASES
    + EXPORT_CASES
    + RENDER_CASES
    + GALLERY_CASES
    + ENVIRONMENT_CASES
)


@pytest.fixture(scope="module")
def corpus_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveServer]:
    root = tmp_path_factory.mktemp("corpus")
    (root / "secret.bin").write_bytes(bytes(36))
    server = start_server(root / "data", LIMITS, workers=1)
    yield server
    server.stop()


@pytest.fixture(scope="module")
def trap() -> Iterator[socket.socket]:
    """A listening socket no request may ever connect to."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    listener.setblocking(False)
    yield listener
    listener.close()


@pytest.fixture(scope="module")
def context(corpus_server: LiveServer, trap: socket.socket) -> dict[str, Any]:
    with corpus_server.new_client() as client:
        stored = client.post("/api/materials", json=material_json(name="corpus baseline"))
    assert stored.status_code == 201, stored.text
    return {
        "material": stored.json()["id"],
        "trap": trap.getsockname()[1],
        "base": corpus_server.url,
        "host": urlsplit(corpus_server.url).netloc,
    }


def send(server: LiveServer, spec: Spec) -> tuple[int, dict[str, str], bytes]:
    """Send a request; raw ones go through http.client so the path reaches the server verbatim."""
    if spec.pop("raw", False):
        parts = urlsplit(server.url)
        connection = http.client.HTTPConnection(parts.hostname, parts.port, timeout=60)
        try:
            connection.request(spec["method"], spec["path"], body=spec.get("content"), headers=spec.get("headers", {}))
            response = connection.getresponse()
            return response.status, {k.lower(): v for k, v in response.getheaders()}, response.read()
        finally:
            connection.close()
    method, path = spec.pop("method"), spec.pop("path")
    with server.new_client() as client:
        response = client.request(method, path, **spec)
    return response.status_code, dict(response.headers), response.content


def test_corpus_is_large_enough() -> None:
    assert len(CASES) >= 40
    assert len({case.name for case in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=str)
def test_hostile_input_is_refused(
    case: Case, corpus_server: LiveServer, context: dict[str, Any], trap: socket.socket
) -> None:
    before = store_counts(corpus_server.data_dir), cache_files(corpus_server.data_dir)
    status, headers, body = send(corpus_server, case.build(context))

    assert 400 <= status < 500, f"{case.name}: {status} {body[:300]!r}"
    if case.status is not None:
        assert status == case.status, body[:300]
    assert headers.get("content-type", "").startswith("application/json"), headers
    answer = json.loads(body)
    assert isinstance(answer.get("error"), str) and answer["error"], answer
    if case.field is not None:
        assert answer.get("field") == case.field, answer
    assert PASSWD_MARK not in body
    assert httpx.get(corpus_server.url + "/healthz", timeout=30).status_code == 200
    assert (store_counts(corpus_server.data_dir), cache_files(corpus_server.data_dir)) == before
    with pytest.raises(BlockingIOError):
        trap.accept()


def test_valid_inputs_still_accepted(corpus_server: LiveServer) -> None:
    """Control, run after the corpus: the same endpoints take well-formed input, so refusals were for cause."""
    with corpus_server.new_client() as client:
        mesh = client.post("/api/meshes", files={"file": ("t.obj", hostile.obj(TRIANGLE, FACES))})
        material = client.post("/api/materials", json=material_json(name="control"))
    assert mesh.status_code == 201, mesh.text
    assert mesh.json()["face_count"] == 1
    assert material.status_code == 201, material.text
    assert store_counts(corpus_server.data_dir)["meshes"] == 1
    with corpus_server.new_client() as client:
        sky = client.post("/api/environments", files={"file": ("sky.exr", GOOD_EXR)})
    assert sky.status_code == 201, sky.text
    assert store_counts(corpus_server.data_dir)["environments"] == 1
