"""Checking programs headless, as CI does: parse and plan every program completely and
report every finding as ``FILE:LINE:COL: severity: code: message``, as JSON or as JUnit XML
(:mod:`~pendant.check.reports`); the ``# expect:`` rule for programs that must fail
(:mod:`~pendant.check.expectations`); ``pendant check`` and ``pendant run --headless``
(:mod:`~pendant.check.commands`); the programs a command line's files and folders name, and
a CI shard's part of them (:mod:`~pendant.check.selection`); a progress line on a terminal
(:mod:`~pendant.check.progress`). Nothing here imports viser."""

from __future__ import annotations

from .commands import (
    DEFAULT_ROBOT,
    check_program,
    check_programs,
    load_robot,
    open_program,
    robot_spec_of,
    run_program,
)
from .expectations import expected_codes, meets_expectation
from .reports import (
    FORMATS,
    ProgramReport,
    exit_code,
    format_finding,
    format_json,
    format_junit,
    format_text,
)

__all__ = [
    "DEFAULT_ROBOT",
    "FORMATS",
    "load_robot",
    "ProgramReport",
    "check_program",
    "check_programs",
    "exit_code",
    "expected_codes",
    "format_finding",
    "format_json",
    "format_junit",
    "format_text",
    "meets_expectation",
    "open_program",
    "robot_spec_of",
    "run_program",
]
