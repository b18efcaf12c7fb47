"""Run the app under uvicorn on a socket bound first, so the printed URL is the real one (port 0 too)."""

from __future__ import annotations

import socket
from pathlib import Path

from ndfshade_core.errors import InputError

from .app import ServerConfig, create_app
from .limits import Limits


def serve(host: str = "127.0.0.1", port: int = 8000, data_dir: str | Path = "./data",
          workers: int | None = None) -> int:
    """Bind, print ``ndfshade: serving http://HOST:PORT/ (data: DIR)``, and serve until stopped."""
    import uvicorn

    if workers is not None and workers < 1:
        raise InputError("must be at least 1", "--workers")
    try:
        limits = Limits.from_env(workers=workers)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    data = Path(data_dir).resolve()
    try:
        data.mkdir(parents=True, exist_ok=True)
        app = create_app(ServerConfig(data_dir=data, limits=limits))
    except OSError as exc:
        raise InputError(f"cannot use data directory {str(data)!r}: {exc.strerror or exc}", "--data") from None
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
    print(f"ndfshade: serving http://{shown_host}:{bound_port}/ (data: {data}, "
          f"{limits.workers} render workers)", flush=True)
    config = uvicorn.Config(app, log_level="info", timeout_graceful_shutdown=10)
    uvicorn.Server(config).run(sockets=[sock])
    return 0

