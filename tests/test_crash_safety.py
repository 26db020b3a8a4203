"""Killing the process (SIGKILL) during repeated teach-and-save cycles never loses a program:
the file is always a complete old or new version, parseable, and the backup is there; the
temporaries a killed writer leaves are removed by the next save, so they never pile up."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

from pendant.language import load_program
from pendant.storage import save_text_atomic

TEACHER = r"""
import itertools, sys
from pendant.language import editing, load_program, parse_program
from pendant.storage import save_text_atomic
path = sys.argv[1]
for k in itertools.count():
    prog = load_program(path)
    # touch up one point and add a new one each cycle: the file grows and changes
    text = editing.with_point(prog, "p0", [k % 360, -90, 90, -90, -90, 0])
    text = editing.with_point(parse_program(text, path), f"q{k}", [k, 0, 0, 0, 0, 0])
    save_text_atomic(path, text)
    if k == 0:
        print("ready", flush=True)
"""

HEADER = "# taught by the crash test\nROBOT ur5\nPOINT p0 = J(0, -90, 90, -90, -90, 0)\nPTP p0\n"


def test_sigkill_during_teach_and_save_never_truncates(tmp_path):
    path = tmp_path / "cell.pnd"
    path.write_text(HEADER)
    rng = random.Random(1234)
    deadline = time.monotonic() + 20.0
    kills = 0
    while kills < 15 and time.monotonic() < deadline:
        child = subprocess.Popen(
            [sys.executable, "-c", TEACHER, str(path)],
            stdout=subprocess.PIPE,
            text=True,
        )
        try:
            assert child.stdout.readline().strip() == "ready"
            time.sleep(rng.uniform(0.0, 0.15))
        finally:
            os.kill(child.pid, signal.SIGKILL)
            child.wait(timeout=10)
        kills += 1
        # the file is complete: it parses, it still has the header, its points are whole
        text = path.read_text()
        assert text.startswith(HEADER.split("\n", maxsplit=1)[0]) and text.endswith("\n")
        prog = load_program(path)
        assert prog.ok, prog.errors
        assert "p0" in prog.points
        assert all(len(p.position.values) == 6 for p in prog.points.values())
        backup = Path(str(path) + ".bak")
        assert backup.exists()
        assert load_program(backup).ok
        # a kill between creating a temporary and renaming it may leave one, of the file
        # or of its backup, hidden and never named *.pnd; the killed writer's first save
        # removed those of the writers killed before it: they never pile up
        leftovers = [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
        assert len(leftovers) <= 2, leftovers
        assert all(n.startswith((".cell.pnd.", ".cell.pnd.bak.")) for n in leftovers), leftovers
    assert kills >= 5
    # the next save removes them: no stale temporary remains
    save_text_atomic(path, path.read_text() + "WAIT 0.1s\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cell.pnd", "cell.pnd.bak"]
    assert load_program(path).ok
