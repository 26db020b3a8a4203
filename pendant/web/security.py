"""Closing the gaps of viser 1.1 that matter for a pendant (see ``VISER_NOTES.md``).

viser has no authentication and checks nothing a browser sends. On top of binding to
127.0.0.1 by default (:func:`bind_warning` for anything else), :func:`harden` installs:

* **no share tunnel from a browser**: the server accepts a share-URL request from any client
  even with the share button hidden; the request handlers are replaced by a refusal.
* **same-origin websockets only**: a page from another site open in the operator's browser
  could otherwise connect to ``ws://127.0.0.1:8080`` and jog the robot or rewrite programs.
  Connections whose ``Origin`` is not the pendant's own address are closed, and on a
  loopback bind the ``Host`` must be a loopback name (which also defeats DNS rebinding).
* **values only**: a GUI update may carry any handle attribute (``update_cb``, ``removed``...);
  only ``value`` updates are passed on.
* **bounded uploads**: an upload announcing more than :data:`MAX_UPLOAD_BYTES` is dropped
  before it is buffered.

These reach into viser's message handlers (private attributes), so each is checked at
install time; :func:`harden` returns what it installed and warns about what it could not.
"""

from __future__ import annotations

import ipaddress
import warnings
from urllib.parse import urlsplit

import viser
from viser import _messages

__all__ = ["harden", "is_loopback", "origin_allowed", "bind_warning", "MAX_UPLOAD_BYTES"]

MAX_UPLOAD_BYTES = 1024 * 1024
"""Uploads announcing more bytes than this are dropped [bytes]."""
_LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1", "[::1]")


def is_loopback(host: str) -> bool:
    """True for 'localhost' and loopback addresses (127.0.0.0/8, ::1)."""
    h = host.strip().strip("[]").lower()
    if h == "localhost":
        return True
    try:
        return ipaddress.ip_address(h).is_loopback
    except ValueError:
        return False


def bind_warning(host: str) -> str | None:
    """The warning to print when binding to `host`, or None for a loopback address."""
    if is_loopback(host):
        return None
    return (f"WARNING: the pendant is listening on {host}, not only on this computer: anyone who "
            "can reach this address can jog the simulated robot and change programs (there is "
            "no authentication). Use --host 127.0.0.1 unless you need this.")


def origin_allowed(origin: str | None, host_header: str | None, *, loopback_only: bool) -> bool:
    """Whether a websocket handshake may proceed.

    Args:
        origin: The ``Origin`` header (None for non-browser clients, which are allowed: they
            could send any header anyway).
        host_header: The ``Host`` header.
        loopback_only: The server is bound to a loopback address: the Host must be a
            loopback name.
    """
    host = (host_header or "").strip().lower()
    if loopback_only:
        name = host.rsplit(":", 1)[0] if not host.endswith("]") else host
        if name not in _LOOPBACK_NAMES:
            return False
    if origin is None:
        return True
    parts = urlsplit(origin.strip())
    if parts.scheme not in ("http", "https") or not parts.netloc:
        return False  # "null" (sandboxed frames, file://) and other schemes
    return parts.netloc.lower() == host


def harden(server: viser.ViserServer, *, host: str) -> list[str]:
    """Install the protections above on `server`. Returns the names of those installed."""
    installed = []
    ws = server._websock_server
    for name, install in (("share-url", _no_share_url), ("origin", _same_origin),
                          ("values-only", _values_only), ("upload-size", _bounded_uploads)):
        try:
            install(server, ws, host)
            installed.append(name)
        except Exception as exc:  # a viser whose internals changed
            warnings.warn(f"pendant: could not install the {name} protection: {exc}",
                          stacklevel=2)
    return installed


def _no_share_url(server, ws, host) -> None:
    for cls in (_messages.ShareUrlRequest, _messages.ShareUrlDisconnect):
        if cls in ws._incoming_handlers:
            ws.unregister_handler(cls)

    def refuse(client_id, message) -> None:
        print(f"pendant: refused a share-URL request from browser {client_id}", flush=True)

    ws.register_handler(_messages.ShareUrlRequest, refuse)


def _same_origin(server, ws, host) -> None:
    loopback_only = is_loopback(host)
    live = ws._live_connections  # checked now: fail at install, not at the first connection

    async def check(conn) -> None:
        connection = live.get(conn.client_id)
        if connection is None:
            return
        try:
            headers = connection.request.headers
            origins, hosts = headers.get_all("Origin"), headers.get_all("Host")
            ok = len(origins) <= 1 and len(hosts) == 1 and origin_allowed(
                origins[0] if origins else None, hosts[0], loopback_only=loopback_only)
        except Exception:
            ok, origins, hosts = False, [], []
        if not ok:
            print(f"pendant: refused a websocket from origin {origins} (host {hosts})",
                  flush=True)
            await connection.close(1008, "origin not allowed")

    ws.on_client_connect(check)


def _values_only(server, ws, host) -> None:
    original = server.gui._handle_gui_updates
    ws.unregister_handler(_messages.GuiUpdateMessage, original)

    async def values_only(client_id, message) -> None:
        updates = message.updates
        if not isinstance(updates, dict) or "value" not in updates:
            return
        if len(updates) != 1:
            message.updates = {"value": updates["value"]}
        await original(client_id, message)

    ws.register_handler(_messages.GuiUpdateMessage, values_only)


def _bounded_uploads(server, ws, host) -> None:
    original = server.gui._handle_file_transfer_start
    ws.unregister_handler(_messages.FileTransferStartUpload, original)

    def bounded(client_id, message) -> None:
        size = message.size_bytes
        if not isinstance(size, int) or size < 0 or size > MAX_UPLOAD_BYTES:
            print(f"pendant: refused an upload of {size!r} bytes from browser {client_id}",
                  flush=True)
            return
        original(client_id, message)

    ws.register_handler(_messages.FileTransferStartUpload, bounded)
