"""`ndfshade export`: a material on a mesh as glTF 2.0 binary (.glb), and back (`--restore`)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..pathtrace.defaults import DEFAULT_MAX_DEPTH, DEFAULT_SPP
from ..scene import MESH_PARAMETERS


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `export` subcommand."""
    parser = subparsers.add_parser(
        "export",
        help="write a material on a mesh as glTF 2.0 (.glb)",
        description="The mesh with normals, UVs and tangents and a PBR approximation of the "
        "material (roughness and KHR_materials_anisotropy from the GGX fit of "
        "the NDF); the whole material rides in the material's extras. With "
        "--restore, read such a .glb and write the material JSON back.",
    )
    parser.add_argument("material", help="material JSON file (with --restore: the .glb to read)")
    parser.add_argument(
        "--mesh",
        default="sphere",
        help=f"a builtin mesh ({', '.join(MESH_PARAMETERS)}) or a mesh file (OBJ, PLY, STL, OFF, GLB, glTF)",
    )
    parser.add_argument("--restore", action="store_true", help="read a .glb and write its ndfshade material JSON")
    parser.add_argument("--out", help="the .glb to write (with --restore: the material JSON)")
    parser.add_argument(
        "--mitsuba",
        metavar="DIR",
        help="instead of a .glb, write a Mitsuba 3 scene folder: mesh, material and NDF texture, scene.py and "
        "render.py (python DIR/render.py renders it)",
    )
    parser.add_argument("--scene", help="with --mitsuba: the scene JSON (camera, lights, environment) to export")
    parser.add_argument("--spp", type=int, default=DEFAULT_SPP, help=f"with --mitsuba: paths per pixel ({DEFAULT_SPP})")
    parser.add_argument(
        "--max-depth", type=int, default=DEFAULT_MAX_DEPTH, help=f"with --mitsuba: path length ({DEFAULT_MAX_DEPTH})"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Export (or restore) and write the file."""
    from ..errors import InputError
    from ..exchange.glb import read_glb, write_glb
    from ..material import load_material
    from ..mesh.build import build_mesh
    from ..scene import parse_scene

    if args.mitsuba is not None:
        return _export_mitsuba(args)
    if args.out is None:
        raise InputError("--out is required (or --mitsuba DIR)", "--out")
    out = Path(args.out)
    if args.restore:
        try:
            data = Path(args.material).read_bytes()
        except OSError as exc:
            raise InputError(f"cannot read {args.material!r}: {exc.strerror or exc}") from None
        material = read_glb(data)
        _write(out, json.dumps(material.to_json(), indent=1).encode("utf-8"))
        print(f"{out}: material {material.name!r}, id {material.content_id()}")
        return 0
    material = load_material(args.material)
    spec = {"builtin": args.mesh} if args.mesh in MESH_PARAMETERS else {"path": str(Path(args.mesh).resolve())}
    try:
        mesh = build_mesh(parse_scene({"mesh": spec}, base_dir=Path.cwd()).mesh)
    except InputError as exc:
        raise InputError(exc.message, "--mesh") from None
    data = write_glb(material, mesh)
    _write(out, data)
    print(
        f"{out}: {len(data)} bytes, {len(mesh.vertices)} vertices, {len(mesh.faces)} triangles, "
        f"material id {material.content_id()}"
    )
    return 0


def _write(path: Path, data: bytes) -> None:
    from ..errors import InputError

    try:
        path.write_bytes(data)
    except OSError as exc:
        raise InputError(f"cannot write {str(path)!r}: {exc.strerror or exc}", "--out") from None


def _export_mitsuba(args: argparse.Namespace) -> int:
    """`--mitsuba DIR`: the material on the mesh (or in the scene of --scene) as a Mitsuba 3 folder."""
    from dataclasses import replace

    from ..environment.lighting import resolve_environment
    from ..errors import InputError
    from ..material import load_material
    from ..mesh.build import build_mesh
    from ..options import RenderOptions
    from ..pathtrace.export import export_mitsuba
    from ..scene import Scene, load_scene, parse_scene

    material = load_material(args.material)
    scene = load_scene(args.scene) if args.scene else Scene()
    if args.scene is None or args.mesh != "sphere":
        spec = {"builtin": args.mesh} if args.mesh in MESH_PARAMETERS else {"path": str(Path(args.mesh).resolve())}
        try:
            scene = replace(scene, mesh=parse_scene({"mesh": spec}, base_dir=Path.cwd()).mesh)
        except InputError as exc:
            raise InputError(exc.message, "--mesh") from None
    environment = None if scene.environment is None else resolve_environment(scene.environment)
    folder = Path(args.mitsuba)
    try:
        written = export_mitsuba(
            folder, scene, material, RenderOptions(), build_mesh(scene.mesh), environment, args.spp, args.max_depth
        )
    except OSError as exc:
        raise InputError(f"cannot write {str(folder)!r}: {exc.strerror or exc}", "--mitsuba") from None
    print(f"{folder}: {', '.join(path.name for path in written)}; render with: python {folder / 'render.py'}")
    return 0
