"""The program on disk is one versioned document: every change is applied to the version it
was made on, merged when it does not overlap, refused when it does, never silently dropped;
changes made on disk by other programs are noticed and never overwritten unseen; a draft is
saved to the file it was made from."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from pendant.cell.document import EditConflict, ProgramDocument
from pendant.cell.merging import merge_texts
from pendant.cell.store import ProgramStore
from pendant.errors import Refused

HOME = [0, -90, 90, -90, -90, 0]
DEMO = """\
# demo
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT a = J(20, -80, 80, -90, -90, 0)
PTP a v=30%
PTP home v=30%
"""
OTHER = "# the other program\nROBOT ur5\nPOINT o = J(0, -90, 90, -90, -90, 0)\nPTP o\n"


@pytest.fixture
def doc(tmp_path):
    (tmp_path / "demo.pnd").write_text(DEMO)
    (tmp_path / "other.pnd").write_text(OTHER)
    return ProgramDocument(ProgramStore(tmp_path), "demo.pnd", robot_name="ur5")


def _file(doc, name="demo.pnd") -> str:
    return (doc.store.root / name).read_text()


def _external_write(path: Path, text: str) -> None:
    """Another program writes the file (a new inode or not: both must be seen)."""
    path.write_text(text)
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000))  # coarse clocks


def test_an_editor_save_made_before_a_teach_keeps_the_taught_point(doc):
    draft = doc.draft()  # browser A starts editing
    edited = draft.text.replace("PTP a v=30%", "PTP a v=50%")
    doc.teach("b_point", HOME)  # browser B teaches meanwhile
    result = doc.save_draft(edited, draft)  # A saves
    text = _file(doc)
    assert "POINT b_point = J(0, -90, 90, -90, -90, 0)" in text and "PTP a v=50%" in text
    assert result.merged_with == ("teach b_point",)
    assert doc.version == draft.version + 2


def test_a_change_made_on_disk_is_noticed_and_merged_with_an_editor_save(doc):
    draft = doc.draft()
    edited = draft.text.replace("# demo", "# demo, edited in the browser")
    _external_write(doc.store.root / "demo.pnd", DEMO + "WAIT 1s   # appended by another tool\n")
    change = doc.poll()
    assert change is not None and change.origin == "disk" and change.version == draft.version + 1
    assert "appended by another tool" in doc.program.text
    assert doc.poll() is None  # seen once
    doc.save_draft(edited, draft)
    text = _file(doc)
    assert "appended by another tool" in text and "edited in the browser" in text


def test_a_change_on_disk_not_yet_polled_is_taken_in_before_any_write(doc):
    _external_write(doc.store.root / "demo.pnd", DEMO + "WAIT 2s\n")
    seen = []
    doc.subscribe(seen.append)
    doc.teach("p9", HOME)  # no poll in between: the teach still sees the disk first
    assert "WAIT 2s" in _file(doc) and "POINT p9" in _file(doc)
    assert [c.origin for c in seen] == ["disk", "teach p9"]


def test_a_draft_is_saved_to_the_file_it_was_made_from(doc):
    draft = doc.draft()  # A edits demo.pnd
    edited = draft.text + "WAIT 3s\n"
    doc.open("other.pnd")  # B opens another program
    result = doc.save_draft(edited, draft)
    assert result.name == "demo.pnd" and not result.opened
    assert _file(doc, "demo.pnd") == edited
    assert _file(doc, "other.pnd") == OTHER  # untouched
    assert doc.name == "other.pnd" and doc.program.text == OTHER


def test_overlapping_edits_are_refused_with_both_texts_and_nothing_written(doc):
    draft = doc.draft()
    mine = draft.text.replace(
        "POINT a = J(20, -80, 80, -90, -90, 0)", "POINT a = J(25, -80, 80, -90, -90, 0)"
    )
    doc.teach("a", [21, -80, 80, -90, -90, 0], touch_up=True)  # B touches a up meanwhile
    before = _file(doc)
    with pytest.raises(EditConflict) as err:
        doc.save_draft(mine, draft)
    exc = err.value
    assert _file(doc) == before  # nothing written
    assert exc.current_text == before and exc.changed_by == ("touch-up a",)
    line = before.splitlines().index("POINT a = J(21, -80, 80, -90, -90, 0)") + 1
    assert exc.conflicts == ((line, line),)
    assert "Your text is still in the editor" in str(exc) and f"line {line}" in str(exc)
    # the operator, having seen both, chooses to replace the file with their text
    doc.save_draft(mine, draft, force=True)
    assert "POINT a = J(25, -80, 80, -90, -90, 0)" in _file(doc)
    assert (doc.store.root / "demo.pnd.bak").read_text() == before  # the other kept as .bak


def test_a_touch_up_confirmed_after_the_point_changed_is_refused(doc):
    asked = "POINT a = J(20, -80, 80, -90, -90, 0)"
    doc.set_text(doc.program.text.replace(asked, "POINT a = J(30, -80, 80, -90, -90, 0)"))
    with pytest.raises(Refused, match="changed since you asked"):
        doc.teach("a", HOME, touch_up=True, expected_line=asked)
    assert "POINT a = J(30, -80, 80, -90, -90, 0)" in _file(doc)
    doc.teach("a", HOME, touch_up=True, expected_line="POINT a = J(30, -80, 80, -90, -90, 0)")
    assert "POINT a = J(0, -90, 90, -90, -90, 0)" in _file(doc)


def test_a_file_deleted_on_disk_keeps_its_text_and_is_written_again(doc):
    path = doc.store.root / "demo.pnd"
    path.unlink()
    change = doc.poll()
    assert change is not None and change.origin == "disk-missing" and not doc.saved
    doc.teach("p1", HOME)
    assert "POINT p1" in path.read_text() and "POINT home" in path.read_text()


def test_a_file_made_unreadable_on_disk_is_never_overwritten(doc):
    path = doc.store.root / "demo.pnd"
    path.write_bytes(b"\xff\xfe garbage from another tool")
    assert doc.poll() is None  # not readable: nothing shown as a version, tried again later
    with pytest.raises(Refused, match="UTF-8"):
        doc.teach("p1", HOME)
    assert path.read_bytes() == b"\xff\xfe garbage from another tool"


def test_line_endings_of_the_file_are_kept_by_an_editor_save(tmp_path):
    (tmp_path / "crlf.pnd").write_bytes(DEMO.replace("\n", "\r\n").encode())
    doc = ProgramDocument(ProgramStore(tmp_path), "crlf.pnd", robot_name="ur5")
    draft = doc.draft()
    browser = draft.text.replace("\r\n", "\n").replace("v=30%", "v=40%")  # a text area: LF
    doc.teach("t", HOME)
    doc.save_draft(browser, draft)
    data = (tmp_path / "crlf.pnd").read_bytes()
    assert b"v=40%" in data and b"POINT t" in data and b"\n" not in data.replace(b"\r\n", b"")


def test_merge_rules():
    base = "a\nb\nc\n"
    assert merge_texts(base, "A\nb\nc\n", "a\nb\nc\nd\n").text == "A\nb\nc\nd\n"
    assert merge_texts(base, "a\nb\nc\n", "x\n").text == "x\n"  # no edit: theirs
    assert merge_texts(base, "a\nB\nc\n", "a\nB\nc\n").text == "a\nB\nc\n"  # the same edit
    m = merge_texts(base, "a\nB\nc\n", "a\nX\nc\n")
    assert not m.clean and m.conflicts == ((2, 2),)


@pytest.fixture
def read_only_folder(tmp_path):
    """A programs folder nobody can write to, root included (CI runs as root, who ignores
    permission bits): the immutable attribute (chattr +i) or a read-only tmpfs."""
    folder = tmp_path / "ro"
    folder.mkdir()
    (folder / "demo.pnd").write_text(DEMO)
    undo = []
    if os.geteuid() != 0:
        os.chmod(folder, 0o555)
        undo.append(lambda: os.chmod(folder, 0o755))
    elif (
        shutil.which("chattr")
        and subprocess.run(
            ["chattr", "+i", str(folder)], capture_output=True, check=False
        ).returncode
        == 0
    ):
        undo.append(lambda: subprocess.run(["chattr", "-i", str(folder)], check=False))
    else:
        mount = ["mount", "-t", "tmpfs", "tmpfs", str(folder)]
        if subprocess.run(mount, capture_output=True, check=False).returncode != 0:
            pytest.skip("cannot make a folder read-only for root here (no chattr, no mount)")
        undo.append(lambda: subprocess.run(["umount", str(folder)], check=False))
        (folder / "demo.pnd").write_text(DEMO)
        subprocess.run(["mount", "-o", "remount,ro", str(folder)], check=True)
    yield folder
    for u in reversed(undo):
        u()


def test_a_read_only_programs_folder_says_nothing_was_changed(read_only_folder):
    doc = ProgramDocument(ProgramStore(read_only_folder), "demo.pnd", robot_name="ur5")
    with pytest.raises(Refused, match="Nothing was changed") as err:
        doc.teach("p1", HOME)
    assert "demo.pnd" in str(err.value)
    with pytest.raises(Refused, match="Nothing was changed"):
        doc.save_draft(DEMO + "WAIT 1s\n", doc.draft())
    assert (read_only_folder / "demo.pnd").read_text() == DEMO
    assert doc.version == 1 and not list(read_only_folder.glob(".*.tmp"))


def test_interleaved_edits_from_disk_teaches_and_stale_editor_saves_lose_nothing(doc):
    """A seeded random interleaving of: another program appending a line on disk, a teach, a
    poll, and an editor save made on a draft several versions old. Every appended line,
    every taught point and every editor edit ends in the file."""
    import random

    rng = random.Random(7)
    path = doc.store.root / "demo.pnd"
    appended, taught, edited = [], [], []
    draft, draft_text = doc.draft(), None
    for k in range(60):
        action = rng.choice(["disk", "teach", "poll", "edit", "save"])
        if action == "disk":
            line = f"WAIT 0.{k}s   # disk {k}"
            _external_write(path, path.read_text() + line + "\n")
            appended.append(line)
        elif action == "teach":
            doc.teach(f"t{k}", [k, -90, 90, -90, -90, 0])
            taught.append(f"POINT t{k} = J({k}, -90, 90, -90, -90, 0)")
        elif action == "poll":
            doc.poll()
        elif action == "edit" and draft_text is None:
            draft = doc.draft()
            draft_text = draft.text.replace("# demo", f"# demo edited {k}", 1)
            edited.append(f"# demo edited {k}")
        elif action == "save" and draft_text is not None:
            doc.save_draft(draft_text, draft)
            draft_text = None
    text = path.read_text()
    for line in appended + taught:
        assert line in text, line
    if edited:
        assert any(e in text for e in edited[-1:]) or draft_text is not None
