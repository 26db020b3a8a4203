"""The ``# expect:`` rule: a program whose first line is ``# expect: CODE [CODE...]`` must
fail the check with exactly those error codes, no more and no fewer (an example of a
mistake, a regression test for a cell that must never be reached); every other program must
check clean."""

from __future__ import annotations

import re

from .reports import ProgramReport

__all__ = ["expected_codes", "meets_expectation"]

_EXPECT = re.compile(r"#\s*expect\s*:(?P<codes>.*)", re.IGNORECASE)


def expected_codes(text: str) -> frozenset[str] | None:
    """The error codes a program's first line says its check must report
    (``# expect: CODE [CODE...]``, separated by spaces or commas), or None when its first line
    is not such a comment (the program must then check clean)."""
    first = re.split(r"\r\n|\n|\r", text.lstrip("\ufeff"), maxsplit=1)[0]
    m = _EXPECT.fullmatch(first.strip())
    if m is None:
        return None
    return frozenset(c.lower() for c in re.split(r"[\s,]+", m.group("codes").strip()) if c)


def meets_expectation(report: ProgramReport, text: str) -> tuple[bool, str]:
    """Whether a checked program keeps the ``# expect:`` rule, and a one-line explanation:
    with an ``# expect:`` first line its error codes must be exactly those listed; without
    one it must check clean (no error, warnings allowed)."""
    expected = expected_codes(text)
    got = report.error_codes
    if expected is None:
        if report.ok:
            return True, "clean"
        return False, f"expected clean, got errors: {' '.join(sorted(got))}"
    if not expected:
        return False, "'# expect:' lists no codes"
    if got == expected:
        return True, f"fails as expected: {' '.join(sorted(got))}"
    missing, extra = sorted(expected - got), sorted(got - expected)
    parts = ([f"missing {' '.join(missing)}"] if missing else []) + (
        [f"unexpected {' '.join(extra)}"] if extra else []
    )
    return False, f"expected {' '.join(sorted(expected))}: {', '.join(parts)}"
