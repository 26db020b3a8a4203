"""The access token in a real browser: ``pendant serve`` bound beyond loopback (to this
machine's own non-loopback address, for the length of the test), opened at the address it
printed. The page's first answer keeps the token in a cookie and takes it out of the address
bar; the websocket then carries the cookie. Without the token: no page, no websocket.
"""

from __future__ import annotations

import pytest

from tests.support.serve import ServeProcess, non_loopback_address

from .conftest import RENDER_TIMEOUT

PROGRAM = """\
# access token browser test
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
PTP home
"""
OPEN_WEBSOCKET = """([address, version]) => new Promise((resolve) => {
    const ws = new WebSocket(address, ["viser-v" + version]);
    ws.onopen = () => { ws.close(); resolve("open"); };
    ws.onerror = () => resolve("refused");
    setTimeout(() => resolve("no answer"), 10000);
})"""
ADDRESS = non_loopback_address()
pytestmark = pytest.mark.skipif(
    ADDRESS is None, reason="this machine has no address beyond loopback"
)


@pytest.fixture(scope="module")
def server(tmp_path_factory, browser_or_skip):
    program = tmp_path_factory.mktemp("programs") / "token.pnd"
    program.write_text(PROGRAM, encoding="utf-8")
    s = ServeProcess(program, host=ADDRESS)
    yield s
    s.stop()


def test_the_printed_address_opens_the_pendant_and_nothing_else_does(server, chromium):
    url = server.url
    assert "?token=" in url
    token = url.split("?token=", 1)[1]
    base = f"http://{ADDRESS}:{server.port}/"
    page = chromium.new_page()
    try:
        page.goto(url)
        # the GUI arrives over the websocket: the cookie got it through the handshake
        page.get_by_role("button", name="STOP", exact=True).wait_for(timeout=RENDER_TIMEOUT)
        assert page.url == base  # the token is not left in the address bar
        (cookie,) = [c for c in chromium.cookies(base) if c["name"].startswith("pendant-token")]
        assert cookie["value"] == token and cookie["httpOnly"] and cookie["sameSite"] == "Strict"
        page.get_by_role("button", name="STOP", exact=True).click()
        # websockets from the pendant's own page: the cookie is enough; without it, the token
        ws = f"ws://{ADDRESS}:{server.port}/"
        version = _viser_version()
        assert page.evaluate(OPEN_WEBSOCKET, [ws, version]) == "open"
        chromium.clear_cookies()
        assert page.evaluate(OPEN_WEBSOCKET, [ws, version]) == "refused"
        assert page.evaluate(OPEN_WEBSOCKET, [ws + "?token=x", version]) == "refused"
        assert page.evaluate(OPEN_WEBSOCKET, [f"{ws}?token={token}", version]) == "open"
        page.reload()
        assert "access token" in page.content()
        page.goto(base + "?token=" + token[:-1])
        assert "access token" in page.content()
    finally:
        page.close()
    assert server.output().count(token) == 1  # printed once, at start


def _viser_version() -> str:
    import viser

    return viser.__version__
