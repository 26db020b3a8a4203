"""``pendant check`` reports what it reported before it was made faster (issue #15).

The JSON report (``pendant check --format json``) of every example program, every broken
program and the generated benchmark programs kept in ``tests/snapshots/check/`` (made by
``benchmarks/check_speed.py``: 100 and 20 instructions of PTP, LIN, CIRC and WAIT, and one with
every speed divided by ten), in normal mode and in T1, is compared with the one stored in
``tests/snapshots/check/reports.json``: the same programs, findings (code, severity, line,
column, time, message, data), cycle times, cells, clearances and notes. Numbers are compared
to 9 significant digits, so that a last-bit change of the kinematics does not count, while
any finding added, lost or moved does.

After a deliberate change of what ``pendant check`` reports, write the reference again::

    PENDANT_WRITE_REFERENCE=1 python -m pytest tests/test_check_reference.py

(``tests/test_bounds.py`` checks that a plan made without samples, as ``pendant check`` makes
it, finds what one with them finds.)
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SNAPSHOTS = ROOT / "tests" / "snapshots" / "check"
REFERENCE = SNAPSHOTS / "reports.json"
CORPUS = [
    *sorted((ROOT / "programs").glob("*.pnd")),
    *sorted((ROOT / "tests" / "broken").glob("*.pnd")),
    *sorted(SNAPSHOTS.glob("*.pnd")),
]
MODES = {"normal": [], "t1": ["--t1"]}
DIGITS = 9


def rounded(value):
    """`value` (a JSON document) with every float to :data:`DIGITS` significant digits."""
    if isinstance(value, float):
        return float(f"{value:.{DIGITS - 1}e}")
    if isinstance(value, dict):
        return {k: rounded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [rounded(v) for v in value]
    return value


def reports(extra: list[str]) -> dict:
    paths = [str(p.relative_to(ROOT)) for p in CORPUS]
    r = subprocess.run(
        [sys.executable, "-m", "pendant", "check", *paths, "--format", "json", "--jobs", "1"]
        + extra,
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
        timeout=600,
    )
    assert r.returncode in (0, 1, 2), r.stderr[-3000:]
    assert "Traceback" not in r.stderr, r.stderr[-3000:]
    return rounded(json.loads(r.stdout))


@pytest.fixture(scope="module")
def reference() -> dict:
    if os.environ.get("PENDANT_WRITE_REFERENCE"):
        REFERENCE.write_text(
            json.dumps({m: reports(a) for m, a in MODES.items()}, indent=1, sort_keys=True) + "\n"
        )
    return json.loads(REFERENCE.read_text())


@pytest.mark.parametrize("mode", MODES)
def test_the_reports_are_those_stored(mode, reference):
    got, want = reports(MODES[mode]), reference[mode]
    got_by_path = {p["path"]: p for p in got["programs"]}
    want_by_path = {p["path"]: p for p in want["programs"]}
    assert sorted(got_by_path) == sorted(want_by_path)
    for path, program in want_by_path.items():
        assert got_by_path[path] == program, path
    assert got == want  # and the document around them


def test_the_reference_covers_findings_and_clean_programs(reference):
    programs = reference["normal"]["programs"]
    assert len(programs) == len(CORPUS)
    codes = {f["code"] for p in programs for f in p["findings"]}
    assert len(codes) >= 25, codes
    bench = [p for p in programs if p["path"].startswith("tests/snapshots/check/")]
    assert len(bench) == 3 and all(p["ok"] for p in bench)
    assert sum(len(p["findings"]) for p in bench) == 3  # bench20's unused points
