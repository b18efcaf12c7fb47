"""`ndfshade fit`: fit anisotropic GGX and Beckmann NDFs to a material's painted NDF."""

from __future__ import annotations

import argparse
import json

from ..analysis.fit import MODELS


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `fit` subcommand."""
    parser = subparsers.add_parser(
        "fit",
        help="fit analytic NDFs to a material's NDF",
        description="Least-squares fit of anisotropic GGX and Beckmann "
        "(alpha_x, alpha_y, rotation) to the normalized painted NDF, "
        "with the relative L2 error of p and the PSNR of a render of the "
        "fit against the painting.",
    )
    parser.add_argument("material", help="material JSON file")
    parser.add_argument("--model", choices=MODELS + ("all",), default="all")
    parser.add_argument("--render-size", type=int, default=96, help="size of the PSNR renders (0: skip them)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Fit, optionally render, print."""
    from ..analysis.fit import fit_material, render_psnr
    from ..errors import InputError
    from ..material import load_material

    if not 0 <= args.render_size <= 1024:
        raise InputError("must be 0 to 1024", "--render-size")
    material = load_material(args.material)
    fits = fit_material(material, MODELS if args.model == "all" else (args.model,))
    rows = [
        fit.to_json() | ({"render_psnr_db": render_psnr(material, fit, args.render_size)} if args.render_size else {})
        for fit in fits
    ]
    if args.json:
        print(json.dumps({"material": material.name, "fits": rows}, indent=1))
        return 0
    for row in rows:
        psnr = f"  render PSNR {row['render_psnr_db']:.2f} dB" if "render_psnr_db" in row else ""
        print(
            f"{row['model']:9s} alpha_x {row['alpha_x']:.5g}  alpha_y {row['alpha_y']:.5g}  "
            f"rotation {row['rotation_deg']:.4g} deg  relative L2 {row['relative_l2']:.4g}{psnr}"
        )
    return 0
