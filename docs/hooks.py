"""mkdocs hook: the reference tables that code already holds are written into the pages at build
time (`<!-- generated: NAME -->`), so nothing is kept twice: the CLI from its argparse parser,
the limits from `ndfshade_server.limits`' own table."""

from __future__ import annotations

import argparse
import re

MARKER = re.compile(r"<!-- generated: (\w+) -->")


def cli_reference() -> str:
    """Every subcommand's `--help`, as argparse prints it."""
    from ndfshade_core.cli import build_parser

    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))  # noqa: SLF001
    parts = []
    for name, subparser in commands.choices.items():
        parts.append(f"### `ndfshade {name}`\n\n```text\n{subparser.format_help().rstrip()}\n```\n")
    return "\n".join(parts)


def limits_table() -> str:
    """The table of `ndfshade_server.limits`' docstring (names, defaults, what each bounds)."""
    from ndfshade_server import limits

    rows = [line for line in limits.__doc__.splitlines() if line.startswith("|")]
    return "\n".join(rows).replace("``", "`") + "\n"


GENERATORS = {"cli": cli_reference, "limits": limits_table}


def on_page_markdown(markdown: str, **_kwargs) -> str:
    return MARKER.sub(lambda match: GENERATORS[match.group(1)](), markdown)
