"""`ndfshade db upgrade`: bring the store's schema (PostgreSQL at NDFSHADE_DATABASE_URL, else SQLite
under --data) to this ndfshade's version."""

from __future__ import annotations

import argparse
import os

from ndfshade_core.errors import UnavailableError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `db` subcommand and its `upgrade` action."""
    parser = subparsers.add_parser(
        "db",
        help="manage the store's database",
        description="Manage the store's database: PostgreSQL when "
        "NDFSHADE_DATABASE_URL is set, else store.sqlite3 under --data.",
    )
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    upgrade = actions.add_parser("upgrade", help="run the schema migrations this ndfshade has and the store lacks")
    upgrade.add_argument("--data", default="./data", help="data directory of the SQLite store (default: ./data)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Apply the missing migrations and print ``ndfshade db: schema version A -> B (where)``."""
    from ..store import DATABASE_URL_ENV, StoreUnavailable, open_database

    url = os.environ.get(DATABASE_URL_ENV)
    try:
        database = open_database(args.data, url, migrate=True)
        before, after = database.upgrade()
        database.close()
        if url:  # the job queue lives in the same database (queue.database)
            from ..queue.database import upgrade

            queue_before, queue_after = upgrade(url)
    except StoreUnavailable as exc:
        raise UnavailableError(str(exc)) from None
    where = "PostgreSQL" if url else f"{args.data}/store.sqlite3"
    print(f"ndfshade db: schema version {before} -> {after} ({where})")
    if url:
        print(f"ndfshade db: job queue schema version {queue_before} -> {queue_after} (PostgreSQL)")
    return 0
