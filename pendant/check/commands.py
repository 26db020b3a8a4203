"""The headless commands, as CI runs them: ``pendant check`` (parse and plan programs
completely, report every finding) and ``pendant run --headless`` (execute a program on a
simulated clock, write its trajectory). Nothing here imports viser.
"""

from __future__ import annotations

import math
import os
import re
import sys
from typing import TextIO

import numpy as np

from ..errors import PendantError
from ..execution import Interpreter, plan_program
from ..findings import EXIT_FINDINGS, EXIT_OK, EXIT_UNUSABLE, Finding
from ..kinematics import Robot
from ..language import Program, load_program
from ..motion import MotionOptions
from .reports import ProgramReport, format_finding

__all__ = [
    "DEFAULT_ROBOT",
    "robot_spec_of",
    "open_program",
    "check_program",
    "check_programs",
    "run_program",
    "MAX_RATE",
]

DEFAULT_ROBOT = "ur5"
"""Robot used when neither the program (ROBOT) nor the command line (--robot) names one."""


def robot_spec_of(program: Program, robot_spec: str | None = None) -> str:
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
    program, robot, unusable = open_program(path, robot_spec)
    if unusable is not None:
        return unusable
    # statement by statement, each motion's samples dropped once checked: memory grows
    # with the program's text, not with its cycle time
    plan = plan_program(
        program, robot, options=MotionOptions(reduced_speed=reduced_speed), keep_samples=False
    )
    planned = bool(plan.segments) or not program.statements
    stopped = bool(plan.segments) and not plan.complete  # at a planning limit
    return ProgramReport(
        str(path),
        robot_spec_of(program, robot_spec),
        plan.findings,
        cycle_time_s=plan.cycle_time if planned and not stopped else None,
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
    # imported here: multiprocessing costs 20 ms of start-up, needless for one program
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=min(jobs, len(paths))) as pool:
        return list(
            pool.map(_check_one, [(p, robot_spec, reduced_speed) for p in paths], chunksize=1)
        )


# ---------------------------------------------------------------- pendant run --headless
MAX_RATE = 1000.0
"""Largest ``pendant run --rate`` [Hz]: 1 kHz, four times the 250 Hz control rate (finer
rows only interpolate between control periods)."""

PLOT_SAMPLES = 20_000
"""Most samples ``pendant run --plot`` draws (the figure is 990 pixels wide)."""


def run_program(
    path: str,
    robot_spec: str | None = None,
    *,
    csv_path: str | None = None,
    rate: float | None = None,
    plot_path: str | None = None,
    reduced_speed: bool = False,
    log: TextIO | None = None,
) -> int:
    """Execute the program at `path` from the robot's home on a simulated clock (the
    interpreter the web pendant drives), stopping before a statement with an error; write
    the samples as CSV (every control period, or at `rate` [Hz], at most :data:`MAX_RATE`;
    a WAIT gives the rows of its first and last sample) and a joint-velocity plot. Rows are
    written as they come. Findings and progress go to `log` (default stderr). Returns the
    exit status."""
    log = log or sys.stderr
    if rate is not None and not (0 < rate <= MAX_RATE):
        print(
            f"pendant run: error: --rate must be a positive number of Hz, at most "
            f"{MAX_RATE:g}, got {rate}",
            file=log,
        )
        return EXIT_UNUSABLE
    program, robot, unusable = open_program(path, robot_spec)
    if unusable is not None:
        for f in unusable.findings:
            print(format_finding(path, f), file=log)
        return EXIT_UNUSABLE
    it = Interpreter(robot, program, options=MotionOptions(reduced_speed=reduced_speed))

    def show(event):
        if event.kind == "finding" and event.finding is not None:
            print(format_finding(path, event.finding), file=log)
        elif event.kind == "error":
            where = f" before line {event.line}" if event.line is not None else ""
            print(f"pendant run: error: stopped{where}: the program has errors", file=log)
        elif event.kind in ("done", "stopped"):
            print(f"pendant run: {event.kind}: {event.message}", file=log)

    it.subscribe(show)
    plan = it.start()
    dt = 1.0 / rate if rate else it.options.dt
    rows = _CsvRows(csv_path, plan.robot) if csv_path else None
    failure = None
    try:
        if rows:
            rows.add(it.time, it.current_line or 0, it.q)
        while it.state in ("running", "stepping"):
            # a WAIT holds still: of its rows, only the first and the last are written
            seg = it.segment
            if seg is not None and seg.kind == "WAIT":
                # rows still to come inside it; the last is kept unless the end row follows
                inside = math.ceil((seg.duration - it.segment_time) / dt - 1e-9) - 1
                skip = inside if seg is plan.segments[-1] else inside - 1
                if skip >= 1:
                    it.advance(skip * dt)
            q = it.advance(dt)
            if rows:
                rows.add(it.time, it.current_line or 0, q)
        if rows:
            rows.close()
            print(f"pendant run: wrote {rows.count} samples to {csv_path}", file=log)
    except OSError as exc:
        failure = exc
        rows.discard()
    try:
        if failure is not None:
            raise failure
        if plot_path:
            from ..plots import plot_trajectory

            done = plan.sampled(PLOT_SAMPLES, until=it.time)
            if done is not None:
                plot_trajectory(
                    plan.robot,
                    done,
                    plot_path,
                    title=f"{program.name} on {robot.name}: joint velocities",
                )
                print(f"pendant run: wrote {plot_path}", file=log)
    except OSError as exc:
        print(
            f"pendant run: error: cannot write {exc.filename or 'the output'}: "
            f"{exc.strerror or exc}",
            file=log,
        )
        return EXIT_UNUSABLE
    return EXIT_OK if plan.ok and it.state == "done" else EXIT_FINDINGS


class _CsvRows:
    """t [s], line, joints [rad or m], TCP position [m]: one row per sample, written to
    `path` in blocks of :attr:`BLOCK` rows as they come (the TCP of a block by one batched
    forward kinematics), so that memory does not grow with the run. The file is opened at
    the first row; an OSError is raised by :meth:`add` or :meth:`close`."""

    BLOCK = 4096

    def __init__(self, path: str, robot: Robot):
        self.path = path
        self.robot = robot
        self.count = 0
        self._pending: list[tuple[float, int, np.ndarray]] = []
        self._file = None
        self._writer = None

    def add(self, t: float, line: int, q: np.ndarray) -> None:
        self._pending.append((t, line, q))
        self.count += 1
        if len(self._pending) >= self.BLOCK:
            self._flush()

    def _flush(self) -> None:
        if self._file is None:
            import csv

            self._file = open(self.path, "w", newline="", encoding="utf-8")  # noqa: SIM115
            self._writer = csv.writer(self._file)
            self._writer.writerow(["t", "line", *self.robot.joint_names, "tcp_x", "tcp_y", "tcp_z"])
        if not self._pending:
            return
        P = self.robot.fk_positions(np.array([r[2] for r in self._pending]))
        w = self._writer
        for (t, line, q), p in zip(self._pending, P, strict=True):
            w.writerow([f"{t:.6f}", line, *(f"{v:.9f}" for v in q), *(f"{v:.9f}" for v in p)])
        self._pending.clear()

    def close(self) -> None:
        """Write what is left and close the file."""
        try:
            self._flush()
        finally:
            self.discard()

    def discard(self) -> None:
        """Close the file (after an error), whatever is left unwritten."""
        f, self._file = self._file, None
        self._pending.clear()
        if f is not None:
            try:
                f.close()
            except OSError:
                pass
