"""The `ndfshade` command line: one module per subcommand under `ndfshade_core.commands`, and those other
installed packages add through the ``ndfshade.commands`` entry-point group (the server's `serve`,
`worker` and `db`), so the core never imports them.

Each command module exposes `register(subparsers)` and a `run(args) -> int`. Bad input
(an `InputError`) becomes one line on stderr and exit status 2; a missing capability of
the machine (`UnavailableError`, e.g. no EGL) one line and status 3.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from importlib.metadata import EntryPoint, entry_points

from .errors import InputError, UnavailableError

COMMANDS = ("render", "normalize", "thumbnails", "bench", "fit", "albedo", "export", "infer")
COMMAND_GROUP = "ndfshade.commands"


def added_commands() -> list[EntryPoint]:
    """The subcommands installed packages add, each name once (an editable and a built install may both list it)."""
    found = {entry.name: entry for entry in entry_points(group=COMMAND_GROUP) if entry.name not in COMMANDS}
    return [found[name] for name in sorted(found)]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available subcommand registered."""
    parser = argparse.ArgumentParser(prog="ndfshade", description="Paint NDFs, shade meshes, share materials.")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"ndfshade_core.commands.{name}").register(subparsers)
    for entry in added_commands():
        entry.load().register(subparsers)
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
