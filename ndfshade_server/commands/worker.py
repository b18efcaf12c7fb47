"""`ndfshade worker --role render|ingest`: take jobs off the PostgreSQL queue (NDFSHADE_DATABASE_URL)."""

from __future__ import annotations

import argparse
import os

from ndfshade_core.errors import InputError, UnavailableError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `worker` subcommand."""
    parser = subparsers.add_parser(
        "worker",
        help="take render or ingest jobs off the shared job queue",
        description="Run one worker process of a role against the PostgreSQL "
        "database at NDFSHADE_DATABASE_URL (the app servers' job queue). "
        "A render worker keeps one warm GL context; run one per core.",
    )
    parser.add_argument("--role", required=True, choices=("render", "ingest"), help="which jobs to take")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Take jobs until stopped (Ctrl-C or SIGTERM)."""
    from ..limits import Limits
    from ..queue.worker import run_worker
    from ..store import StoreUnavailable, store_url

    url = store_url()
    if not url or not url.startswith(("postgresql://", "postgres://")):
        raise InputError(
            "needs NDFSHADE_DATABASE_URL=postgresql://...: the job queue lives in PostgreSQL", "NDFSHADE_DATABASE_URL"
        )
    try:
        limits = Limits.from_env()
    except ValueError as exc:
        raise InputError(str(exc)) from None
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    try:
        return run_worker(args.role, url, limits)
    except StoreUnavailable as exc:
        raise UnavailableError(str(exc)) from None
