"""`ndfshade export`: a material on a mesh as glTF 2.0 binary (.glb), and back (`--restore`)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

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
    parser.add_argument("--out", required=True, help="the .glb to write (with --restore: the material JSON)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Export (or restore) and write the file."""
    from ..errors import InputError
    from ..exchange.glb import read_glb, write_glb
    from ..material import load_material
    from ..mesh.build import build_mesh
    from ..scene import parse_scene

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
