"""Checking programs headless, as CI does: parse, plan, and report every finding as
``FILE:LINE:COL: severity: code: message``, as JSON, or as JUnit XML.

A program whose first line is ``# expect: CODE [CODE...]`` is one that must fail the check
with exactly those error codes (:func:`expected_codes`, :func:`meets_expectation`): examples
that show a mistake, and the corpus of broken programs.

Nothing here imports viser.
"""

from __future__ import annotations

import json
import os
import re
import xml.etree.ElementTree as ET
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

from .errors import PendantError
from .findings import Finding

__all__ = [
    "ProgramReport",
    "check_program",
    "check_programs",
    "format_text",
    "format_json",
    "format_junit",
    "format_finding",
    "exit_code",
    "open_program",
    "robot_spec_of",
    "expected_codes",
    "meets_expectation",
    "DEFAULT_ROBOT",
]

DEFAULT_ROBOT = "ur5"
"""Robot used when neither the program (ROBOT) nor the command line (--robot) names one."""

EXIT_OK, EXIT_FINDINGS, EXIT_UNUSABLE = 0, 1, 2


@dataclass(frozen=True)
class ProgramReport:
    """What checking one program found."""

    path: str
    """The program file, as given."""
    robot: str | None
    """The robot it was checked for (name or path), or None when the file could not be read."""
    findings: tuple[Finding, ...] = ()
    """Every finding, sorted by line and column."""
    cycle_time_s: float | None = None
    """Duration of the whole program [s], or None when it could not be planned."""
    unusable: str | None = None
    """Why the program could not be checked at all (missing file, unknown robot, syntax),
    or None."""
    data: dict = field(default_factory=dict, compare=False)
    """Room for more details (unused by the formats)."""

    @property
    def ok(self) -> bool:
        return self.unusable is None and not any(f.severity == "error" for f in self.findings)

    @property
    def error_codes(self) -> frozenset[str]:
        """The codes of the error findings."""
        return frozenset(f.code for f in self.findings if f.severity == "error")


def robot_spec_of(program, robot_spec: str | None = None) -> str:
    """The robot a program is checked for: `robot_spec` (the command line's --robot) if
    given, else its ROBOT statement, else :data:`DEFAULT_ROBOT`. A relative URDF or folder
    path in ROBOT is taken relative to the program's folder when it exists there."""
    if robot_spec:
        return robot_spec
    if program.robot is None:
        return DEFAULT_ROBOT
    spec = program.robot.spec
    if program.path is not None and ("/" in spec or spec.lower().endswith((".urdf", ".toml"))):
        beside = program.path.parent / spec
        if not os.path.isabs(spec) and beside.exists():
            return str(beside)
    return spec


def open_program(path: str | os.PathLike, robot_spec: str | None = None):
    """Load the program at `path` and the robot it is for (see :func:`robot_spec_of`).

    Returns:
        (program, robot, None) when both are usable, or (program or None, None, report) with
        a report that says why not: a missing or non-UTF-8 file, a syntax error, an unknown
        robot (all 'unusable', exit code 2).
    """
    from .language import load_program
    from .robot import Robot

    p = str(path)
    try:
        program = load_program(path)
    except UnicodeDecodeError as exc:
        line, col = _position_of_byte(path, exc.start)
        f = Finding(
            "syntax",
            "error",
            f"the file is not UTF-8 text: byte "
            f"0x{exc.object[exc.start]:02x} cannot be decoded; save it as UTF-8",
            line=line,
            col=col,
        )
        return None, None, ProgramReport(p, robot_spec, (f,), unusable="not UTF-8")
    except OSError as exc:
        reason = exc.strerror or str(exc)
        f = Finding("syntax", "error", f"cannot read the program file: {reason}", line=1, col=1)
        return None, None, ProgramReport(p, robot_spec, (f,), unusable="unreadable")
    spec = robot_spec_of(program, robot_spec)
    try:
        robot = Robot.load(spec)
    except PendantError as exc:
        here = program.robot is not None and not robot_spec
        line, col = (program.robot.line, program.robot.col) if here else (1, 1)
        where = "ROBOT" if here else "--robot"
        f = Finding("unknown-robot", "error", f"{where} {spec}: {exc}", line=line, col=col)
        return (
            program,
            None,
            ProgramReport(
                p, spec, tuple(sorted([*program.errors, f], key=_key)), unusable="unknown robot"
            ),
        )
    if any(f.code == "syntax" for f in program.errors):
        return program, None, ProgramReport(p, spec, program.errors, unusable="syntax error")
    return program, robot, None


def check_program(
    path: str | os.PathLike, robot_spec: str | None = None, *, reduced_speed: bool = False
) -> ProgramReport:
    """Parse and plan the program at `path` completely, for `robot_spec` (overriding the
    program's ROBOT statement; default :data:`DEFAULT_ROBOT`). With `reduced_speed`, plan
    as in manual reduced-speed mode T1 (TCP at most 250 mm/s: faster motions are slowed and
    reported as 'tcp-speed' warnings). Never raises for bad input.

    Unusable input (a missing or non-UTF-8 file, a syntax error, an unknown robot) gives a
    report with `unusable` set; a program with other parse errors (units, arity, unknown
    points) is reported with those errors and not planned."""
    from .interpreter import plan_program
    from .motion import MotionOptions

    program, robot, unusable = open_program(path, robot_spec)
    if unusable is not None:
        return unusable
    plan = plan_program(program, robot, options=MotionOptions(reduced_speed=reduced_speed))
    planned = bool(plan.segments) or not program.statements
    return ProgramReport(
        str(path),
        robot_spec_of(program, robot_spec),
        plan.findings,
        cycle_time_s=plan.cycle_time if planned else None,
    )


def _position_of_byte(path, offset: int) -> tuple[int, int]:
    """Line and column (1-based, counting the valid characters before it) of byte `offset`."""
    with open(path, "rb") as f:
        head = f.read(offset).decode("utf-8", errors="replace")
    lines = re.split(r"\r\n|\n|\r", head)
    return len(lines), len(lines[-1]) + 1


def _key(f: Finding):
    return (f.line or 0, f.col or 0)


def _check_one(args):
    path, robot_spec, reduced_speed = args
    return check_program(path, robot_spec, reduced_speed=reduced_speed)


def check_programs(
    paths, robot_spec: str | None = None, *, jobs: int | None = None, reduced_speed: bool = False
) -> list[ProgramReport]:
    """Check several programs (see :func:`check_program`), in parallel processes when there
    are several: `jobs` of them (default: one per core). Reports come in the order of
    `paths`."""
    paths = [str(p) for p in paths]
    jobs = jobs or os.cpu_count() or 1
    if len(paths) <= 1 or jobs <= 1:
        return [check_program(p, robot_spec, reduced_speed=reduced_speed) for p in paths]
    with ProcessPoolExecutor(max_workers=min(jobs, len(paths))) as pool:
        return list(
            pool.map(_check_one, [(p, robot_spec, reduced_speed) for p in paths], chunksize=1)
        )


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
        status = f"unusable ({r.unusable})" if r.unusable else "ok" if r.ok else "failed"
        cycle = f", cycle time {r.cycle_time_s:.3f} s" if r.cycle_time_s is not None else ""
        robot = f" [robot {r.robot}]" if r.robot else ""
        out.append(f"{r.path}: {status}: {errors} error(s), {warnings} warning(s){cycle}{robot}")
    return "\n".join(out) + ("\n" if out else "")


def format_json(reports) -> str:
    doc = {
        "programs": [
            {
                "path": r.path,
                "ok": r.ok,
                "robot": r.robot,
                "cycle_time_s": None if r.cycle_time_s is None else round(r.cycle_time_s, 6),
                "unusable": r.unusable,
                "findings": [
                    {
                        "line": f.line,
                        "col": f.col,
                        "severity": f.severity,
                        "code": f.code,
                        "message": f.message,
                        **({"time_s": round(f.time, 6)} if f.time is not None else {}),
                    }
                    for f in r.findings
                ],
            }
            for r in reports
        ]
    }
    return json.dumps(doc, indent=2) + "\n"


def format_junit(reports) -> str:
    """JUnit XML: a test suite per program, a failing test case per error finding (warnings as
    passing cases with their message in system-out), a passing 'plan' case when clean."""
    suites = ET.Element("testsuites", name="pendant check")
    for r in reports:
        errors = [f for f in r.findings if f.severity == "error"]
        suite = ET.SubElement(
            suites,
            "testsuite",
            name=r.path,
            tests=str(max(1, len(r.findings))),
            failures=str(len(errors)),
            errors="0",
            time=f"{r.cycle_time_s or 0.0:.3f}",
        )
        if not r.findings:
            ET.SubElement(suite, "testcase", classname=r.path, name="plan")
        for f in r.findings:
            case = ET.SubElement(
                suite,
                "testcase",
                classname=r.path,
                name=f"line {f.line}:{f.col} {f.code}",
                file=r.path,
                line=str(f.line or 1),
            )
            text = format_finding(r.path, f)
            if f.severity == "error":
                failure = ET.SubElement(case, "failure", type=f.code, message=f.message)
                failure.text = text
            else:
                ET.SubElement(case, "system-out").text = text
    ET.indent(suites)
    return ET.tostring(suites, encoding="unicode", xml_declaration=True) + "\n"
