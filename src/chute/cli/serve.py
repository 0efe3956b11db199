"""Start the local web explorer (http://127.0.0.1:8765/).

Serve chute's web page, five tabs over the same library and JSON as the CLI: Opening explorer
(chute simulate), Design map & scaling law (the universal map, chute scaling), Classical methods
(chute compare), Dispersion (chute dispersion) and Jump analysis (FlySight, riser loads: chute
flysight, chute fit). Binds to 127.0.0.1 (this machine only) unless --host says otherwise;
answers only requests whose Host header names the bound host or a loopback name (see
docs/serve.md for the threat model).

``chute serve``: the local web explorer (opening explorer, design map, jump analysis).
"""

from __future__ import annotations

import argparse
import socket

from chute.errors import InputError


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``chute serve``."""
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8765, help="TCP port (default 8765; 0: any free)")
    p.add_argument("--open", action="store_true", help="open the page in the web browser")
    p.add_argument(
        "--allow-host",
        action="append",
        default=[],
        metavar="NAME",
        help="also answer requests whose Host header is NAME (repeatable; default: only the "
        "bound host and 127.0.0.1, localhost, [::1])",
    )
    p.add_argument(
        "--request-timeout",
        default="30",
        metavar="SECONDS",
        help="deadline of a request: after it the request answers 504 and its work is "
        "abandoned (default 30)",
    )
    p.add_argument(
        "--queue",
        type=int,
        default=4,
        metavar="N",
        help="requests that may wait for a worker of the heavy lane (studies, maps, uploads; "
        "default 4); more answer 503 (the explorer's light lane has no queue)",
    )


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


def run(args: argparse.Namespace) -> int:
    """Run ``chute serve`` until SIGINT or SIGTERM (which stop it within ~2 s, the requests in
    flight answered 503)."""
    import threading
    import webbrowser

    import uvicorn

    from chute.web.app import create_app
    from chute.web.guard import seconds
    from chute.web.limits import Settings

    timeout = seconds(args.request_timeout, "--request-timeout")
    for name in args.allow_host:
        if not name.strip() or any(c in name for c in "/ \t@"):
            raise InputError("--allow-host", f"expected a host name, got {name!r}")
    sock = bind(args.host, args.port)
    host, port = sock.getsockname()[:2]
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{port}/"
    if not 0 <= args.queue <= 10_000:
        raise InputError("--queue", f"must be 0-10000, got {args.queue}")
    settings = Settings(
        host=args.host,
        allow_hosts=tuple(args.allow_host),
        request_timeout=timeout,
        queue=args.queue,
        processes=True,
    )
    app = create_app(settings, warm_up=True)
    print(f"chute serve: {url} (Ctrl-C stops)", flush=True)
    if args.open:
        threading.Timer(0.5, webbrowser.open, (url,)).start()
    config = uvicorn.Config(app, log_level="warning", timeout_graceful_shutdown=1)
    server = _server(config, app.state.pool)
    server.run(sockets=[sock])
    import sys

    print("chute serve: stopped", file=sys.stderr, flush=True)
    return 0


def _server(config, pool):
    """uvicorn's server whose SIGINT/SIGTERM first cancel the work in flight (each request
    answers 503 at once) and do not re-raise the signal after the shutdown."""
    import uvicorn

    class Server(uvicorn.Server):
        def handle_exit(self, sig, frame) -> None:
            pool.stop()
            if self.should_exit:
                self.force_exit = True
            self.should_exit = True

    return Server(config)
