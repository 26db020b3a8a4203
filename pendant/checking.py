"""Checking programs headless, as CI does: parse, plan, and report every finding as
``FILE:LINE:COL: severity: code: message``, as JSON, or as JUnit XML.

Nothing here imports viser.
"""

from __future__ import annotations

import json
import os
import xml.etree.ElementTree as ET
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from .errors import PendantError
from .findings import Finding

__all__ = ["ProgramReport", "check_program", "check_programs", "format_text", "format_json",
           "format_junit", "exit_code", "DEFAULT_ROBOT"]

DEFAULT_ROBOT = "ur5"
"""Robot used when neither the program (ROBOT) nor the command line (--robot) names one."""

EXIT_OK, EXIT_FINDINGS, EXIT_UNUSABLE = 0, 1, 2


@dataclass(frozen=True)
class ProgramReport:
    """What checking one program found."""

    path: str
    robot: str | None
    findings: tuple[Finding, ...] = ()
    cycle_time_s: float | None = None
    unusable: str | None = None
    """Why the program could not be checked at all (missing file, unknown robot, syntax),
    or None."""
    data: dict = field(default_factory=dict, compare=False)

    @property
    def ok(self) -> bool:
        return self.unusable is None and not any(f.severity == "error" for f in self.findings)


def check_program(path: str | os.PathLike, robot_spec: str | None = None) -> ProgramReport:
    """Parse and plan the program at `path` completely, for `robot_spec` (overriding the
    program's ROBOT statement; default :data:`DEFAULT_ROBOT`). Never raises for bad input."""
    from .interpreter import plan_program
    from .program import load_program
    from .robot import Robot

    p = str(path)
    try:
        program = load_program(path)
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        return ProgramReport(p, robot_spec, (Finding("syntax", "error", f"cannot read: {reason}",
                                                     line=1, col=1),), unusable="unreadable")
    spec = robot_spec or (program.robot[0] if program.robot else DEFAULT_ROBOT)
    syntax = [f for f in program.errors if f.code == "syntax"]
    try:
        robot = Robot.load(spec)
    except PendantError as exc:
        line, col = (program.robot[1], program.robot[2]) if program.robot and not robot_spec else (1, 1)
        f = Finding("unknown-robot", "error", str(exc), line=line, col=col)
        return ProgramReport(p, spec, tuple(sorted([*program.errors, f], key=_key)),
                             unusable="unknown robot")
    if syntax:
        return ProgramReport(p, spec, program.errors, unusable="syntax error")
    plan = plan_program(program, robot)
    return ProgramReport(p, spec, plan.findings, cycle_time_s=plan.cycle_time)


def _key(f: Finding):
    return (f.line or 0, f.col or 0)


def _check_one(args):
    return check_program(*args)


def check_programs(paths, robot_spec: str | None = None, *, jobs: int | None = None):
    """Check several programs, in parallel processes when there are several (one per core)."""
    paths = [str(p) for p in paths]
    jobs = jobs or os.cpu_count() or 1
    if len(paths) <= 1 or jobs <= 1:
        return [check_program(p, robot_spec) for p in paths]
    with ProcessPoolExecutor(max_workers=min(jobs, len(paths))) as pool:
        return list(pool.map(_check_one, [(p, robot_spec) for p in paths], chunksize=1))


def exit_code(reports) -> int:
    """0 when no error, 1 when any error finding, 2 when any program was unusable."""
    if any(r.unusable for r in reports):
        return EXIT_UNUSABLE
    if any(not r.ok for r in reports):
        return EXIT_FINDINGS
    return EXIT_OK


def format_finding(path: str, f: Finding) -> str:
    return f"{path}:{f.line or 1}:{f.col or 1}: {f.severity}: {f.code}: {f.message}"


def format_text(reports) -> str:
    out = []
    for r in reports:
        for f in r.findings:
            out.append(format_finding(r.path, f))
        errors = sum(f.severity == "error" for f in r.findings)
        warnings = sum(f.severity == "warning" for f in r.findings)
        status = (f"unusable ({r.unusable})" if r.unusable else "ok" if r.ok else "failed")
        cycle = f", cycle time {r.cycle_time_s:.3f} s" if r.cycle_time_s is not None else ""
        out.append(f"{r.path}: {status}: {errors} error(s), {warnings} warning(s){cycle} "
                   f"[robot {r.robot}]")
    return "\n".join(out) + ("\n" if out else "")


def format_json(reports) -> str:
    doc = {"programs": [
        {
            "path": r.path,
            "ok": r.ok,
            "robot": r.robot,
            "cycle_time_s": r.cycle_time_s,
            "unusable": r.unusable,
            "findings": [
                {"line": f.line, "col": f.col, "severity": f.severity, "code": f.code,
                 "message": f.message, **({"time_s": f.time} if f.time is not None else {})}
                for f in r.findings
            ],
        }
        for r in reports
    ]}
    return json.dumps(doc, indent=2) + "\n"


def format_junit(reports) -> str:
    """JUnit XML: a test suite per program, a failing test case per error finding (warnings as
    passing cases with their message in system-out), a passing 'plan' case when clean."""
    suites = ET.Element("testsuites", name="pendant check")
    for r in reports:
        errors = [f for f in r.findings if f.severity == "error"]
        suite = ET.SubElement(suites, "testsuite", name=r.path, tests=str(max(1, len(r.findings))),
                              failures=str(len(errors)), errors="0",
                              time=f"{r.cycle_time_s or 0.0:.3f}")
        if not r.findings:
            ET.SubElement(suite, "testcase", classname=r.path, name="plan")
        for f in r.findings:
            case = ET.SubElement(suite, "testcase", classname=r.path,
                                 name=f"line {f.line}:{f.col} {f.code}", file=r.path,
                                 line=str(f.line or 1))
            text = format_finding(r.path, f)
            if f.severity == "error":
                failure = ET.SubElement(case, "failure", type=f.code, message=f.message)
                failure.text = text
            else:
                ET.SubElement(case, "system-out").text = text
    ET.indent(suites)
    return ET.tostring(suites, encoding="unicode", xml_declaration=True) + "\n"
