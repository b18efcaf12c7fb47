"""`ndfshade albedo`: a material's directional albedo per term and channel, and its energy gain."""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterable

from ..shading import SPECULAR_CONVENTIONS


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `albedo` subcommand."""
    parser = subparsers.add_parser(
        "albedo",
        help="directional albedo and energy of a material",
        description="A(theta_v) = integral of f(l,v)(n.l) dl per RGB channel and term, "
        "and the angle and value where it exceeds 1 (energy gain).",
    )
    parser.add_argument("material", help="material JSON file")
    parser.add_argument(
        "--convention", choices=tuple(SPECULAR_CONVENTIONS), help="override the material's specular_convention"
    )
    parser.add_argument("--angles", default="0,20,40,60,80,89", help="view angles in degrees, comma-separated, 0 to 90")
    parser.add_argument("--phi", type=float, default=0.0, help="view azimuth from the tangent, degrees")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.set_defaults(run=run)


def _angles(text: str) -> list[float]:
    from ..errors import InputError

    try:
        angles = [float(a) for a in text.split(",") if a.strip()]
    except ValueError:
        raise InputError("must be numbers separated by commas", "--angles") from None
    if not angles or any(not 0.0 <= a <= 90.0 for a in angles):
        raise InputError("must be one or more angles from 0 to 90", "--angles")
    return angles


def _rgb(values: Iterable[float]) -> str:
    return " ".join(f"{x:.4f}" for x in values)


def run(args: argparse.Namespace) -> int:
    """Integrate and print."""
    from dataclasses import replace

    from ..analysis.albedo import directional_albedo
    from ..material import load_material

    angles = _angles(args.angles)
    material = load_material(args.material)
    if args.convention:
        material = replace(material, specular_convention=args.convention)
    albedo = directional_albedo(material, angles_deg=angles, phi_deg=args.phi)
    if args.json:
        print(json.dumps(albedo.to_json(), indent=1))
        return 0
    print(f"specular_convention: {material.specular_convention}")
    for angle, d, s, t in zip(angles, albedo.diffuse, albedo.specular, albedo.total):
        print(f"{angle:5.1f} deg  total {_rgb(t)}  diffuse {_rgb(d)}  specular {_rgb(s)}")
    gain = albedo.energy_gain()
    if gain is not None:
        print(f"warning: energy gain: A = {gain[1]:.4f} at {gain[0]:g} deg (more light leaves than arrives)")
    return 0
