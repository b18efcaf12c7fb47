"""`ndfshade bench`: the speed/accuracy table of the tiers and their baselines (docs/measurements.md, "Measured:
speed against accuracy")."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ..errors import InputError

BENCH_STEPS = 6  # five scenes, then the CPU rows


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `bench` subcommand."""
    parser = subparsers.add_parser(
        "bench",
        help="measure the tiers' speed and accuracy",
        description="Time every GL tier and its baselines on fixed scenes and measure "
        "their error against the float64 reference; print a Markdown table.",
    )
    parser.add_argument("--quick", action="store_true", help="small images and few repeats (a smoke run, < 1 min)")
    parser.add_argument(
        "--auto",
        action="store_true",
        help="instead: the auto tier against the exhaustive optimum over a scene set and budgets 30/40/50 dB",
    )
    parser.add_argument(
        "--env",
        action="store_true",
        help="instead: environment lighting's error and time against its sample count N (pixel tier)",
    )
    parser.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    parser.add_argument("--markdown", metavar="FILE", help="also write the table as Markdown")
    parser.add_argument("--plot", metavar="FILE", help="also write a PNG plot of error against time")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the bench, print the table, write the files asked for."""
    from tqdm import tqdm

    from ..bench.run import run_bench, to_markdown, write_plot

    for name in ("json", "markdown", "plot"):
        target = getattr(args, name)
        if target and not Path(target).resolve().parent.is_dir():
            raise InputError(f"folder of {target!r} does not exist", name)
    if args.auto:
        return _run_auto(args)
    if args.env:
        return _run_env(args)
    with tqdm(total=BENCH_STEPS, unit="step", file=sys.stderr, leave=False) as bar:
        started: list[str] = []

        def progress(step: str) -> None:
            if started:
                bar.update(1)
            started.append(step)
            bar.set_description(step)

        result = run_bench(quick=args.quick, progress=progress)
        bar.update(bar.total - bar.n)
    _report(args, result.to_json(), to_markdown(result))
    if args.plot:
        write_plot(result, args.plot)
    return 0


def _run_auto(args: argparse.Namespace) -> int:
    """`--auto`: print auto's choices beside the exhaustive optimum, and the shares."""
    from ..bench.auto import auto_cases, auto_markdown, run_auto_bench

    cases = auto_cases()
    if args.quick:
        cases = cases[::6]
    result = run_auto_bench(cases)
    _report(args, result, auto_markdown(result))
    return 0


def _run_env(args: argparse.Namespace) -> int:
    """`--env`: PSNR and time per sample count, per case; the targets."""
    from ..bench.environment import env_markdown, run_env_bench, write_env_plot

    result = run_env_bench(quick=args.quick, progress=lambda step: print(step, file=sys.stderr, flush=True))
    _report(args, result, env_markdown(result))
    if args.plot:
        write_env_plot(result, args.plot)
    return 0


def _report(args: argparse.Namespace, result: dict, table: str) -> None:
    """Print the Markdown table; write it and the JSON results where `--markdown` / `--json` ask."""
    from ..imageio import write_bytes_atomic

    print(table, end="")
    if args.json:
        write_bytes_atomic(args.json, (json.dumps(_finite(result), indent=1) + "\n").encode())
    if args.markdown:
        write_bytes_atomic(args.markdown, table.encode())


def _finite(value: object) -> object:
    """JSON has no Infinity: an identical image's PSNR (inf) is written as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {key: _finite(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_finite(item) for item in value]
    return value
