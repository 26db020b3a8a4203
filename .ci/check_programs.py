#!/usr/bin/env python3
"""Check every example program in programs/ headless, the way users check theirs in CI.

The rule: a program whose first line is ``# expect: CODE [CODE...]`` must fail
``pendant check`` with exactly those error codes (no more, no fewer); every other program
must check clean (exit 0: no error, warnings allowed).

One ``pendant check --format json`` call checks them all (in parallel, one process per
core); this script only compares. It prints one line per program and exits 1 on any
mismatch, 2 when pendant check itself could not run.

    python .ci/check_programs.py [FOLDER]      (default: programs/ next to .ci/)
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXPECT = re.compile(r"#\s*expect\s*:(.*)", re.IGNORECASE)


def expected_codes(path: Path) -> set[str] | None:
    """Codes listed on the first line (``# expect: ...``), or None when it has none."""
    with open(path, encoding="utf-8", errors="replace", newline="") as f:
        first = re.split(r"\r\n|\n|\r", f.read().lstrip("\ufeff"), maxsplit=1)[0]
    m = EXPECT.fullmatch(first.strip())
    return None if m is None else {c.lower() for c in re.split(r"[\s,]+", m.group(1)) if c}


def main(argv: list[str]) -> int:
    folder = Path(argv[0]) if argv else ROOT / "programs"
    paths = sorted(folder.glob("*.pnd"))
    if not paths:
        print(f"check_programs: no .pnd files in {folder}", file=sys.stderr)
        return 1
    cmd = [sys.executable, "-m", "pendant", "check", "--format", "json", *map(str, paths)]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=False)
    try:
        reports = {Path(r["path"]): r for r in json.loads(proc.stdout)["programs"]}
    except (ValueError, KeyError, TypeError):
        print(
            f"check_programs: pendant check failed (exit {proc.returncode}):\n"
            f"{proc.stderr}{proc.stdout}",
            file=sys.stderr,
        )
        return 2
    if proc.returncode not in (0, 1, 2):
        print(
            f"check_programs: pendant check exited {proc.returncode}:\n{proc.stderr}",
            file=sys.stderr,
        )
        return 2
    failures = 0
    width = max(len(str(p.relative_to(ROOT) if p.is_relative_to(ROOT) else p)) for p in paths)
    for path in paths:
        shown = str(path.relative_to(ROOT) if path.is_relative_to(ROOT) else path)
        report = reports.get(path)
        if report is None:
            print(f"FAIL {shown:{width}}  not in pendant check's report")
            failures += 1
            continue
        errors = sorted({f["code"] for f in report["findings"] if f["severity"] == "error"})
        warnings = sum(f["severity"] == "warning" for f in report["findings"])
        expected = expected_codes(path)
        if expected is None:
            ok = not errors and report["ok"]
            what = (
                f"clean ({warnings} warning(s))"
                if ok
                else f"must check clean, but: {' '.join(errors) or report.get('unusable')}"
            )
        else:
            ok = bool(expected) and set(errors) == expected
            what = (
                f"fails as expected: {' '.join(errors)}"
                if ok
                else f"expected {' '.join(sorted(expected)) or '(no codes listed)'}, got "
                f"{' '.join(errors) or 'no error'}"
            )
        failures += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {shown:{width}}  {what}")
    print(f"check_programs: {len(paths) - failures}/{len(paths)} programs as expected")
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
