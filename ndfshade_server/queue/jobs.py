"""The work done in worker processes: decoding uploads, packing meshes, thumbnails, float renders.

Two roles (see `pool`): *ingest* workers decode and validate what clients send (material
images, mesh files) and pack mesh buffers; *render* workers hold one warm GL renderer each and
draw. Either way the server process never decodes an untrusted image or mesh: a slow decode
costs a worker (bounded by the job timeout) instead of the server's event loop, and a crash
costs one job. Arguments and results are plain JSON-like values and bytes.
"""

from __future__ import annotations

import time
from typing import Any, Callable

from ndfshade_core.errors import InputError

from .progress import Reporter

ROLES = ("ingest", "render")
REPORTING = frozenset({"pathtraced", "infer_job"})
"""The kinds of job that take a `report` (`progress.Reporter`): long jobs, their worker hands them one."""
COOPERATIVE = REPORTING | {"render", "auto", "fit", "infer"}
"""The kinds that stop by themselves when asked (cooperative cancellation): each is handed a `report`, which
raises JobCancelled at its next checkpoint; those outside REPORTING send no progress through it."""


def warm_up(role: str) -> None:
    """Import what the role needs once per process; render workers also create their GL renderer."""
    import trimesh  # noqa: F401

    import ndfshade_core.material  # noqa: F401
    import ndfshade_core.mesh.ingest  # noqa: F401

    if role == "render":
        from ndfshade_core.render.gl import warm_renderer

        warm_renderer()


def ingest_material(material: dict, max_pixels: int) -> dict:
    """Validate material JSON (decoding its images): ``{"id": content id, "document": canonical JSON}``."""
    from ndfshade_core.material import parse_material

    parsed = parse_material(material, max_pixels=max_pixels)
    return {"id": parsed.content_id(), "document": parsed.to_json()}


def ingest_mesh(mesh_file: dict) -> dict:
    """Validate an upload (`mesh_file` as `_uploaded_mesh` reads it): ``{"id", "vertex_count",
    "face_count", "resources"}``, where the id covers only the resources the mesh file uses."""
    mesh, kept = _uploaded_mesh(mesh_file, with_upload=True)
    return {
        "id": kept.content_id(),
        "vertex_count": int(len(mesh.vertices)),
        "face_count": int(len(mesh.faces)),
        "resources": [name for name, _ in kept.resources],
    }


def pack_uploaded(mesh_file: dict, attributes: list[str], tangent_axis: list[float]) -> bytes:
    """Packed buffers (ndfshade.mesh/1) of an uploaded mesh, with those of `attributes` it has
    (`uv` is left out of a mesh without texture coordinates; the header lists what is there)."""
    from ndfshade_core.mesh.ingest import pack_mesh

    mesh = _uploaded_mesh(mesh_file)
    present = [name for name in attributes if name != "uv" or mesh.uvs is not None]
    return pack_mesh(mesh, tuple(present), tangent_axis=tangent_axis)


def ingest_environment(data: bytes, decoding: dict) -> dict:
    """Decode an uploaded environment image whole under `decoding` (`Limits.environment_decoding`), so a
    stored one is known to decode: ``{"id": content id of its bytes, "format", "width", "height",
    "warnings"}``, the size that of the equirectangular radiance (a cube map's is not its file's)."""
    import hashlib

    from ndfshade_core.environment.cubemap import layout_warnings
    from ndfshade_core.environment.load import decode_environment_bytes, probe_environment

    try:
        info = probe_environment(data, **decoding)
        height, width = decode_environment_bytes(data, **decoding).shape[:2]
    except InputError as exc:
        raise InputError(exc.message, "file") from None
    return {
        "id": hashlib.sha256(data).hexdigest()[:32],
        "format": info.format,
        "width": width,
        "height": height,
        "warnings": layout_warnings(width, height),
    }


def environment_radiance(decoding: dict, data: bytes | None = None, builtin: str | None = None) -> bytes:
    """An uploaded (`data`) or builtin environment's radiance packed as ndfshade.image/1: a 4-byte
    little-endian header length, the JSON header, then float32 H×W×3 linear RGB, row 0 at +Y."""
    import json

    import numpy as np

    from ndfshade_core.environment.builtin import builtin_radiance
    from ndfshade_core.environment.load import decode_environment_bytes

    if data is not None:
        radiance = decode_environment_bytes(data, **decoding)
    elif builtin is not None:
        radiance = builtin_radiance(builtin)
    else:
        raise ValueError("an environment job needs the uploaded bytes or a builtin's name")
    header = json.dumps(
        {
            "format": "ndfshade.image/1",
            "width": int(radiance.shape[1]),
            "height": int(radiance.shape[0]),
            "channels": 3,
            "dtype": "float32",
        },
        sort_keys=True,
        separators=(",", ":"),
    ).encode()
    return len(header).to_bytes(4, "little") + header + np.ascontiguousarray(radiance, dtype="<f4").tobytes()


def environment_preview(decoding: dict, data: bytes | None = None, builtin: str | None = None) -> bytes:
    """A small tone-mapped PNG of an uploaded (`data`) or builtin environment (render.environment_preview)."""
    from ndfshade_core.environment.builtin import builtin_radiance
    from ndfshade_core.environment.load import decode_environment_bytes
    from ndfshade_core.render.environment_preview import environment_preview as preview

    if data is not None:
        return preview(decode_environment_bytes(data, **decoding))
    if builtin is not None:
        return preview(builtin_radiance(builtin))
    raise ValueError("an environment preview needs the uploaded bytes or a builtin's name")


def library_thumbnail(entry_id: str, size: int) -> bytes:
    """PNG bytes of a library material (ndfshade_core.library) on the sphere's thumbnail scene in tier
    `LIBRARY_THUMBNAIL_TIER` (auto's reference search costs ~10 s a thumbnail on llvmpipe, pixel ~0.3 s)."""
    from ndfshade_core.library import LIBRARY_THUMBNAIL_TIER, library_material
    from ndfshade_core.render.thumbnails import render_thumbnail

    return render_thumbnail(library_material(entry_id), size, tier=LIBRARY_THUMBNAIL_TIER)


def pack_builtin(mesh: dict, attributes: list[str], tangent_axis: list[float]) -> bytes:
    """Packed buffers of a builtin mesh; `mesh` is scene JSON's ``{"builtin": name, ...params}``."""
    from ndfshade_core.mesh.build import build_mesh
    from ndfshade_core.mesh.ingest import pack_mesh
    from ndfshade_core.scene import parse_scene

    built = build_mesh(parse_scene({"mesh": mesh}).mesh)
    return pack_mesh(built, tuple(attributes), tangent_axis=tangent_axis)


def thumbnail(
    material: dict,
    size: int,
    mesh: str,
    tier: str,
    max_pixels: int,
    tone_map: str = "neutral",
    mesh_file: dict | None = None,
    env_samples: int | None = None,
) -> bytes:
    """PNG bytes of a stored material on a thumbnail scene, `size`² pixels, rendered in `tier` with the
    environment's `env_samples` (None: auto's or the default), shown through `tone_map`
    (static/shaders/display.glsl); on the uploaded mesh `mesh_file` when given (`mesh` is then its id)."""
    from ndfshade_core.material import parse_material
    from ndfshade_core.render.thumbnails import render_thumbnail

    uploaded = None if mesh_file is None else nested("mesh", _uploaded_mesh, mesh_file)
    return render_thumbnail(
        parse_material(material, max_pixels=max_pixels), size, mesh, tier, tone_map, uploaded, env_samples
    )


def render(
    scene: dict,
    material: dict,
    tier: str,
    clamp_s: bool,
    vertex_ndf_coords: bool,
    max_pixels: int,
    mesh_file: dict | None = None,
    budget_db: float | None = None,
    environment_file: dict | None = None,
    env_samples: int = 64,
    env_method: str = "sampled",
    report: Reporter | None = None,
) -> dict:
    """A float32 H×W×4 render: ``{"width", "height", "tier", "render_ms", "variant", "auto", "pixels": bytes}``,
    `variant` being `shaders.explain` of it (defines and the reasons for each left-out term);
    tier "auto" renders in `auto.choose_tier`'s tier for `budget_db`, which `auto` describes (else None).

    `mesh_file` (as `_uploaded_mesh` reads it) supplies the
    uploaded mesh a scene names by id, `environment_file` (``{"data", "decoding"}``, `decoding` being
    `Limits.environment_decoding`, which also bounds `data:` environments) the uploaded environment. Input errors name
    fields from the request's top. A reference render checks `report` between blocks of pixels (it stops when asked).
    """
    import numpy as np

    from ndfshade_core.material import parse_material
    from ndfshade_core.render import RenderOptions
    from ndfshade_core.render import render as render_scene
    from ndfshade_core.render.radiance_bound import check_radiance_bound
    from ndfshade_core.render.shaders import explain
    from ndfshade_core.scene import parse_scene

    parsed_scene = nested("scene", parse_scene, scene)
    parsed_material = nested("material", parse_material, material, None, max_pixels)
    options = RenderOptions(
        tier="pixel" if tier == "auto" else tier,
        clamp_s=clamp_s,
        vertex_ndf_coords=vertex_ndf_coords,
        env_samples=env_samples,
        env_method=env_method,
    )
    began = time.perf_counter()
    mesh = _scene_mesh(parsed_scene, mesh_file)
    checkpoint = None if report is None else report.check
    choice = None
    environment = _scene_environment(parsed_scene, environment_file)
    nested("scene", check_radiance_bound, parsed_scene, parsed_material, environment)
    if tier == "auto":
        if budget_db is None:
            raise ValueError("tier auto needs budget_db (http.models.RenderRequest.options sets it)")
        from ndfshade_core.render.auto import choose_tier

        choice = choose_tier(
            parsed_scene, parsed_material, budget_db, mesh, options, environment=environment, checkpoint=checkpoint
        )
        options = choice.applied(options)
    image = render_scene(
        parsed_scene, parsed_material, options, mesh=mesh, environment=environment, checkpoint=checkpoint
    )
    elapsed_ms = (time.perf_counter() - began) * 1000.0
    pixels = np.ascontiguousarray(image, dtype="<f4")
    return {
        "width": int(pixels.shape[1]),
        "height": int(pixels.shape[0]),
        "tier": options.tier,
        "render_ms": round(elapsed_ms, 3),
        "variant": explain(parsed_scene, parsed_material, options, mesh),
        "auto": None if choice is None else choice.to_json(),
        "pixels": pixels.tobytes(),
    }


def pathtraced(
    scene: dict,
    material: dict,
    spp: int,
    max_depth: int,
    chunk_rays: int,
    tone_map: str,
    max_pixels: int,
    report: Reporter,
    mesh_file: dict | None = None,
    environment_file: dict | None = None,
) -> dict:
    """The scene path traced (`ndfshade render --tier pathtraced`), `report`ing after each chunk of
    samples (which raises to stop it): ``{"width", "height", "render_ms", "variant", "npy", "exr",
    "png"}``, the float32 H×W×4 image as .npy and OpenEXR bytes and the display PNG (`tone_map`)."""
    import io

    import numpy as np

    from ndfshade_core.imageio import encode_exr, encode_png8
    from ndfshade_core.material import parse_material
    from ndfshade_core.pathtrace.render import render_pathtraced
    from ndfshade_core.pathtrace.variant import select_variant
    from ndfshade_core.render.gl_display import display_pixels
    from ndfshade_core.render.radiance_bound import check_radiance_bound
    from ndfshade_core.scene import parse_scene

    report(0.0, "preparing the scene")
    parsed_scene = nested("scene", parse_scene, scene)
    parsed_material = nested("material", parse_material, material, None, max_pixels)
    began = time.perf_counter()
    mesh = _scene_mesh(parsed_scene, mesh_file)
    environment = _scene_environment(parsed_scene, environment_file)
    nested("scene", check_radiance_bound, parsed_scene, parsed_material, environment)
    image = render_pathtraced(
        parsed_scene,
        parsed_material,
        spp=spp,
        max_depth=max_depth,
        mesh=mesh,
        environment=environment,
        progress=lambda done, asked: report(done / asked, f"{done} of {asked} samples per pixel"),
        chunk_rays=chunk_rays,
    )
    elapsed_ms = (time.perf_counter() - began) * 1000.0
    raw = io.BytesIO()
    np.save(raw, image)
    return {
        "width": int(image.shape[1]),
        "height": int(image.shape[0]),
        "render_ms": round(elapsed_ms, 3),
        "variant": select_variant(),
        "npy": raw.getvalue(),
        "exr": encode_exr(image),
        "png": encode_png8(display_pixels(image, parsed_scene.exposure, tone_map)),
    }


def auto(
    scene: dict,
    material: dict,
    budget_db: float,
    clamp_s: bool,
    max_pixels: int,
    mesh_file: dict | None = None,
    environment_file: dict | None = None,
    report: Reporter | None = None,
) -> dict:
    """`auto.choose_tier`'s decision for a scene (`AutoChoice.to_json`, with the environment's N where
    one is sampled) and the time it took, without rendering the image; its reference renders check `report`."""
    from ndfshade_core.material import parse_material
    from ndfshade_core.render import RenderOptions
    from ndfshade_core.render.auto import choose_tier
    from ndfshade_core.scene import parse_scene

    parsed_scene = nested("scene", parse_scene, scene)
    parsed_material = nested("material", parse_material, material, None, max_pixels)
    mesh = _scene_mesh(parsed_scene, mesh_file)
    began = time.perf_counter()
    environment = _scene_environment(parsed_scene, environment_file)
    choice = choose_tier(
        parsed_scene,
        parsed_material,
        budget_db,
        mesh,
        RenderOptions(clamp_s=clamp_s),
        environment=environment,
        checkpoint=None if report is None else report.check,
    )
    return choice.to_json() | {"decide_ms": round((time.perf_counter() - began) * 1000.0, 3)}


def masking(material: dict, max_pixels: int) -> dict:
    """The G1 table of a material's NDF (`Material.masking_table`): ``{"angles_deg", "g1"}``; for an
    anisotropic NDF also ``"azimuths_deg"`` and ``"g1_by_azimuth"`` (rows by angle), ``g1`` then their mean."""
    from ndfshade_core.material import parse_material
    from ndfshade_core.shading import MASKING_ANGLES_DEG, masking_by_azimuth

    parsed = nested("material", parse_material, material, None, max_pixels)
    table = parsed.masking_table()
    answer = {"angles_deg": [float(a) for a in MASKING_ANGLES_DEG]}
    if not masking_by_azimuth(table):
        return answer | {"g1": list(table)}
    count = len(table[0])
    return answer | {
        "g1": [sum(row) / count for row in table],
        "azimuths_deg": [360.0 * j / count for j in range(count)],
        "g1_by_azimuth": [list(row) for row in table],
    }


def _scene_mesh(parsed_scene: Any, mesh_file: dict | None) -> Any:
    """The scene's mesh: its builtin built, or the upload `mesh_file` decoded (errors name scene.mesh)."""
    from ndfshade_core.mesh.build import build_mesh

    return build_mesh(parsed_scene.mesh) if mesh_file is None else nested("scene.mesh", _uploaded_mesh, mesh_file)


def _scene_environment(parsed_scene: Any, environment_file: dict | None) -> Any:
    """The scene's environment decoded under the server's limits (None without one; errors name scene)."""
    if parsed_scene.environment is None:
        return None
    return nested("scene", _environment, parsed_scene.environment, environment_file)


def _environment(spec: Any, environment_file: dict | None) -> Any:
    """The scene's environment decoded under the server's limits (an upload from its stored bytes)."""
    from ndfshade_core.environment.lighting import resolve_environment
    from ndfshade_core.environment.load import decode_environment_bytes, load_radiance

    decoding = (environment_file or {}).get("decoding", {})
    data = (environment_file or {}).get("data")
    radiance = (
        decode_environment_bytes(data, **decoding) if data is not None else load_radiance(spec, decoding=decoding)
    )
    return resolve_environment(spec, radiance=radiance)


def nested(prefix: str, parse: Callable[..., Any], *args: Any) -> Any:
    """Run a core parser on one part of a request, naming fields from the request's top."""
    try:
        return parse(*args)
    except InputError as exc:
        raise InputError(exc.message, f"{prefix}.{exc.field}" if exc.field else prefix) from None


def _uploaded_mesh(mesh_file: dict, with_upload: bool = False) -> Any:
    """The MeshData of an upload under the server's limits, parsed once per worker (LRU by content id).

    `mesh_file` is ``{"file_type", "data", "max_bytes", "max_triangles", "max_parts"}`` with type and
    bytes as the store keeps them (`ndfshade_core.mesh.upload`); `with_upload` also returns the
    upload, keeping only the resources it used.
    """
    from ndfshade_core.mesh.ingest import MeshLimits, load_upload_cached
    from ndfshade_core.mesh.upload import from_stored

    limits = MeshLimits(
        max_bytes=mesh_file["max_bytes"], max_triangles=mesh_file["max_triangles"], max_parts=mesh_file["max_parts"]
    )
    mesh, kept = load_upload_cached(from_stored(mesh_file["file_type"], mesh_file["data"]), limits)
    return (mesh, kept) if with_upload else mesh


FIT_RENDER_SIZE = 64


def fit(material: dict, max_pixels: int, report: Reporter | None = None) -> dict:
    """Anisotropic GGX and Beckmann fits of a material's NDF (`ndfshade_core.analysis.fit`),
    each with its relative L2 error and the PSNR of a FIT_RENDER_SIZE² reference render of it
    against the painting (null where the two are identical); `report` is checked between solver steps."""
    import math

    from ndfshade_core.analysis.fit import MODELS, fit_material, render_psnr
    from ndfshade_core.material import parse_material

    parsed = nested("material", parse_material, material, None, max_pixels)
    checkpoint = None if report is None else report.check
    fits = []
    for result in nested("material", fit_material, parsed, MODELS, checkpoint):
        psnr = render_psnr(parsed, result, FIT_RENDER_SIZE, checkpoint)
        fits.append(result.to_json() | {"render_psnr_db": psnr if math.isfinite(psnr) else None})
    return {"fits": fits}


def export_glb(
    material: dict, max_pixels: int, max_triangles: int, mesh: dict | None = None, mesh_file: dict | None = None
) -> bytes:
    """The .glb of a stored material (`ndfshade_core.exchange.glb`) on the builtin mesh `mesh`
    (scene JSON's ``{"builtin": name, ...}``) or on the uploaded `mesh_file`; over
    `max_triangles` it is refused naming `mesh`."""
    from ndfshade_core.exchange.glb import write_glb
    from ndfshade_core.material import parse_material
    from ndfshade_core.mesh.build import build_mesh
    from ndfshade_core.scene import parse_scene

    parsed = parse_material(material, max_pixels=max_pixels)
    built = (
        nested("mesh", _uploaded_mesh, mesh_file)
        if mesh_file is not None
        else build_mesh(parse_scene({"mesh": mesh}).mesh)
    )
    return write_glb(parsed, built, max_triangles)


def infer(
    scene: dict,
    material: dict,
    image: bytes,
    mask: bytes | None,
    size: int,
    smooth: float,
    max_pixels: int,
    sphere: list[float] | None = None,
    max_target_pixels: int | None = None,
    report: Reporter | None = None,
) -> dict:
    """Paint by example (`ndfshade_core.infer.image`): the material whose NDF makes the reference tier
    reproduce `image` (a target's file bytes) of `scene`, or of a photographed sphere inside the
    circle `sphere` (a target of any size up to `max_target_pixels`), with the solve's report; as the
    long job ``infer_job`` it `report`s each step of the solve."""
    from ndfshade_core.infer.image import infer_from_image
    from ndfshade_core.infer.target import decode_mask, decode_target
    from ndfshade_core.material import parse_material
    from ndfshade_core.scene import parse_scene

    parsed_scene = nested("scene", parse_scene, scene)
    parsed = nested("material", parse_material, material, None, max_pixels)
    if sphere is None:
        target = decode_target(image, parsed_scene.height, parsed_scene.width, parsed_scene.exposure)
    else:
        target = decode_target(image, None, None, parsed_scene.exposure, max_pixels=max_target_pixels)
    height, width = target.radiance.shape[:2]
    selected = None if mask is None else decode_mask(mask, height, width)
    circle = None if sphere is None else (sphere[0], sphere[1], sphere[2])
    result = infer_from_image(parsed_scene, parsed, target, selected, size, smooth, circle, report)
    return {
        "material": result.material.to_json(),
        "report": {
            "pixels_used": result.used_pixels,
            "pixels_clipped": result.clipped_pixels,
            "relative_residual": result.solution.relative_residual,
            "smooth": smooth,
            "disk_fraction_constrained": result.disk_fraction,
            "texels_filled": result.filled_texels,
            "psnr_db": result.psnr_db,
        },
    }


def infer_merl(data: bytes, size: int, shadowing: bool = True) -> dict:
    """`ndfshade infer --merl` of a MERL file's bytes with the default terms (`infer.measured`), V-groove
    G or none: the fitted material and its report (samples, residual, GGX and Beckmann α)."""
    import math
    from dataclasses import replace

    from ndfshade_core.infer.measured import DEFAULT_MATERIAL, infer_from_merl
    from ndfshade_core.infer.merl import decode_merl

    result = infer_from_merl(decode_merl(data, "file"), replace(DEFAULT_MATERIAL, shadowing=shadowing), size)
    return {
        "material": result.material.to_json(),
        "report": {
            "samples": result.samples,
            "relative_residual": result.relative_residual,
            "alpha": {fit.model: math.sqrt(fit.alpha_x * fit.alpha_y) for fit in result.fits},
        },
    }


JOBS: dict[str, dict[str, Callable[..., Any]]] = {
    "ingest": {
        "ingest_material": ingest_material,
        "ingest_mesh": ingest_mesh,
        "pack_uploaded": pack_uploaded,
        "pack_builtin": pack_builtin,
        "ingest_environment": ingest_environment,
        "environment_radiance": environment_radiance,
    },
    "render": {
        "thumbnail": thumbnail,
        "library_thumbnail": library_thumbnail,
        "environment_preview": environment_preview,
        "render": render,
        "pathtraced": pathtraced,
        "fit": fit,
        "auto": auto,
        "masking": masking,
        "export_glb": export_glb,
        "infer": infer,
        "infer_job": infer,
        "infer_merl": infer_merl,
    },
}
