"""Websockets are checked at their opening handshake, before they are accepted: a refused
client gets ``403 Forbidden`` and nothing it sent is ever processed, even GUI messages written
in the same TCP segment as its handshake (:func:`tests.support.wire.pipelined_handshake`).
Beyond loopback every browser needs the access token that ``pendant serve`` prints once.

(Closing a connection after accepting it is not enough: viser still dispatches the messages
that arrived before the close. That is how ``Origin: http://evil.example`` once moved the
robot and taught a point.)
"""

from __future__ import annotations

import http.client
import math
import time

import numpy as np
import pytest
from viser import _messages
from websockets.exceptions import InvalidStatus

from pendant.errors import PendantError
from pendant.web.security import (
    TOKEN_VARIABLE,
    access_token,
    handshake_problem,
    new_token,
    token_cookie_name,
)
from tests.support.app import connect_clients, running_app, wait_until
from tests.support.serve import ServeProcess, non_loopback_address
from tests.support.wire import RawClient, camera_message, pipelined_handshake

PROGRAM = """\
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
PTP home
"""
ITERATIONS = 40  # attacks of each kind, each a fresh connection
TOKEN = "pendant-test-token-0123456789abcdef"


# ---------------------------------------------------------------- helpers
def attack(app, **client) -> list:
    """What a hostile page would pipeline: register, drag the first joint to 40 deg, name a
    point ``evil`` and click Teach, hold the Z+ jog button, click Run. (The ids are read by
    a client of the pendant's own page: `client` are its RawClient arguments.)"""
    (c,) = connect_clients(app, **client)
    uuids = {
        label: c.gui(label)["uuid"]
        for label in ("J1 [deg]", "Point name", "Teach point", "Z +", "Run")
    }
    c.close()
    wait_until(lambda: len(app.server.get_clients()) == 0)
    return [
        camera_message(),
        _messages.GuiUpdateMessage(uuids["J1 [deg]"], {"value": 40.0}),
        _messages.GuiUpdateMessage(uuids["Point name"], {"value": "evil"}),
        _messages.GuiUpdateMessage(uuids["Teach point"], {"value": True}),
        _messages.GuiButtonHoldMessage(uuids["Z +"], 20.0),
        _messages.GuiUpdateMessage(uuids["Run"], {"value": True}),
    ]


class State:
    """What a processed attack would change."""

    def __init__(self, app):
        self.app = app
        self.q = app.controller.q.copy()
        self.text = (app.store.root / "demo.pnd").read_text(encoding="utf-8")
        self.slider = app.jog.sliders[0].value
        self.name = app.teach.name.value
        self.connected = []
        app.server.on_client_connect(self.connected.append)

    def assert_unchanged(self) -> None:
        app, c = self.app, self.app.controller
        app.settle()
        assert c.joint_target is None and np.all(c.q == self.q)
        assert c.last_snapshot.activity == "idle" and c.program_state == "idle"
        assert (app.store.root / "demo.pnd").read_text(encoding="utf-8") == self.text
        assert app.jog.sliders[0].value == self.slider  # not even stored by viser
        assert app.teach.name.value == self.name
        assert self.connected == [] and len(app.server.get_clients()) == 0


def http_get(port: int, path: str, *, cookie: str | None = None) -> http.client.HTTPResponse:
    """One GET (redirects not followed); the response, read."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.request("GET", path, headers={"Cookie": cookie} if cookie else {})
    response = conn.getresponse()
    response.body = response.read()
    conn.close()
    return response


# ---------------------------------------------------------------- the race
def test_a_refused_handshake_processes_nothing_it_pipelined(app):
    port = app.server.get_port()
    messages = attack(app)
    state = State(app)
    hostile = [
        {"origin": "http://evil.example"},
        {"origin": "null"},
        {"origin": f"http://evil.example:{port}", "host": f"evil.example:{port}"},  # rebinding
        {"origin": f"http://127.0.0.1:{port + 1}"},
    ]
    for _ in range(ITERATIONS):
        for kwargs in hostile:
            answer = pipelined_handshake(port, messages, **kwargs)
            assert answer.status == 403, (kwargs, answer.answer[:80])
    time.sleep(0.5)  # anything processed would have moved the robot by now
    state.assert_unchanged()
    # the same bytes from the pendant's own page do all of it: the attack was a real one
    answer = pipelined_handshake(port, messages, origin=f"http://127.0.0.1:{port}", linger=1.0)
    assert answer.status == 101
    wait_until(lambda: "POINT evil" in (app.store.root / "demo.pnd").read_text())
    c = app.controller
    wait_until(lambda: np.any(c.q != state.q) or c.program_state != "idle")  # jogged or ran


def test_a_connection_accepted_before_the_check_is_closed_and_not_heard(programs, ur5):
    import viser

    from pendant.cell import ProgramStore
    from pendant.web import PendantApp

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    early = RawClient(server.get_port(), origin="http://evil.example")  # no check yet
    app = None
    try:
        app = PendantApp(server, ur5, ProgramStore(programs), "demo.pnd", geometry="collision")
        assert early.closed.wait(5)
        assert len(server.get_clients()) == 0
    finally:
        early.close()
        if app is not None:
            app.close()
        server.stop()


# ---------------------------------------------------------------- the token
@pytest.fixture
def token_app(programs, ur5):
    """The pendant on 127.0.0.1 with an access token (as PENDANT_TOKEN sets it)."""
    with running_app(programs, ur5, "demo.pnd", token=TOKEN) as a:
        yield a


def test_without_the_right_token_no_websocket_is_accepted(token_app, capfd):
    app = token_app
    port = app.server.get_port()
    own = f"http://127.0.0.1:{port}"
    near_miss = TOKEN[:-1] + ("x" if TOKEN[-1] != "x" else "y")
    refused = [
        {},
        {"path": "/?token="},
        {"path": f"/?token={near_miss}"},
        {"path": f"/?token={TOKEN[:-1]}"},
        {"path": f"/?token={TOKEN}x"},
        {"cookie": f"{token_cookie_name(port + 1)}={TOKEN}"},  # another pendant's
        {"cookie": f"{token_cookie_name(port)}={near_miss}"},
        {"path": f"/?token={TOKEN}", "origin": "http://evil.example"},  # the token is not all
    ]
    for kwargs in refused:
        kwargs.setdefault("origin", own)
        with pytest.raises(InvalidStatus) as exc:
            RawClient(port, **kwargs)
        assert exc.value.response.status_code == 403, kwargs
    messages = attack(app, path=f"/?token={TOKEN}")
    state = State(app)
    for _ in range(ITERATIONS):
        for path in ("/", f"/?token={near_miss}"):
            assert pipelined_handshake(port, messages, origin=own, path=path).status == 403
    time.sleep(0.5)
    state.assert_unchanged()
    # the right token, in the address or in the cookie: connected, and it works
    for kwargs in ({"path": f"/?token={TOKEN}"}, {"cookie": f"{token_cookie_name(port)}={TOKEN}"}):
        c = RawClient(port, origin=own, **kwargs)
        try:
            wait_until(lambda: len(app.server.get_clients()) == 1)
            c.set_value(c.gui("J1 [deg]")["uuid"], 5.0)
            wait_until(lambda: math.degrees(app.controller.q[0]) > 4.9)
            app.controller.stop()
        finally:
            c.close()
        wait_until(lambda: len(app.server.get_clients()) == 0)
    out, err = capfd.readouterr()
    assert "refused a websocket" in out
    assert TOKEN not in out + err and near_miss not in out + err  # never logged


def test_the_page_needs_the_token_and_keeps_it_in_a_cookie(token_app):
    port = token_app.server.get_port()
    cookie = token_cookie_name(port)
    for path in ("/", "/index.html", "/?token=wrong", f"/?token={TOKEN[:-1]}"):
        r = http_get(port, path)
        assert r.status == 403 and b"access token" in r.body, path
        assert TOKEN.encode() not in r.body
    r = http_get(port, f"/?token={TOKEN}&websocket=x")
    assert r.status == 303
    assert r.getheader("Location") == "/?websocket=x"  # the token out of the address bar
    set_cookie = r.getheader("Set-Cookie")
    assert set_cookie.startswith(f"{cookie}={TOKEN};")
    assert "HttpOnly" in set_cookie and "SameSite=Strict" in set_cookie
    r = http_get(port, "/", cookie=f"other=1; {cookie}={TOKEN}")
    assert r.status == 200 and b"<html" in r.body.lower()


def test_loopback_needs_no_token(app):
    port = app.server.get_port()
    assert http_get(port, "/").status == 200
    assert http_get(port, "/?token=anything").status == 200  # a token given is ignored
    for path in ("/", "/?token=anything"):
        c = RawClient(port, origin=f"http://127.0.0.1:{port}", path=path)
        c.gui("Teach point")
        c.close()
    assert set(app.protections) >= {"origin"} and "token" not in app.protections


def test_beyond_loopback_there_is_no_pendant_without_a_token(programs, ur5):
    import viser

    from pendant.cell import ProgramStore
    from pendant.web import PendantApp

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with pytest.raises(PendantError, match="access token"):
            PendantApp(server, ur5, ProgramStore(programs), "demo.pnd", host="0.0.0.0")
    finally:
        server.stop()


def test_handshake_problem_says_why_without_the_token():
    from websockets.datastructures import Headers

    def problem(path="/", token=TOKEN, **headers):
        h = Headers({"Host": "cell-3:8080", **headers})
        return handshake_problem(
            path, h, loopback_only=False, token=token, cookie_name="pendant-token-8080"
        )

    assert problem(token=None) is None
    assert problem(f"/?token={TOKEN}") is None
    assert problem(Cookie=f"a=b; pendant-token-8080={TOKEN}") is None
    assert problem() == "no access token"
    assert problem("/?token=abc") == "wrong access token"
    assert problem(f"/?token={TOKEN}", Origin="http://evil.example").startswith("origin")
    assert problem(f"/?token={TOKEN}&token=x") is None  # any presented candidate may match
    assert problem("/?token=%FF%FE") == "wrong access token"  # not UTF-8: no exception


def test_access_token_beyond_loopback_only_unless_set():
    assert access_token("127.0.0.1", {}) is None and access_token("localhost", {}) is None
    a, b = access_token("0.0.0.0", {}), access_token("192.0.2.7", {})
    assert a != b and len(a) >= 43 and len(new_token()) >= 43
    assert access_token("127.0.0.1", {TOKEN_VARIABLE: TOKEN}) == TOKEN  # loopback accepts one
    assert access_token("0.0.0.0", {TOKEN_VARIABLE: TOKEN}) == TOKEN
    for bad in ("short", "", "x" * 20 + " space", "x" * 20 + ";", "x" * 20 + "é"):
        with pytest.raises(PendantError, match=TOKEN_VARIABLE):
            access_token("0.0.0.0", {TOKEN_VARIABLE: bad})


# ---------------------------------------------------------------- pendant serve
ADDRESS = non_loopback_address()
beyond_loopback = pytest.mark.skipif(
    ADDRESS is None, reason="this machine has no address beyond loopback"
)


@beyond_loopback
def test_pendant_serve_beyond_loopback_prints_its_token_once_and_requires_it(tmp_path):
    program = tmp_path / "demo.pnd"
    program.write_text(PROGRAM, encoding="utf-8")
    server = ServeProcess(program, host=ADDRESS)
    try:
        url = server.url
        assert url.startswith(f"http://{ADDRESS}:{server.port}/?token=")
        token = url.split("?token=", 1)[1]
        assert len(token) >= 43
        own = f"http://{ADDRESS}:{server.port}"
        for path in ("/", "/?token=" + token[:-2]):
            with pytest.raises(InvalidStatus) as exc:
                RawClient(server.port, address=ADDRESS, origin=own, path=path)
            assert exc.value.response.status_code == 403
            answer = pipelined_handshake(
                server.port, [camera_message()], address=ADDRESS, origin=own, path=path
            )
            assert answer.status == 403
        c = RawClient(server.port, address=ADDRESS, origin=own, path=f"/?token={token}")
        c.gui("Teach point")
        c.close()
    finally:
        status = server.stop()
    out = server.output()
    assert status == 0, out
    assert out.count(token) == 1, out  # in the URL at start, never again
    assert "WARNING" in out and "token" in out


def test_pendant_serve_on_loopback_prints_no_token(tmp_path):
    program = tmp_path / "demo.pnd"
    program.write_text(PROGRAM, encoding="utf-8")
    server = ServeProcess(program, host="127.0.0.1")
    try:
        assert server.url == f"http://127.0.0.1:{server.port}/"
        c = RawClient(server.port, origin=f"http://127.0.0.1:{server.port}")
        c.gui("Teach point")
        c.close()
    finally:
        status = server.stop()
    assert status == 0 and "WARNING" not in server.output()
