"""`ndfshade infer`: paint by example — the NDF that explains a target image of a known scene, or a
MERL measured BRDF (docs/model.md, "Paint by example")."""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError

if TYPE_CHECKING:
    from ..material import Material


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `infer` subcommand."""
    parser = subparsers.add_parser(
        "infer",
        help="recover the NDF from an image of a known scene, or from MERL data",
        description="Solve for the NDF bitmap: from --image (with --scene and --material: a non-negative "
        "least squares over the lit pixels with a smoothness prior, reference tier) or from --merl (a MERL "
        "isotropic BRDF, fitted over the half angle with the model's S, kd and ks fitted). Writes the "
        "material with the recovered NDF and prints residual, coverage and the re-render's PSNR.",
    )
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument(
        "--image",
        help="target: .npy H×W×3 linear (H×W×4: alpha > 0.5 marks the pixels to use, as render --raw writes), "
        ".exr, .hdr, or an sRGB PNG/JPEG of the scene rendered with --tone-map linear",
    )
    source.add_argument("--merl", help="MERL isotropic BRDF (.binary: int32 90, 90, 180, then doubles)")
    parser.add_argument("--scene", help="scene JSON of the target (mesh, camera, lights, size); with --image")
    parser.add_argument(
        "--material",
        help="material JSON giving ka, kd, ks, f0 and the switches (its NDF is replaced); required with "
        "--image; with --merl its f0, switches and convention (default: microfacet, V-groove, Fresnel f0 0.04)",
    )
    parser.add_argument(
        "--sphere",
        help="CX,CY,R: the target is a photo of a sphere, this circle (pixels, from the top left) around it; "
        "the scene's directional lights light it in view space (x right, y up, z to the camera), its mesh "
        "and camera are not used, the image may have any size",
    )
    parser.add_argument("--mask", help="PNG or .npy of the scene's size: white pixels are used (with --image)")
    parser.add_argument("--size", type=int, default=128, help="side of the recovered NDF bitmap (8-1024, default 128)")
    parser.add_argument(
        "--smooth",
        type=float,
        help="weight of the smoothness prior relative to the data's column norms (default 0.01; with --image)",
    )
    parser.add_argument("--out", required=True, help="material JSON to write (NDF embedded as 16-bit PNG)")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Infer, write the material, print the report."""
    from ..imageio import write_bytes_atomic

    if not 8 <= args.size <= 1024:
        raise InputError("must be 8 to 1024", "--size")
    if args.smooth is not None and not 0.0 <= args.smooth <= 1e3:
        raise InputError("must be 0 to 1000", "--smooth")
    report, material = _from_image(args) if args.image else _from_merl(args)
    try:
        write_bytes_atomic(args.out, (json.dumps(material.to_json(), indent=1) + "\n").encode("utf-8"))
    except OSError as exc:
        raise InputError(f"cannot write output: {exc.strerror or exc} ({exc.filename})") from None
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        for key, value in report.items():
            print(f"{key}: {value:.6g}" if isinstance(value, float) else f"{key}: {value}")
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


def _from_image(args: argparse.Namespace) -> tuple[dict, "Material"]:
    from ..infer.image import infer_from_image
    from ..infer.solve import DEFAULT_SMOOTH
    from ..infer.target import load_mask, load_target
    from ..material import load_material
    from ..scene import load_scene

    if args.scene is None:
        raise InputError("is required with --image", "--scene")
    if args.material is None:
        raise InputError("is required with --image", "--material")
    scene = load_scene(args.scene)
    material = load_material(args.material)
    sphere = None if args.sphere is None else _circle(args.sphere)
    if sphere is None:
        target = load_target(args.image, scene.height, scene.width, scene.exposure)
    else:
        target = load_target(args.image, None, None, scene.exposure)
    height, width = target.radiance.shape[:2]
    mask = None if args.mask is None else load_mask(args.mask, height, width)
    smooth = DEFAULT_SMOOTH if args.smooth is None else args.smooth
    result = infer_from_image(scene, material, target, mask, args.size, smooth, sphere)
    report = {
        "pixels used": result.used_pixels,
        "pixels clipped (left out)": result.clipped_pixels,
        "relative residual": result.solution.relative_residual,
        "smoothness weight (relative, absolute)": f"{smooth:g}, {result.solution.smooth_weight:.4g}",
        "disk fraction constrained": result.disk_fraction,
        "texels filled by the prior": result.filled_texels,
        "ks (scaled by normalization)": ", ".join(f"{k:.5g}" for k in result.material.ks),
        "re-render PSNR (dB, reference tier, used pixels)": result.psnr_db,
    }
    return report, result.material


def _circle(text: str) -> tuple[float, float, float]:
    """CX,CY,R as three finite numbers, R > 0."""
    try:
        cx, cy, radius = (float(part) for part in text.split(","))
    except ValueError:
        raise InputError("must be CX,CY,R (three numbers, pixels)", "--sphere") from None
    if not all(np.isfinite((cx, cy, radius))) or radius <= 0:
        raise InputError("must be finite with R > 0", "--sphere")
    return cx, cy, radius


def _from_merl(args: argparse.Namespace) -> tuple[dict, "Material"]:
    from ..infer.measured import infer_from_merl
    from ..infer.merl import load_merl
    from ..material import load_material

    for name in ("scene", "mask", "smooth", "sphere"):
        if getattr(args, name) is not None:
            raise InputError("applies to --image only", f"--{name}")
    material = None if args.material is None else load_material(args.material)
    result = infer_from_merl(load_merl(args.merl), material, args.size)
    report = {
        "samples fitted": result.samples,
        "relative residual": result.relative_residual,
        "kd": ", ".join(f"{k:.5g}" for k in result.material.kd),
        "ks": ", ".join(f"{k:.5g}" for k in result.material.ks),
    } | {f"{fit.model} alpha": float(np.sqrt(fit.alpha_x * fit.alpha_y)) for fit in result.fits}
    return report, result.material
