"""`ndfshade normalize`: an NDF image → normalized float32 .npy, printing scale and integral."""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import InputError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `normalize` subcommand."""
    parser = subparsers.add_parser(
        "normalize", help="normalize an NDF image", description="Normalize an NDF bitmap so ∫∫_disk p dx dy = 1."
    )
    parser.add_argument("image", help="NDF image (PNG 8/16-bit, .npy, TIFF)")
    parser.add_argument("--mode", default="luminance", choices=("luminance", "per-channel", "none"))
    parser.add_argument("--encoding", default="linear", choices=("linear", "srgb"))
    parser.add_argument("--out", required=True, help="output .npy (float32 H×W×3)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Normalize, write, and print scale, integral and peak."""
    from ..ndf import load_ndf, normalize_ndf

    result = normalize_ndf(load_ndf(args.image, encoding=args.encoding), args.mode)
    try:
        with open(args.out, "wb") as handle:
            np.save(handle, result.data.astype(np.float32))
    except OSError as exc:
        raise InputError(f"cannot write output: {exc.strerror or exc} ({exc.filename})") from None
    scale = " ".join(f"{s:.9g}" for s in result.scale)
    integral = " ".join(f"{s:.9g}" for s in result.integral)
    print(f"scale: {scale}\nintegral: {integral}\npeak: {result.peak:.9g}")
    return 0
