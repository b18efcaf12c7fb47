"""`ndfshade render`: one scene + material → display PNG (and optional raw float32 .npy)."""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace

import numpy as np

from ..errors import InputError
from ..options import DEFAULT_ENV_SAMPLES, ENV_METHODS
from ..pathtrace.defaults import DEFAULT_MAX_DEPTH, DEFAULT_SPP
from ..render.display import DEFAULT_TONE_MAP, TONE_MAPS


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `render` subcommand."""
    parser = subparsers.add_parser(
        "render", help="render a scene with a material", description="Render a scene with a material in one tier."
    )
    parser.add_argument("--scene", required=True, help="scene JSON file")
    parser.add_argument("--material", required=True, help="material JSON file")
    parser.add_argument(
        "--tier",
        default="pixel",
        choices=("ndf", "vertex", "pixel", "reference", "auto", "pathtraced"),
        help="speed/accuracy tier (default: pixel); auto: the cheapest GL tier meeting --budget-db; "
        "pathtraced: Mitsuba 3 path tracing (interreflection, shadows)",
    )
    parser.add_argument(
        "--spp",
        type=int,
        default=DEFAULT_SPP,
        help=f"with --tier pathtraced: paths per pixel (default {DEFAULT_SPP})",
    )
    parser.add_argument(
        "--max-depth",
        type=int,
        default=DEFAULT_MAX_DEPTH,
        help=f"with --tier pathtraced: path vertices at most, 2 = direct light only (default {DEFAULT_MAX_DEPTH})",
    )
    parser.add_argument(
        "--budget-db",
        type=float,
        default=40.0,
        help="with --tier auto: the PSNR against the reference to meet (default: 40)",
    )
    parser.add_argument(
        "--shadowing",
        choices=("on", "off", "ndf"),
        help="override the material's shadowing: on (V-groove), off, or ndf (masking derived from the NDF)",
    )
    parser.add_argument("--fresnel", choices=("on", "off"), help="override the material's Fresnel switch")
    parser.add_argument("--clamp-s", action="store_true", help="seed-faithful: clamp S(l,v) to [0,1]")
    parser.add_argument(
        "--vertex-ndf-coords",
        action="store_true",
        help="seed-faithful: NDF texture coordinates per vertex (vertex tier)",
    )
    parser.add_argument(
        "--env-samples",
        type=int,
        default=DEFAULT_ENV_SAMPLES,
        help=f"GL tiers: NDF importance samples per pixel for the scene's environment (1-1024, "
        f"default {DEFAULT_ENV_SAMPLES})",
    )
    parser.add_argument(
        "--env-method",
        default="sampled",
        choices=ENV_METHODS,
        help="GL tiers: the environment's specular term by importance samples per pixel (sampled, "
        "default) or by a split sum built once per NDF and environment (prefiltered)",
    )
    parser.add_argument(
        "--tone-map",
        default=DEFAULT_TONE_MAP,
        choices=TONE_MAPS,
        help="display transform of the PNG (default: neutral; linear clips, for exact comparisons)",
    )
    parser.add_argument(
        "--explain", action="store_true", help="print the shader variant's defines and why it leaves each term out"
    )
    parser.add_argument("--out", required=True, help="display PNG (×2^exposure, tone map, sRGB)")
    parser.add_argument("--raw", help="also write float32 H×W×4 .npy (linear RGB + coverage, row 0 at top)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Render and write the outputs; prints the time taken."""
    from ..imageio import encode_png8, write_bytes_atomic
    from ..material import load_material
    from ..render import RenderOptions, render
    from ..render.gl_display import display_pixels
    from ..render.shaders import explain
    from ..scene import load_scene

    scene = load_scene(args.scene)
    material = load_material(args.material)
    if args.shadowing == "ndf":
        material = replace(material, shadowing=True, masking="ndf")
    options = RenderOptions(
        tier="pixel" if args.tier == "auto" else "reference" if args.tier == "pathtraced" else args.tier,
        shadowing=None if args.shadowing == "ndf" else _switch(args.shadowing),
        fresnel=_switch(args.fresnel),
        clamp_s=args.clamp_s,
        vertex_ndf_coords=args.vertex_ndf_coords,
        env_samples=args.env_samples,
        env_method=args.env_method,
    )
    if options.vertex_ndf_coords and options.tier != "vertex":
        raise InputError("--vertex-ndf-coords applies to --tier vertex only", "vertex_ndf_coords")
    if args.tier == "auto":
        from ..render.auto import choose_tier

        choice = choose_tier(scene, material, args.budget_db, options=options)
        print(f"auto: {choice.reason}", file=sys.stderr)
        options = choice.applied(options)
    start = time.perf_counter()
    if args.tier == "pathtraced":
        from ..pathtrace.render import render_pathtraced

        image = render_pathtraced(scene, material, options, spp=args.spp, max_depth=args.max_depth)
    else:
        image = render(scene, material, options)
    elapsed = time.perf_counter() - start
    shown_tier = args.tier if args.tier == "pathtraced" else options.tier
    try:
        write_bytes_atomic(args.out, encode_png8(display_pixels(image, scene.exposure, args.tone_map)))
        if args.raw:
            with open(args.raw, "wb") as handle:
                np.save(handle, image.astype(np.float32))
    except OSError as exc:
        raise InputError(f"cannot write output: {exc.strerror or exc} ({exc.filename})") from None
    print(
        f"rendered {scene.width}×{scene.height} {shown_tier} in {elapsed * 1000:.0f} ms → {args.out}",
        file=sys.stderr,
    )
    if args.explain:
        _print_explanation(explain(scene, material, options))
    return 0


def _print_explanation(explained: dict[str, list[str]]) -> None:
    """The variant on one line, then one line per left-out term (stdout)."""
    print("variant: " + (", ".join(explained["defines"]) or "none (reference: every term, float64)"))
    for reason in explained["reasons"] or ["nothing left out"]:
        print(reason)


def _switch(value: str | None) -> bool | None:
    return None if value is None else value == "on"
