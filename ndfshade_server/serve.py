"""Run the app under uvicorn on a socket bound first, so the printed URL is the real one (port 0 too).

Connections are served by `http.protocol.guarded_protocol` (request-head deadline, connection cap);
the soft file-descriptor limit is raised to the hard one and the connection cap kept below it,
so idle sockets cannot make accept() fail. Repeated refusals and asyncio/uvicorn errors are
logged once per interval.
"""

from __future__ import annotations

import os
import resource
import socket
from pathlib import Path
from urllib.parse import urlsplit

from ndfshade_core.errors import InputError, UnavailableError

from .app import create_app
from .config import ServerConfig
from .http.protocol import guarded_protocol, rate_limit_logs
from .limits import Limits
from .store import StoreUnavailable, store_url

FD_RESERVE = 256  # descriptors kept for the store, worker pipes, spooled bodies and cache files
PUBLIC_URL_ENV = "NDFSHADE_PUBLIC_URL"


def serve(
    host: str = "127.0.0.1", port: int = 8000, data_dir: str | Path = "./data", workers: int | None = None
) -> int:
    """Bind, print ``ndfshade: serving http://HOST:PORT/ (data: DIR)``, and serve until stopped."""
    import uvicorn

    if workers is not None and workers < 1:
        raise InputError("must be at least 1", "--workers")
    try:
        limits = Limits.from_env(workers=workers)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    public_url = parse_public_url(os.environ.get(PUBLIC_URL_ENV))
    data = Path(data_dir).resolve()
    try:
        data.mkdir(parents=True, exist_ok=True)
        app = create_app(ServerConfig(data_dir=data, limits=limits, public_url=public_url))
    except OSError as exc:
        raise InputError(f"cannot use data directory {str(data)!r}: {exc.strerror or exc}", "--data") from None
    except StoreUnavailable as exc:
        raise UnavailableError(str(exc)) from None
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    # proto=IPPROTO_TCP matters: asyncio only sets TCP_NODELAY on accepted TCP sockets whose proto
    # says so, and without it every keep-alive answer waits ~40 ms (Nagle × delayed ACK).
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise InputError(f"cannot listen on {host}:{port}: {exc.strerror or exc}", "--port") from None
    bound_port = sock.getsockname()[1]
    shown_host = f"[{host}]" if family == socket.AF_INET6 else host
    jobs = "jobs on the PostgreSQL queue" if store_url() else f"{limits.workers} render workers"
    print(f"ndfshade: serving http://{shown_host}:{bound_port}/ (data: {data}, {jobs})", flush=True)
    open_files = raise_fd_limit()
    # asyncio accepts up to `backlog` connections in one go before any is seen by the protocol, so
    # the cap leaves room for one such burst as well as the reserve
    backlog = min(2048, max(64, open_files // 8))
    max_connections = min(limits.connections, max(16, open_files - FD_RESERVE - backlog))
    protocol = guarded_protocol(limits.header_timeout_s, max_connections)
    config = uvicorn.Config(
        app, http=protocol, log_level="info", timeout_graceful_shutdown=10, timeout_keep_alive=5, backlog=backlog
    )
    rate_limit_logs("ndfshade.connections", "ndfshade.cache", "asyncio", "uvicorn.error")
    uvicorn.Server(config).run(sockets=[sock])
    return 0


def raise_fd_limit() -> int:
    """Raise the soft open-file limit to the hard one (where allowed); the soft limit now in force."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    wanted = hard if hard != resource.RLIM_INFINITY else max(soft, 65536)
    if wanted > soft:
        try:
            resource.setrlimit(resource.RLIMIT_NOFILE, (wanted, hard))
            soft = wanted
        except (ValueError, OSError):
            pass
    return soft


def parse_public_url(text: str | None) -> str | None:
    """``NDFSHADE_PUBLIC_URL`` checked: an http(s) origin with an optional path, no query or credentials."""
    if not text:
        return None
    parts = urlsplit(text)
    if (
        parts.scheme not in ("http", "https")
        or not parts.hostname
        or parts.query
        or parts.fragment
        or parts.username
        or parts.password
    ):
        raise InputError(f"must be an http(s) URL such as https://shade.example.org, got {text!r}", PUBLIC_URL_ENV)
    return text.rstrip("/")
