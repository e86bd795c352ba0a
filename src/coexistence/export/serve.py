"""Serve a folder on localhost (the replay pages), until Ctrl-C or a time limit."""

from __future__ import annotations

import functools
import threading
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from coexistence.errors import ParameterError

HOST = "127.0.0.1"


class _QuietHandler(SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:
        pass


def make_server(folder: str | Path, port: int = 8000) -> ThreadingHTTPServer:
    """A server of ``folder`` bound to 127.0.0.1:``port`` only (0: any free port).

    Raises:
        ParameterError: the folder does not exist, the port is out of range or taken.
    """
    root = Path(folder)
    if not root.is_dir():
        raise ParameterError(f"cannot serve {root}: not a directory")
    if not 0 <= port <= 65535:
        raise ParameterError(f"port must be in 0..65535, got {port}")
    handler = functools.partial(_QuietHandler, directory=str(root))
    try:
        return ThreadingHTTPServer((HOST, port), handler)
    except OSError as error:
        raise ParameterError(f"cannot listen on {HOST}:{port}: {error}") from error


def serve(server: ThreadingHTTPServer, timeout: float | None = None) -> None:
    """Serve until Ctrl-C, or for ``timeout`` seconds (None: no limit); closes the server."""
    if timeout is not None and not timeout > 0:
        raise ParameterError(f"timeout must be > 0 s, got {timeout}")
    timer = None
    if timeout is not None:
        timer = threading.Timer(timeout, server.shutdown)
        timer.daemon = True
        timer.start()
    try:
        server.serve_forever(poll_interval=0.2)
    except KeyboardInterrupt:
        pass
    finally:
        if timer is not None:
            timer.cancel()
        server.server_close()
