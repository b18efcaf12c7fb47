"""`ndfshade thumbnails`: many materials → PNG thumbnails with one warm renderer."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InputError
from ..render.display import DEFAULT_TONE_MAP, TONE_MAPS


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `thumbnails` subcommand."""
    from ..render.thumbnails import DEFAULT_THUMBNAIL_TIER, THUMBNAIL_MESHES, THUMBNAIL_TIERS

    parser = subparsers.add_parser(
        "thumbnails",
        help="render material thumbnails",
        description="Render a PNG thumbnail of each material (OUT/<name>.png).",
    )
    parser.add_argument("materials", nargs="+", metavar="MATERIAL", help="material JSON files")
    parser.add_argument("--out", required=True, help="output folder (created if missing)")
    parser.add_argument("--size", type=int, default=256, help="width and height in pixels (default: 256)")
    parser.add_argument(
        "--mesh", default="sphere", choices=tuple(THUMBNAIL_MESHES), help="builtin mesh (default: sphere)"
    )
    parser.add_argument(
        "--tier",
        default=DEFAULT_THUMBNAIL_TIER,
        choices=THUMBNAIL_TIERS,
        help="speed/accuracy tier (default: auto, the cheapest GL tier within 40 dB of the reference)",
    )
    parser.add_argument(
        "--tone-map", default=DEFAULT_TONE_MAP, choices=TONE_MAPS, help="display transform (default: neutral)"
    )
    parser.add_argument(
        "--env-samples",
        type=int,
        default=None,
        metavar="N",
        help="the studio environment's sample count (default: auto's choice, else 64)",
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Render every material; a bad one is reported and skipped. Exit 2 if any failed."""
    from tqdm import tqdm

    from ..imageio import write_bytes_atomic
    from ..material import load_material
    from ..render.thumbnails import check_thumbnail_samples, render_thumbnail, thumbnail_scene

    thumbnail_scene(args.size, args.mesh)  # validates size and mesh before any work
    if args.env_samples is not None:
        check_thumbnail_samples(args.env_samples)
    outputs = output_paths(args.materials, Path(args.out))
    try:
        Path(args.out).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create output folder: {exc.strerror or exc}", "out") from None
    failures = 0
    with tqdm(total=len(outputs), unit="material", file=sys.stderr) as progress:
        for source, target in outputs.items():
            try:
                png = render_thumbnail(
                    load_material(source), args.size, args.mesh, args.tier, args.tone_map, env_samples=args.env_samples
                )
                write_bytes_atomic(target, png)
            except InputError as exc:
                failures += 1
                tqdm.write(f"ndfshade thumbnails: error: {source}: {exc}", file=sys.stderr)
            except OSError as exc:
                failures += 1
                tqdm.write(f"ndfshade thumbnails: error: cannot write {target}: {exc.strerror or exc}", file=sys.stderr)
            progress.update(1)
    print(f"wrote {len(outputs) - failures} thumbnail(s) to {args.out}", file=sys.stderr)
    return 2 if failures else 0


def output_paths(materials: list[str], out: Path) -> dict[str, Path]:
    """Material file → OUT/<name>.png, where <name> is the file's stem (or its folder's, for
    `material.json` files as in examples/<name>/material.json). Clashing names are refused."""
    outputs: dict[str, Path] = {}
    taken: dict[Path, str] = {}
    for source in materials:
        path = Path(source)
        name = path.parent.name if path.stem == "material" and path.parent.name else path.stem
        target = out / f"{name}.png"
        if target in taken and taken[target] != source:
            raise InputError(f"{taken[target]} and {source} would both be written to {target}; rename one", "materials")
        taken[target] = source
        outputs[source] = target
    return outputs
