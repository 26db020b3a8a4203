"""Several editors of one program, through the real websocket (raw clients speaking viser's
protocol, the control loop and the file watcher on their own threads): nothing taught or
written by one is lost when another saves, a change made on disk by another program reaches
every browser within a second or two, and a draft is saved to the file it was made from."""

from __future__ import annotations

import time

import pytest

from tests.support.app import connect_clients, wait_until
from tests.support.wire import notifications

PROGRAM = """\
# demo
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT a = J(20, -80, 80, -90, -90, 0)
PTP a v=30%
PTP home v=30%
"""
OTHER = "# other\nROBOT ur5\nPOINT o = J(0, -90, 90, -90, -90, 0)\nPTP o\n"


@pytest.fixture
def pair(app):
    a, b = connect_clients(app, 2)
    yield a, b
    a.close()
    b.close()


def _file(app, name="demo.pnd") -> str:
    return (app.store.root / name).read_text()


def _click(client, label):
    client.set_value(client.gui(label)["uuid"], True)


def _edit(client, app, text):
    """Browser `client` types `text` into the program editor (shared by every browser)."""
    client.set_value(client.gui("Text")["uuid"], text)
    wait_until(lambda: app.program.text.value == text)


def test_a_save_made_after_another_browser_taught_keeps_the_taught_point(app, pair):
    a, b = pair
    _edit(a, app, PROGRAM.replace("PTP a v=30%", "PTP a v=60%"))  # A edits
    b.set_value(b.gui("Point name")["uuid"], "b_point")  # B teaches meanwhile
    wait_until(lambda: app.teach.name.value == "b_point")
    _click(b, "Teach point")
    wait_until(lambda: "POINT b_point" in _file(app))
    assert app.program.editing()  # A's draft is kept, not replaced by B's teach
    _click(a, "Save text")  # A saves
    wait_until(lambda: "PTP a v=60%" in _file(app))
    text = _file(app)
    assert "POINT b_point" in text and "PTP a v=60%" in text
    wait_until(lambda: any("merged with teach b_point" in n for n in notifications(a)))
    assert not app.program.editing() and app.program.text.value == text


def test_a_change_on_disk_reaches_every_browser_and_is_not_overwritten(app, pair):
    a, b = pair
    _edit(a, app, PROGRAM.replace("# demo", "# demo, edited"))
    path = app.store.root / "demo.pnd"
    path.write_text(PROGRAM + "WAIT 1s   # appended by another tool\n")
    t0 = time.monotonic()
    for c in (a, b):  # every browser is told, within a second or two
        wait_until(lambda c=c: any("changed by another program" in n for n in notifications(c)))
    assert time.monotonic() - t0 < 2.5
    assert "appended by another tool" in app.document.program.text
    _click(a, "Save text")
    wait_until(lambda: "# demo, edited" in _file(app))
    assert "appended by another tool" in _file(app)


def test_a_draft_is_saved_to_its_own_file_after_another_browser_opened_another(app, pair):
    a, b = pair
    (app.store.root / "other.pnd").write_text(OTHER)
    wait_until(lambda: "other.pnd" in app.program.file.options)  # noqa: B023
    draft = PROGRAM + "WAIT 2s   # A's unsaved edit\n"
    _edit(a, app, draft)
    b.set_value(b.gui("Program file")["uuid"], "other.pnd")  # B opens another program
    wait_until(lambda: app.document.name == "other.pnd")
    assert app.program.text.value == draft  # A's draft stays, for demo.pnd
    _click(a, "Save text")
    wait_until(lambda: "A's unsaved edit" in _file(app, "demo.pnd"))
    assert _file(app, "other.pnd") == OTHER
    wait_until(lambda: any("the open program is other.pnd" in n for n in notifications(a)))


def test_overlapping_edits_are_refused_to_the_browser_that_saved(app, pair):
    a, b = pair
    _edit(a, app, PROGRAM.replace("POINT a = J(20,", "POINT a = J(25,"))
    path = app.store.root / "demo.pnd"
    path.write_text(PROGRAM.replace("POINT a = J(20,", "POINT a = J(30,"))  # another tool
    wait_until(lambda: "J(30," in app.document.program.text)
    _click(a, "Save text")
    wait_until(lambda: any("Not done" in n and "not saved" in n for n in notifications(a)))
    assert "J(30," in _file(app) and "J(25," not in _file(app)  # nothing overwritten
    assert not any("not saved" in n for n in notifications(b))  # told to the one who saved
    modal, keep, take, replace = app.program.last_conflict
    assert app.program.editing()  # A's text is still in the editor
    replace.value = True  # A decides, having seen both: replace the file with theirs
    wait_until(lambda: "J(25," in _file(app))
