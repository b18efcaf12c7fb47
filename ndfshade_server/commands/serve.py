"""`ndfshade serve`: the web app (editor, API, share links) with its store under --data."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `serve` subcommand."""
    parser = subparsers.add_parser(
        "serve",
        help="run the web app and API",
        description="Serve the editor, the JSON API and share links. All state "
        "(SQLite store, thumbnail cache) lives under --data.",
    )
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default: 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8000, help="port (default: 8000; 0 picks a free one)")
    parser.add_argument("--data", default="./data", help="data directory (default: ./data)")
    parser.add_argument(
        "--workers", type=int, default=None, help="render worker processes (default: NDFSHADE_WORKERS or 2)"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Start the server; returns when it is stopped (Ctrl-C or SIGTERM)."""
    from ..serve import serve

    return serve(host=args.host, port=args.port, data_dir=args.data, workers=args.workers)
