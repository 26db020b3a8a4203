"""Load and save: an unchanged program is reproduced byte for byte; teaching a point changes
only that point's line (or adds one); renames and deletions touch only what they must; saves
are atomic and keep the previous version."""

from __future__ import annotations

import difflib
import os
from pathlib import Path

import pytest

from pendant.errors import ProgramEditError
from pendant.language import editing, load_program, parse_program
from pendant.storage import save_text_atomic

ROOT = Path(__file__).resolve().parent.parent
FILES = sorted((ROOT / "programs").glob("*.pnd")) + sorted(
    (ROOT / "tests" / "broken").glob("*.pnd")
)
TEXT_FILES = [p for p in FILES if p.name != "not_utf8.pnd"]

CELL = """\
# a cell
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
  POINT pick = J(10, -80, 100, -110, -90, 0)   # taught by hand

PTP home v=50%
LIN pick v=100mm/s
"""


def variants(text: str):
    """The text as written, with CRLF and CR line endings, and without its last newline."""
    yield "as-is", text
    lf = text.replace("\r\n", "\n").replace("\r", "\n")
    yield "crlf", lf.replace("\n", "\r\n")
    yield "cr", lf.replace("\n", "\r")
    yield "no-final-newline", text.rstrip("\r\n")


def test_the_corpus_is_there():
    assert len(list((ROOT / "programs").glob("*.pnd"))) >= 7
    assert len(list((ROOT / "tests" / "broken").glob("*.pnd"))) >= 16


@pytest.mark.parametrize("path", TEXT_FILES, ids=lambda p: p.name)
def test_saving_an_unchanged_program_reproduces_it_byte_for_byte(path, tmp_path):
    original = path.read_bytes()
    for name, text in variants(original.decode("utf-8")):
        target = tmp_path / f"{name}.pnd"
        target.write_bytes(text.encode("utf-8"))
        prog = load_program(target)
        assert prog.text == text
        assert "".join(prog.lines) == text
        copy = tmp_path / f"{name}-copy.pnd"
        save_text_atomic(copy, prog.text)
        assert copy.read_bytes() == text.encode("utf-8"), name
        # and re-saving the same text over itself changes nothing, not even the backup
        save_text_atomic(copy, load_program(copy).text)
        assert copy.read_bytes() == text.encode("utf-8")
        assert not (tmp_path / f"{name}-copy.pnd.bak").exists()


def changed_lines(old: str, new: str):
    """(removed, added) lines of a line diff, endings kept."""
    diff = list(difflib.ndiff(old.splitlines(keepends=True), new.splitlines(keepends=True)))
    return (
        [d[2:] for d in diff if d.startswith("- ")],
        [d[2:] for d in diff if d.startswith("+ ")],
    )


@pytest.mark.parametrize("name, text", list(variants(CELL)), ids=[n for n, _ in variants(CELL)])
def test_teaching_an_existing_point_changes_only_its_line(name, text):
    prog = parse_program(text)
    new = editing.with_point(prog, "pick", [12.5, -81, 101.25, -110, -90, 0.0001])
    removed, added = changed_lines(text, new)
    assert len(removed) == len(added) == 1
    ending = "\r\n" if "\r\n" in text else "\r" if "\r" in text else "\n"
    assert (
        removed[0].rstrip("\r\n")
        == "  POINT pick = J(10, -80, 100, -110, -90, 0)   # taught by hand"
    )
    # indentation, the comment and its spacing, and the line ending are kept
    assert (
        added[0] == "  POINT pick = J(12.5, -81, 101.25, -110, -90, 0)   # taught by hand" + ending
    )
    reparsed = parse_program(new)
    assert reparsed.ok and reparsed.points["pick"].position.values == (
        12.5,
        -81,
        101.25,
        -110,
        -90,
        0,
    )


@pytest.mark.parametrize("name, text", list(variants(CELL)), ids=[n for n, _ in variants(CELL)])
def test_teaching_a_new_point_adds_exactly_one_line_after_the_last_point(name, text):
    prog = parse_program(text)
    new = editing.with_point(prog, "place", [-20, -90, 90, -90, -90, 45])
    old_lines, new_lines = text.splitlines(keepends=True), new.splitlines(keepends=True)
    assert len(new_lines) == len(old_lines) + 1
    assert new_lines[4].rstrip("\r\n") == "POINT place = J(-20, -90, 90, -90, -90, 45)"
    assert [line.rstrip("\r\n") for line in new_lines[:4] + new_lines[5:]] == [
        line.rstrip("\r\n") for line in old_lines
    ]
    ending = "\r\n" if "\r\n" in text else "\r" if "\r" in text else "\n"
    assert new_lines[4].endswith(ending)
    assert new.endswith(("\n", "\r")) == text.endswith(("\n", "\r"))
    assert parse_program(new).points["place"].line == 5


def test_a_new_point_in_a_file_without_points_goes_after_the_header():
    text = "# header\nROBOT ur5\nTOOL tool0\nPTP J(0, -90, 90, -90, -90, 0)\n"
    new = editing.with_point(parse_program(text), "p1", [1, 2, 3, 4, 5, 6])
    assert new == (
        "# header\nROBOT ur5\nTOOL tool0\nPOINT p1 = J(1, 2, 3, 4, 5, 6)\n"
        "PTP J(0, -90, 90, -90, -90, 0)\n"
    )
    assert editing.with_point(parse_program(""), "p1", [0, 0]) == "POINT p1 = J(0, 0)\n"


def test_appending_after_a_last_line_without_newline_keeps_the_file_without_one():
    text = "ROBOT ur5\nPOINT a = J(0, 0, 0, 0, 0, 0)"
    new = editing.with_point(parse_program(text), "b", [1, 1, 1, 1, 1, 1])
    assert new == "ROBOT ur5\nPOINT a = J(0, 0, 0, 0, 0, 0)\nPOINT b = J(1, 1, 1, 1, 1, 1)"


def test_teaching_replaces_an_x_point_by_its_joint_values():
    text = (
        "POINT p = X(400, 0, 300, 180, 0, 0) IN table  # keep me\n"
        "BASE table = X(0, 0, 0, 0, 0, 0)\n"
    )
    new = editing.with_point(parse_program(text), "p", [0, -90, 90, -90, -90, 0])
    assert new.splitlines()[0] == "POINT p = J(0, -90, 90, -90, -90, 0)  # keep me"


def test_point_lines_are_written_to_a_thousandth():
    assert (
        editing.format_point_line("p", [1.23456, -0.0004, 90, 1e-9, -12.5])
        == "POINT p = J(1.235, 0, 90, 0, -12.5)"
    )


def test_rename_touches_the_definition_and_the_uses_only():
    text = (
        "POINT a = J(0, 0)   # a is the start\nPOINT b = J(1, 1)\n"
        "PTP a a=50%\nCIRC a b v=1m/s a=1m/s2\nLIN X(1, 2, 3) IN a\nBASE a = X(0, 0, 0, 0, 0, 0)\n"
    )
    new = editing.with_point_renamed(parse_program(text), "a", "start")
    assert new == (
        "POINT start = J(0, 0)   # a is the start\nPOINT b = J(1, 1)\n"
        "PTP start a=50%\nCIRC start b v=1m/s a=1m/s2\nLIN X(1, 2, 3) IN a\n"
        "BASE a = X(0, 0, 0, 0, 0, 0)\n"
    )
    assert parse_program(new).ok


def test_rename_refuses_a_taken_or_invalid_name_and_a_missing_point():
    prog = parse_program("POINT a = J(0, 0)\nPOINT b = J(1, 1)\n")
    with pytest.raises(ProgramEditError, match="already exists"):
        editing.with_point_renamed(prog, "a", "b")
    with pytest.raises(ProgramEditError, match="reserved word"):
        editing.with_point_renamed(prog, "a", "Lin")
    with pytest.raises(ProgramEditError, match=r"there is no point 'c' \(points: a, b\)"):
        editing.with_point_renamed(prog, "c", "d")


def test_delete_removes_exactly_the_point_line():
    prog = parse_program(CELL)
    new = editing.without_point(prog, "pick")
    removed, added = changed_lines(CELL, new)
    assert len(removed) == 1 and not added and "POINT pick" in removed[0]
    assert [f.code for f in parse_program(new).errors] == ["unknown-point"]  # LIN pick
    # the last line of a file without a final newline: the file still has none
    assert editing.without_point(parse_program("A\nPOINT p = J(0)"), "p") == "A"
    with pytest.raises(ProgramEditError, match="points: home, pick"):
        editing.without_point(prog, "nope")


@pytest.mark.parametrize("bad", ["", "1a", "a-b", "a b", "PTP", "j", "X", "In", "ä"])
def test_invalid_point_names_are_refused(bad):
    with pytest.raises(ProgramEditError):
        editing.with_point(parse_program(CELL), bad, [0] * 6)


# ---------------------------------------------------------------- atomic saves
def test_save_keeps_the_previous_version_as_bak(tmp_path):
    path = tmp_path / "cell.pnd"
    save_text_atomic(path, "v1\n")
    assert path.read_text() == "v1\n" and not (tmp_path / "cell.pnd.bak").exists()
    save_text_atomic(path, "v2\n")
    assert path.read_text() == "v2\n" and (tmp_path / "cell.pnd.bak").read_text() == "v1\n"
    save_text_atomic(path, "v3\n")
    assert (tmp_path / "cell.pnd.bak").read_text() == "v2\n"
    save_text_atomic(path, "v4\n", backup=False)
    assert (tmp_path / "cell.pnd.bak").read_text() == "v2\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cell.pnd", "cell.pnd.bak"]


@pytest.mark.parametrize("failing", ["replace", "fsync", "write"])
def test_a_failure_in_mid_save_leaves_the_original_intact(tmp_path, monkeypatch, failing):
    path = tmp_path / "cell.pnd"
    path.write_bytes(CELL.encode())
    new = editing.with_point(parse_program(CELL), "pick", [1, 2, 3, 4, 5, 6]) * 50  # a longer file
    calls = {"n": 0}

    def boom(*args, **kwargs):
        calls["n"] += 1
        raise OSError(28, "No space left on device")

    if failing == "replace":
        real = os.replace

        def replace(src, dst):
            if Path(dst) == path:  # the backup goes through, the program's rename fails
                boom()
            return real(src, dst)

        monkeypatch.setattr(os, "replace", replace)
    elif failing == "fsync":
        monkeypatch.setattr(os, "fsync", boom)
    else:
        real_fdopen = os.fdopen

        class HalfWriter:
            def __init__(self, f):
                self.f = f

            def write(self, data):
                self.f.write(data[: len(data) // 2])  # a partial write, then the disk fills
                boom()

            def __getattr__(self, name):
                return getattr(self.f, name)

            def __enter__(self):
                return self

            def __exit__(self, *exc):
                self.f.close()

        monkeypatch.setattr(os, "fdopen", lambda fd, mode: HalfWriter(real_fdopen(fd, mode)))
    with pytest.raises(OSError, match="No space left"):
        save_text_atomic(path, new)
    assert calls["n"] >= 1
    assert path.read_bytes() == CELL.encode()  # the original, complete
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert leftovers == []  # no half-written temporary files either


def test_save_keeps_the_file_mode_and_follows_symlinks(tmp_path):
    real = tmp_path / "real.pnd"
    real.write_text("a\n")
    os.chmod(real, 0o640)
    link = tmp_path / "link.pnd"
    link.symlink_to(real)
    save_text_atomic(link, "b\n")
    assert link.is_symlink() and real.read_text() == "b\n"
    assert (real.stat().st_mode & 0o777) == 0o640
    assert (tmp_path / "real.pnd.bak").read_text() == "a\n"


def test_a_new_file_gets_the_usual_permissions(tmp_path):
    umask = os.umask(0o022)
    try:
        save_text_atomic(tmp_path / "new.pnd", "x\n")
    finally:
        os.umask(umask)
    assert ((tmp_path / "new.pnd").stat().st_mode & 0o777) == 0o644  # not mkstemp's 0600


def test_teach_then_save_round_trip(tmp_path):
    path = tmp_path / "cell.pnd"
    path.write_bytes(CELL.replace("\n", "\r\n").encode())
    prog = load_program(path)
    save_text_atomic(path, editing.with_point(prog, "pick", [0, -90, 90, -90, -90, 0]))
    after = path.read_bytes()
    before = CELL.replace("\n", "\r\n").encode()
    assert after.count(b"\r\n") == before.count(b"\r\n") and b"\n" not in after.replace(
        b"\r\n", b""
    )
    assert (tmp_path / "cell.pnd.bak").read_bytes() == before
    assert load_program(path).points["pick"].position.values == (0, -90, 90, -90, -90, 0)
