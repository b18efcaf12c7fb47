"""The `ndfshade` command line: one module per subcommand under `ndfshade_core.commands`.

Each command module exposes `register(subparsers)` and a `run(args) -> int`. Bad input
(an `InputError`) becomes one line on stderr and exit status 2; a missing capability of
the machine (`UnavailableError`, e.g. no EGL) one line and status 3.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .errors import InputError, UnavailableError

COMMANDS = ("render", "normalize", "thumbnails", "bench", "serve", "fit", "albedo", "export", "db", "worker")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available subcommand registered."""
    parser = argparse.ArgumentParser(prog="ndfshade", description="Paint NDFs, shade meshes, share materials.")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"ndfshade_core.commands.{name}").register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except InputError as exc:
        print(f"ndfshade {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except UnavailableError as exc:
        print(f"ndfshade {args.command}: error: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("ndfshade: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
