"""``chute serve``: the local web explorer (opening explorer, design map, jump analysis)."""

from __future__ import annotations

import argparse
import socket

from chute.errors import InputError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``serve`` subcommand."""
    p = sub.add_parser(
        "serve",
        help="start the local web explorer (http://127.0.0.1:8765/)",
        description="Serve chute's web page, five tabs over the same library and JSON as the "
        "CLI: Opening explorer (chute simulate), Design map & scaling law (the universal map, "
        "chute scaling), Classical methods (chute compare), Dispersion (chute dispersion) and "
        "Jump analysis (FlySight, riser loads: chute flysight, chute fit). Binds to 127.0.0.1 "
        "(this machine only) unless --host says otherwise.",
    )
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8765, help="TCP port (default 8765; 0: any free)")
    p.add_argument("--open", action="store_true", help="open the page in the web browser")
    p.set_defaults(func=run_serve)


def bind(host: str, port: int) -> socket.socket:
    """A listening socket on ``host:port``; InputError naming the option when that fails."""
    if not 0 <= port <= 65535:
        raise InputError("--port", f"must be 0-65535, got {port}")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise InputError("--host", f"cannot resolve {host!r}: {exc.strerror}") from None
    family, _, _, _, addr = infos[0]
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(addr)
    except OSError as exc:
        sock.close()
        raise InputError("--port", f"cannot listen on {host}:{port}: {exc.strerror}") from None
    sock.listen(128)
    return sock


def run_serve(args: argparse.Namespace) -> int:
    """Run ``chute serve`` until interrupted."""
    import threading
    import webbrowser

    import uvicorn

    from chute.web.app import create_app

    sock = bind(args.host, args.port)
    host, port = sock.getsockname()[:2]
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{port}/"
    print(f"chute serve: {url} (Ctrl-C stops)", flush=True)
    if args.open:
        threading.Timer(0.5, webbrowser.open, (url,)).start()
    server = uvicorn.Server(uvicorn.Config(create_app(), log_level="warning"))
    server.run(sockets=[sock])
    return 0
