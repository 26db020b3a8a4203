"""Editing one program from several places, in a real browser (headless Chromium) beside a
second browser played by a raw websocket client: the browser's editor save keeps a point
the other browser taught meanwhile, a change another program makes on disk is shown, a
draft goes to the file it was made from, and overlapping edits show both texts.

The steps share one server and one page (module scope) and run in file order.
"""

from __future__ import annotations

import re
import time

import pytest

from tests.support.wire import RawClient, notifications

from .conftest import POLL, PendantServer, open_pendant

PROGRAM = """\
# editing test program
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT a = J(10, -85, 90, -90, -90, 0)
PTP a
PTP home
"""
OTHER = "# other program\nROBOT ur5\nPOINT o = J(0, -90, 90, -90, -90, 0)\nPTP o\n"
TIMEOUT = 30_000  # [ms]


@pytest.fixture(scope="module")
def server(tmp_path_factory, browser_or_skip):
    folder = tmp_path_factory.mktemp("programs")
    (folder / "other.pnd").write_text(OTHER, encoding="utf-8")
    program = folder / "demo.pnd"
    program.write_text(PROGRAM, encoding="utf-8")
    s = PendantServer(program)
    yield s
    s.stop()


@pytest.fixture(scope="module")
def page(server, chromium):
    p = open_pendant(chromium, server.url)
    p.get_by_role("tab", name="Program").click()
    p.get_by_text("Edit program text").click()  # open the editor's folder
    yield p
    p.close()


@pytest.fixture(scope="module")
def other(server):
    """The second browser: a raw websocket client on the same page's origin."""
    c = RawClient(server.port, origin=f"http://127.0.0.1:{server.port}")
    yield c
    c.close()


def _editor(page):
    return page.locator("textarea").first


def _type(page, other, text: str) -> None:
    """The browser replaces the editor's text; wait until the server has it (the other
    browser is sent the shared editor's new value)."""
    box = _editor(page)
    box.fill(text)
    box.blur()
    uuid = other.gui("Text")["uuid"]
    other.wait_for(
        lambda m: m.get("uuid") == uuid and m.get("updates", {}).get("value") == text,
        timeout=30,
    )


def _file(server, name="demo.pnd") -> str:
    return (server.program.parent / name).read_text(encoding="utf-8")


def _wait_file(server, predicate, name="demo.pnd", timeout=30.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        text = _file(server, name)
        if predicate(text):
            return text
        time.sleep(0.05)
    raise AssertionError(f"{name} never became as expected:\n{_file(server, name)}")


def _click_other(other, label: str) -> None:
    other.set_value(other.gui(label)["uuid"], True)


def _see(page, text: str) -> None:
    page.get_by_text(re.compile(re.escape(text))).first.wait_for(timeout=TIMEOUT)


def test_a_browser_save_keeps_the_point_another_browser_taught_meanwhile(page, server, other):
    _type(page, other, PROGRAM.replace("PTP a\n", "PTP a v=60%\n"))
    other.set_value(other.gui("Point name")["uuid"], "b_point")
    time.sleep(0.2)
    _click_other(other, "Teach point")
    _wait_file(server, lambda t: "POINT b_point" in t)
    _see(page, "unsaved changes")  # the page keeps its draft, and says so
    page.get_by_role("button", name="Save text").click()
    text = _wait_file(server, lambda t: "PTP a v=60%" in t)
    assert "POINT b_point" in text
    _see(page, "merged with teach b_point")


def test_a_change_made_on_disk_is_shown_in_the_browser(page, server, other):
    path = server.program
    path.write_text(_file(server) + "WAIT 1s   # appended by another tool\n", encoding="utf-8")
    _see(page, "changed by another program")
    _see(page, "appended by another tool")  # the listing and the editor show it


def test_a_draft_goes_to_its_own_file_after_another_program_was_opened(page, server, other):
    draft = _file(server) + "WAIT 2s   # the page's unsaved edit\n"
    _type(page, other, draft)
    other.set_value(other.gui("Program file")["uuid"], "other.pnd")
    _see(page, "not the open program (other.pnd)")
    page.get_by_role("button", name="Save text").click()
    _wait_file(server, lambda t: "the page's unsaved edit" in t)
    assert _file(server, "other.pnd") == OTHER
    _see(page, "the open program is other.pnd")
    other.set_value(other.gui("Program file")["uuid"], "demo.pnd")
    _editor_shows(page, "demo.pnd", "up to date")  # not only "up to date": other.pnd was too


def _editor_shows(page, name: str, state: str) -> None:
    """Wait until the editor's status line names `name` and `state` (the editor follows the
    open program once the server has taken in a switch)."""
    status = page.locator("#pendant-editor-status")
    pattern = re.compile(rf"{re.escape(name)} version \d+ · {re.escape(state)}")
    status.filter(has_text=pattern).wait_for(timeout=TIMEOUT)


def test_overlapping_edits_show_both_texts_and_write_nothing(page, server, other):
    _editor_shows(page, "demo.pnd", "up to date")
    current = _file(server)
    _type(page, other, current.replace("POINT a = J(10,", "POINT a = J(25,"))
    server.program.write_text(current.replace("POINT a = J(10,", "POINT a = J(30,"))
    _see(page, "changed by another program")
    page.get_by_role("button", name="Save text").click()
    page.locator("#pendant-conflict").wait_for(timeout=TIMEOUT)
    assert "J(30," in _file(server) and "J(25," not in _file(server)
    assert not any("not saved" in n for n in notifications(other))  # only the one who saved
    page.get_by_role("button", name="Keep editing").click()
    assert "J(25," in _editor(page).input_value()  # the page's text is still there
    page.wait_for_timeout(POLL)
