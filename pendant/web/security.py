"""Closing the gaps of viser 1.1 that matter for a pendant (see ``VISER_NOTES.md``).

viser has no authentication and checks nothing a browser sends. On top of binding to
127.0.0.1 by default (:func:`bind_warning` for anything else), :func:`harden` installs:

* **no share tunnel from a browser**: the server accepts a share-URL request from any client
  even with the share button hidden; the request handlers are replaced by a refusal.
* **websockets checked before they are accepted** (:func:`handshake_problem`): a page from
  another site open in the operator's browser could otherwise connect to
  ``ws://127.0.0.1:8080`` and jog the robot or rewrite programs. The opening handshake of a
  websocket whose ``Origin`` is not the pendant's own address is answered ``403 Forbidden``;
  on a loopback bind the ``Host`` must also be a loopback name (which defeats DNS
  rebinding). The answer is given before the connection exists for viser, so nothing a
  refused client sends, even in the same TCP segment as its handshake, is ever read.
  Closing a connection after it was accepted would not do: viser still dispatches the
  messages that arrived before the close. As a second line, viser dispatches messages only
  from connections this check let through (one accepted before :func:`harden` ran is
  closed, and nothing it sent is dispatched).
* **an access token beyond loopback**: with a `token` (required when the bind is not a
  loopback address), every websocket handshake and every file of the page must carry it:
  ``?token=...`` in the address, or the cookie :func:`token_cookie_name` that the page's
  first answer sets (``HttpOnly; SameSite=Strict``; the answer redirects to the address
  without the token, so that it does not stay in the address bar). Tokens are compared in
  constant time and never printed (``pendant serve`` prints its URL once, at start).
* **values only, of the input's type, within its limits**: a GUI update may carry any handle
  attribute (``update_cb``, ``removed``...); only ``value`` updates are passed on, and only
  values of the input's own type (a finite number for a slider, text for a text field...), one
  of its options (dropdowns, button groups), no larger than :data:`MAX_VALUE_BYTES`
  (:data:`MAX_TEXT_BYTES` for the program editor); numbers are clamped into the input's
  ``min``/``max``. viser stores a value and sends it to every other browser *before* any
  callback can check it: a NaN, a string cast to a number, a forged option or a 10 MB "point
  name" would otherwise reach every browser (and every late joiner), and a callback could
  read another browser's bad value. The callbacks check again (a value set from Python does
  not come through here). Every browser ends with the value the server stores (a value set
  from Python at the moment a browser's arrives could otherwise leave them apart:
  :class:`_Settle`).
* **bounded uploads, each to its own browser**: an upload announcing more than
  :data:`MAX_UPLOAD_BYTES`, no bytes, more than :data:`MAX_UPLOAD_PARTS` parts, or while the
  browser has :data:`MAX_UPLOADS_IN_FLIGHT` others unfinished, is dropped before it is
  buffered; so is one whose parts exceed what it announced, or a part sent by another browser.
  viser sends its upload acknowledgements to every browser and keeps them for late joiners
  (one message per part, forever); they go to the uploading browser only. Each completed file
  is kept for the upload's own callback (:func:`take_upload`): the button's value is shared,
  and a second upload completing before the first callback ran would replace it.

These reach into viser's message handlers (private attributes), so each is checked at
install time; :func:`harden` returns what it installed and warns about what it could not,
except for the handshake check: without it :func:`harden` raises (a pendant that cannot
refuse other sites' pages must not serve).
"""

from __future__ import annotations

import asyncio
import gc
import hmac
import http
import ipaddress
import math
import os
import secrets
import string
import threading
import warnings
import weakref
from collections import deque
from collections.abc import Callable
from urllib.parse import parse_qs, urlencode, urlsplit

import msgspec
import viser
import websockets.asyncio.server
from viser import _messages
from websockets.datastructures import Headers
from websockets.http11 import Response

from ..errors import PendantError

__all__ = [
    "harden",
    "is_loopback",
    "origin_allowed",
    "handshake_problem",
    "new_token",
    "token_cookie_name",
    "TOKEN_PARAMETER",
    "TOKEN_VARIABLE",
    "access_token",
    "bind_warning",
    "value_problem",
    "take_upload",
    "MAX_UPLOAD_BYTES",
    "MAX_UPLOAD_PARTS",
    "MAX_UPLOADS_IN_FLIGHT",
    "MAX_VALUE_BYTES",
    "MAX_TEXT_BYTES",
]

MAX_UPLOAD_BYTES = 1024 * 1024
"""Uploads announcing more bytes than this are dropped [bytes]."""
MAX_UPLOAD_PARTS = 64
"""Uploads announcing more parts than this are dropped (the browser sends 512 KiB parts)."""
MAX_UPLOADS_IN_FLIGHT = 2
"""Unfinished uploads a browser may have at once; more are dropped."""
MAX_VALUE_BYTES = 4 * 1024
"""GUI values larger than this (msgpack-encoded) are dropped [bytes] ..."""
MAX_TEXT_BYTES = 512 * 1024
"""... except for multi-line text fields (the program editor: programs are at most 256 KiB)."""
Refuse = Callable[[int, str, str], None]
"""``refuse(client_id, field, reason)``: tell a browser that its input was dropped."""
_LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1", "[::1]")
TOKEN_PARAMETER = "token"
"""The query parameter of the pendant's address that carries the access token."""
TOKEN_VARIABLE = "PENDANT_TOKEN"
"""The environment variable that sets the access token (not a command-line option: every
user of the computer can read another's command lines)."""
_TOKEN_CHARACTERS = frozenset(string.ascii_letters + string.digits + "-_.~")
_MIN_TOKEN_LENGTH = 16


def new_token() -> str:
    """A fresh access token: 32 random bytes, URL-safe (43 characters)."""
    return secrets.token_urlsafe(32)


def access_token(host: str, environ=None) -> str | None:
    """The access token of a pendant bound to `host`: :data:`TOKEN_VARIABLE` when set (on
    any bind, loopback too), else a fresh one (:func:`new_token`) beyond loopback, else None.

    Raises:
        PendantError: The variable is set to something unfit for a URL and a cookie, or
            shorter than 16 characters.
    """
    environ = os.environ if environ is None else environ
    given = environ.get(TOKEN_VARIABLE)
    if given is not None:
        if len(given) < _MIN_TOKEN_LENGTH or not set(given) <= _TOKEN_CHARACTERS:
            raise PendantError(
                f"{TOKEN_VARIABLE} must be at least {_MIN_TOKEN_LENGTH} characters among "
                "letters, digits and - _ . ~ (or unset: a fresh token is made)"
            )
        return given
    return None if is_loopback(host) else new_token()


def token_cookie_name(port: int) -> str:
    """The cookie that carries the access token of the pendant on `port` (cookies are
    shared by every port of a host: one name per port keeps two pendants apart)."""
    return f"pendant-token-{port}"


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
    return (
        f"WARNING: the pendant is listening on {host}, not only on this computer: anyone "
        "with the address printed below (it holds a secret access token) can jog the "
        "simulated robot and change programs, and the connection is not encrypted (http): "
        "use this only on a network you trust, or --host 127.0.0.1."
    )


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


def handshake_problem(
    path: str, headers, *, loopback_only: bool, token: str | None, cookie_name: str
) -> str | None:
    """Why a websocket handshake (or, with a `token`, a request for the page) must be
    refused, or None when it may proceed. The reason never contains a token.

    Args:
        path: The request's path with its query (``/?token=...``).
        headers: Its headers (``get_all(name)`` gives every value of a header).
        loopback_only: The server is bound to a loopback address (see
            :func:`origin_allowed`).
        token: The access token every request must carry, or None for none.
        cookie_name: The cookie that may carry it (:func:`token_cookie_name`).
    """
    origins, hosts = headers.get_all("Origin"), headers.get_all("Host")
    if len(origins) > 1 or len(hosts) != 1:
        return f"{len(origins)} Origin and {len(hosts)} Host headers"
    origin = origins[0] if origins else None
    if not origin_allowed(origin, hosts[0], loopback_only=loopback_only):
        return f"origin {_brief(origin)} is not this pendant's (host {_brief(hosts[0])})"
    if token is None:
        return None
    presented = _presented_tokens(path, headers, cookie_name)
    if not presented:
        return "no access token"
    expected = token.encode("utf-8")
    # every candidate is compared, in constant time: the time taken says nothing of the token
    matches = [hmac.compare_digest(t.encode("utf-8", "replace"), expected) for t in presented]
    return None if any(matches) else "wrong access token"


def _presented_tokens(path: str, headers, cookie_name: str) -> list[str]:
    query = urlsplit(path).query
    found = parse_qs(query, keep_blank_values=True).get(TOKEN_PARAMETER, [])
    for header in headers.get_all("Cookie"):
        for item in header.split(";"):
            name, _, value = item.strip().partition("=")
            if name == cookie_name:
                found.append(value.strip('"'))
    return found[:8]  # a flood of candidates buys nothing


def harden(
    server: viser.ViserServer,
    *,
    host: str,
    token: str | None = None,
    refuse: Refuse | None = None,
) -> list[str]:
    """Install the protections above on `server`. Returns the names of those installed.

    Args:
        server: The viser server.
        host: The interface it is bound to.
        token: The access token every websocket (and every file of the page) must carry
            (see :func:`new_token`); required when `host` is not a loopback address.
        refuse: Called (on the event loop) when a browser's GUI value or upload is dropped,
            to tell that browser why (refused uploads are also printed).

    Raises:
        PendantError: No token for a bind beyond loopback, or the handshake check cannot be
            installed on this viser.
    """
    if not token and not is_loopback(host):
        raise PendantError(
            f"the pendant is bound to {host}, beyond this computer: it needs an access token"
        )
    installed = []
    ws = server._websock_server
    if refuse is None:

        def refuse(client_id, field, reason):
            pass

    try:
        _checked_handshakes(server, ws, host, token or None)
    except Exception as exc:  # a viser or websockets whose internals changed
        raise PendantError(
            f"cannot check websocket handshakes on this viser ({exc}); refusing to serve"
        ) from exc
    installed.append("origin")
    if token:
        installed.append("token")
    for name, install in (
        ("share-url", _no_share_url),
        ("values-only", _values_only),
        ("upload-size", _bounded_uploads),
    ):
        try:
            install(server, ws, host, refuse)
            installed.append(name)
        except Exception as exc:  # a viser whose internals changed
            warnings.warn(f"pendant: could not install the {name} protection: {exc}", stacklevel=2)
    return installed


def _no_share_url(server, ws, host, refuse) -> None:
    for cls in (_messages.ShareUrlRequest, _messages.ShareUrlDisconnect):
        if cls in ws._incoming_handlers:
            ws.unregister_handler(cls)

    def refuse_share(client_id, message) -> None:
        print(f"pendant: refused a share-URL request from browser {client_id}", flush=True)

    ws.register_handler(_messages.ShareUrlRequest, refuse_share)


def _websockets_server(ws) -> websockets.asyncio.server.Server:
    """The websockets server viser runs (viser keeps no reference to it): the one serving
    on viser's own event loop."""
    loop = ws._background_event_loop
    found = []
    for obj in gc.get_objects():
        if isinstance(obj, websockets.asyncio.server.Server) and obj.loop is loop:
            try:
                if obj.is_serving():
                    found.append(obj)
            except AttributeError:  # a port viser tried and could not bind: never served
                pass
    if len(found) != 1:
        raise RuntimeError(f"{len(found)} websockets servers on viser's event loop")
    return found[0]


def _checked_handshakes(server, ws, host: str, token: str | None) -> None:
    """Check every handshake in the websockets server's ``process_request`` hook, before
    the connection is accepted; dispatch messages only from connections it let through."""
    loopback_only = is_loopback(host)
    cookie = token_cookie_name(server.get_port())
    live = ws._live_connections
    loop = ws._background_event_loop
    dispatch = ws._handle_incoming_message
    wss = _websockets_server(ws)
    serve_file = wss.process_request  # viser's: a file of the page, or None for a websocket
    approved: weakref.WeakSet = weakref.WeakSet()  # connections let through by the check

    def process_request(connection, request):
        response = serve_file(connection, request) if serve_file is not None else None
        problem = handshake_problem(
            request.path,
            request.headers,
            loopback_only=loopback_only,
            token=token,
            cookie_name=cookie,
        )
        if response is None:  # to become a websocket
            if problem is not None:
                print(
                    f"pendant: refused a websocket from {_peer(connection)}: {problem}",
                    flush=True,
                )
                return connection.respond(http.HTTPStatus.FORBIDDEN, f"{problem}\n")
            approved.add(connection)
            return None
        if token is None:
            return response
        if problem is not None:
            return connection.respond(
                http.HTTPStatus.FORBIDDEN,
                "This pendant needs its access token: open the address that pendant serve "
                "printed when it started.\n",
            )
        parts = urlsplit(request.path)
        query = parse_qs(parts.query, keep_blank_values=True)
        if TOKEN_PARAMETER not in query:
            return response
        # the address with the token: keep it in a cookie, and take it out of the address bar
        del query[TOKEN_PARAMETER]
        location = (parts.path or "/") + (f"?{urlencode(query, doseq=True)}" if query else "")
        return Response(
            http.HTTPStatus.SEE_OTHER.value,
            "See Other",
            Headers(
                {
                    "Location": location,
                    "Set-Cookie": f"{cookie}={token}; Path=/; HttpOnly; SameSite=Strict",
                    "Cache-Control": "no-store",
                    "Content-Length": "0",
                }
            ),
        )

    async def only_approved(client_id, message) -> None:
        connection = live.get(client_id)
        if connection is not None and connection in approved:
            await dispatch(client_id, message)

    async def drop(client_id, message) -> None:
        pass

    async def close_unchecked(conn) -> None:
        # a connect callback: runs before viser reads the connection's first message
        connection = live.get(conn.client_id)
        if connection is None or connection in approved:
            return
        conn._handle_incoming_message = drop  # its own handlers (the camera's) too
        await connection.close(1008, "not checked")

    ws._handle_incoming_message = only_approved
    ws.on_client_connect(close_unchecked)
    wss.process_request = process_request
    for connection in list(live.values()):  # accepted before the check existed
        if connection not in approved:
            asyncio.run_coroutine_threadsafe(connection.close(1008, "not checked"), loop)


def _peer(connection) -> str:
    try:
        return str(connection.remote_address[0])
    except Exception:
        return "?"


def value_problem(current, value) -> str | None:
    """Why a browser's `value` cannot replace an input's `current` value (it is not of the
    same type: a number, finite, for a number; true or false for a checkbox or a button; text
    for text; as many of those for a vector), or None when it can."""
    if isinstance(current, bool):
        return None if isinstance(value, bool) else f"expected true or false, got {_brief(value)}"
    if isinstance(current, int | float):
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"expected a number, got {_brief(value)}"
        if not math.isfinite(value):
            return f"expected a finite number, got {value!r}"
        return None
    if isinstance(current, str):
        return None if isinstance(value, str) else f"expected text, got {_brief(value)}"
    if isinstance(current, tuple):
        if not isinstance(value, list | tuple) or len(value) != len(current):
            return f"expected {len(current)} values, got {_brief(value)}"
        for c, v in zip(current, value, strict=True):
            problem = value_problem(c, v)
            if problem is not None:
                return problem
        return None
    return "this input takes no value from a browser"


def _brief(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


class _Settle:
    """Every browser ends with the value the server stores.

    viser stores a browser's value, then sends it to the other browsers; a value set from
    Python on another thread at that moment (the joint sliders follow the robot) sends first
    and stores last. The two can interleave so that the server keeps one value and the
    browsers (and late joiners) are left with the other. After a browser's value, the input
    is checked every :attr:`PERIOD` until :attr:`QUIET` after the last value or repair: when
    what the browsers were last sent is not what is stored, the stored value is sent again.
    """

    PERIOD = 0.1  # [s]
    QUIET = 0.5  # [s]

    def __init__(self, ws, handles):
        self.ws, self.handles = ws, handles
        self.buffer = ws._broadcast_buffer
        self.loop = ws._background_event_loop
        self.until: dict[str, float] = {}

    def watch(self, uuid: str) -> None:
        """A browser's value for `uuid` was stored and passed on (on the event loop)."""
        first = uuid not in self.until
        self.until[uuid] = self.loop.time() + self.QUIET
        if first:
            self.loop.call_later(self.PERIOD, self._check, uuid)

    def _last_sent(self, uuid: str):
        key = _messages.GuiUpdateMessage(uuid, {"value": None}).redundancy_key()
        with self.buffer.buffer_lock:
            message_id = self.buffer.id_from_redundancy_key.get(key)
            message = self.buffer.message_from_id.get(message_id)
        return (False, None) if message is None else (True, message.updates.get("value"))

    def _check(self, uuid: str) -> None:
        handle = self.handles.get(uuid)
        if handle is None:
            self.until.pop(uuid, None)
            return
        stored = handle._impl.value
        sent, last = self._last_sent(uuid)
        if sent and _as_tuple(last) != _as_tuple(stored):
            self.ws.queue_message(_messages.GuiUpdateMessage(uuid, {"value": stored}))
            self.until[uuid] = self.loop.time() + self.QUIET  # a write may still be landing
        if self.loop.time() < self.until[uuid]:
            self.loop.call_later(self.PERIOD, self._check, uuid)
        else:
            del self.until[uuid]


def _as_tuple(value):
    return tuple(value) if isinstance(value, list | tuple) else value


def _values_only(server, ws, host, refuse) -> None:
    original = server.gui._handle_gui_updates
    handles = server.gui._gui_input_handle_from_uuid
    settle = _Settle(ws, handles)
    ws.unregister_handler(_messages.GuiUpdateMessage, original)

    async def values_only(client_id, message) -> None:
        updates = message.updates
        if not isinstance(updates, dict) or "value" not in updates:
            return
        value = updates["value"]
        handle = handles.get(message.uuid)
        if handle is None:
            return
        state = handle._impl
        props = state.props
        field = getattr(props, "label", None) or "Input"
        problem = value_problem(state.value, value)
        options = getattr(props, "options", None)
        if problem is None and options is not None and value not in options:
            problem = f"{_brief(value)} is not one of {', '.join(map(str, options))}"
        if problem is None and isinstance(value, str | list | tuple):
            limit = MAX_TEXT_BYTES if getattr(props, "multiline", False) else MAX_VALUE_BYTES
            size = len(msgspec.msgpack.encode(value))
            if size > limit:
                problem = f"{size} bytes is too long (at most {limit})"
        if problem is not None:
            refuse(client_id, field, problem)
            return
        clamped = value
        if isinstance(value, int | float) and not isinstance(value, bool):
            lo, hi = getattr(props, "min", None), getattr(props, "max", None)
            if lo is not None and value < lo:
                clamped = lo
            elif hi is not None and value > hi:
                clamped = hi
        message.updates = {"value": clamped}
        await original(client_id, message)
        settle.watch(message.uuid)
        if clamped != value:  # the other browsers were sent the clamped value; and this one
            client = server.get_clients().get(client_id)
            if client is not None:
                client._websock_connection.queue_message(
                    _messages.GuiUpdateMessage(message.uuid, {"value": state.value})
                )

    ws.register_handler(_messages.GuiUpdateMessage, values_only)


class _Uploads:
    """Completed uploads of one server, per upload button, until their callbacks take them."""

    def __init__(self):
        self._lock = threading.Lock()
        self._files: dict[str, deque] = {}

    def put(self, uuid: str, client_id: int, file) -> None:
        with self._lock:
            self._files.setdefault(uuid, deque(maxlen=16)).append((client_id, file))

    def discard(self, uuid: str, file) -> None:
        with self._lock:
            files = self._files.get(uuid, deque())
            for k, (_, f) in enumerate(files):
                if f is file:
                    del files[k]
                    return

    def take(self, uuid: str, client_id: int | None):
        with self._lock:
            files = self._files.get(uuid)
            for k, (cid, file) in enumerate(files or ()):
                if cid == client_id:
                    del files[k]
                    return file
        return None


_UPLOADS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def take_upload(server: viser.ViserServer, handle, client_id: int | None):
    """The file whose upload by browser `client_id` completed and called `handle`'s
    callback (each file is taken once), or None (not uploaded through a hardened server:
    use ``handle.value``)."""
    uploads = _UPLOADS.get(server)
    return None if uploads is None else uploads.take(handle._impl.uuid, client_id)


def _bounded_uploads(server, ws, host, refuse) -> None:
    gui = server.gui
    states = gui._current_file_upload_states
    handles = gui._gui_input_handle_from_uuid
    buffer = ws._broadcast_buffer
    start, part, finish = (
        gui._handle_file_transfer_start,
        gui._handle_file_transfer_part,
        gui._finish_file_upload,
    )
    ws.unregister_handler(_messages.FileTransferStartUpload, start)
    ws.unregister_handler(_messages.FileTransferPart, part)
    uploads = _UPLOADS[server] = _Uploads()

    def route_acks(transfer: str, client_id: int) -> None:
        """Take the acknowledgements of `transfer` out of the broadcast (every browser, and
        kept for late joiners) and send them to the uploading browser only."""
        acks = []

        def match(m) -> bool:
            if isinstance(m, _messages.FileTransferPartAck) and m.transfer_uuid == transfer:
                acks.append(m)
                return True
            return False

        buffer.remove_from_buffer(match)
        client = server.get_clients().get(client_id)
        if client is not None:
            for ack in acks:
                client._websock_connection.queue_message(ack)

    def bounded_start(client_id, message) -> None:
        size, parts = message.size_bytes, message.part_count
        in_flight = sum(s["client_id"] == client_id for s in list(states.values()))
        if not isinstance(size, int) or size < 1 or size > MAX_UPLOAD_BYTES:
            problem = f"{size!r} bytes; a program has 1 to {MAX_UPLOAD_BYTES} bytes"
        elif not isinstance(parts, int) or not 1 <= parts <= min(MAX_UPLOAD_PARTS, size):
            problem = f"{parts!r} parts announced for {size} bytes"
        elif message.transfer_uuid in states:
            problem = "this transfer exists already"
        elif in_flight >= MAX_UPLOADS_IN_FLIGHT:
            problem = f"{in_flight} uploads are not finished yet"
        else:
            start(client_id, message)
            return
        print(f"pendant: refused an upload from browser {client_id}: {problem}", flush=True)
        refuse(client_id, "Upload", problem)

    def bounded_part(client_id, message) -> None:
        state = states.get(message.transfer_uuid)
        if state is None:
            return
        if state["client_id"] != client_id:
            return  # another browser's transfer (its id was visible to every browser)
        content = message.content
        if (
            not isinstance(content, bytes)
            or state["transferred_bytes"] + len(content) > state["total_bytes"]
        ):
            states.pop(message.transfer_uuid, None)
            problem = f"more bytes than the {state['total_bytes']} announced"
            print(f"pendant: dropped an upload from browser {client_id}: {problem}", flush=True)
            refuse(client_id, "Upload", problem)
            return
        part(client_id, message)
        route_acks(message.transfer_uuid, client_id)

    def kept_finish(client_id, transfer_uuid, source_component_uuid) -> None:
        # the file is kept for the callback *before* viser submits it to its thread pool
        state = states.get(transfer_uuid)
        handle = handles.get(source_component_uuid) if source_component_uuid else None
        file = None
        if state is not None and handle is not None:
            parts = state["parts"]
            if all(i in parts for i in range(state["part_count"])):
                content = b"".join(parts[i] for i in range(state["part_count"]))
                if len(content) == state["total_bytes"]:
                    file = viser.UploadedFile(state["filename"], content)
                    uploads.put(source_component_uuid, client_id, file)
        before = None if handle is None else handle._impl.value
        finish(client_id, transfer_uuid, source_component_uuid)
        if file is not None and handle._impl.value is before:  # viser did not take it
            uploads.discard(source_component_uuid, file)

    ws.register_handler(_messages.FileTransferStartUpload, bounded_start)
    ws.register_handler(_messages.FileTransferPart, bounded_part)
    gui._finish_file_upload = kept_finish
