"""Where ``pendant serve`` listens: a port that can be bound on the host, found before the
viser server is started.

viser binds in its own thread and, when binding fails for a reason other than a busy port
(a port out of range, an address this machine does not have, a host name that does not
resolve), it either dies in that thread or retries forever while the main thread waits: the
command hangs. So the address is tried here first, the way viser will bind it, and anything
but a busy port is a clear error. Nothing here imports viser.
"""

from __future__ import annotations

import errno
import socket

from ..errors import InvalidInputError

__all__ = ["free_port"]

_LAST_PORT = 65535


def free_port(host: str, port: int) -> int:
    """The port the server is to bind on `host`: `port` if it is free, else the next free
    one above it (as viser does); 0 stays 0 (the system picks one) once `host` is known to
    be bindable.

    Raises:
        InvalidInputError: `port` is not in 0..65535 (argument '--port'); `host` does not
            resolve or is not an address of this machine, or binding is not permitted
            (argument '--host' or '--port', with the system's reason); every port from
            `port` to 65535 is busy.
    """
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= _LAST_PORT:
        raise InvalidInputError(f"{port!r} is not a port number (0 to 65535)", argument="--port")
    for candidate in range(port, _LAST_PORT + 1):
        try:
            _try_bind(host, candidate)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE and candidate != 0:
                continue
            raise _refusal(host, candidate, exc) from None
        return candidate
    raise InvalidInputError(
        f"every port from {port} to {_LAST_PORT} on {host} is in use", argument="--port"
    )


def _try_bind(host: str, port: int) -> None:
    """Bind (and release) every address `host` resolves to, with the options the server's
    listening sockets get (SO_REUSEADDR, as asyncio sets it on POSIX)."""
    infos = socket.getaddrinfo(host or None, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    for family, kind, proto, _, address in dict.fromkeys(infos):
        with socket.socket(family, kind, proto) as s:
            if hasattr(socket, "SO_REUSEADDR"):
                s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            if family == socket.AF_INET6 and hasattr(socket, "IPV6_V6ONLY"):
                s.setsockopt(socket.IPPROTO_IPV6, socket.IPV6_V6ONLY, 1)
            s.bind(address)


def _refusal(host: str, port: int, exc: OSError) -> InvalidInputError:
    reason = exc.strerror or str(exc)
    if isinstance(exc, socket.gaierror):
        return InvalidInputError(f"cannot resolve {host!r}: {reason}", argument="--host")
    if exc.errno == errno.EADDRNOTAVAIL:
        return InvalidInputError(
            f"{host} is not an address of this machine: {reason}", argument="--host"
        )
    return InvalidInputError(f"cannot listen on {host} port {port}: {reason}", argument="--port")
