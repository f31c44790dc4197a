"""Serving the studio: a threaded WSGI server on loopback unless asked otherwise,
the URL printed once it listens, a clean stop on Ctrl-C."""

from __future__ import annotations

import ipaddress
import logging
import threading
import webbrowser
from collections.abc import Callable
from typing import Any

__all__ = ["check_host", "serve"]


def check_host(host: str, allow_remote: bool) -> str:
    """``host`` if it is a loopback address (``localhost`` reads as 127.0.0.1), or any
    address with ``allow_remote``; else a ValueError naming it."""
    if host == "localhost":
        return "127.0.0.1"
    try:
        ip = ipaddress.ip_address(host)
    except ValueError:
        raise ValueError(f"--host {host!r}: must be an IP address such as 127.0.0.1"
                         ) from None
    if not ip.is_loopback and not allow_remote:
        raise ValueError(f"--host {host!r} is not a loopback address; the studio only "
                         "listens on loopback unless --allow-remote is given")
    return host


def serve(wsgi_app: Any, host: str, port: int, *, open_browser: bool = False,
          on_ready: Callable[[str], None] = print) -> None:
    """Serve ``wsgi_app`` on ``host:port`` (0: any free port) until Ctrl-C.

    ``on_ready`` gets the URL once the socket listens (then the browser opens, if
    asked); the server stops and closes its socket on KeyboardInterrupt.
    """
    from werkzeug.serving import make_server

    # one line per request would drown the URL; errors still reach the log
    logging.getLogger("werkzeug").setLevel(logging.WARNING)
    server = make_server(host, port, wsgi_app, threaded=True)
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{server.server_port}/"
    on_ready(url)
    if open_browser:
        threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
