"""Planning a program: every statement turned into a trajectory segment, every finding
collected, the cycle time known before anything moves.

Pure: :func:`plan_program` reads the program and the robot and returns a value. The
program's TOOL selects the TCP by :meth:`~pendant.kinematics.Robot.with_tool` (the robot
given is never changed), so any number of plans may be made at once on one robot.

Bounded: a segment is stored as what it is (a WAIT as two samples, a PTP as its endpoints
and profile, a LIN or CIRC as at most :data:`~pendant.motion.MAX_MOTION_SAMPLES` samples),
and planning stops at the :class:`PlanningLimits` (cycle time, inverse kinematics, PTP
checks, errors) with a finding, so that the memory and time of a plan grow with the
program's text, not with its cycle time.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..arm_configuration import Configuration
from ..errors import (
    CircleDegenerateError,
    PendantError,
    ResolveError,
    UnknownFrameError,
    UnreachableError,
)
from ..findings import Finding
from ..kinematics import Robot, Tool
from ..kinematics.configuration import configuration_of, solve_configuration
from ..language.syntax import Motion, PointDef, Program, Wait
from ..motion import (
    MotionOptions,
    MotionSummary,
    PtpTrajectory,
    Trajectory,
    circ_motion,
    lin_motion,
    ptp_trajectory,
)
from ..motion.checks import sample_kinematics
from ..motion.trajectory import SigmaOnRead
from ..units import MM, format_joint_value, pose_from_mm_deg
from ..workcell import CellSpec
from ..workcell.collision import CollisionModel
from ..workcell.file import load_cell
from .blending import BlendRecord, blend_motions, fly_by_plan
from .contact import SmallestClearance, cell_check
from .contact_motion import (
    CONTACT_DISTANCE,
    CONTACT_GOAL,
    ContactStop,
    Pressing,
    closest_to_probe,
    contact_cell_findings,
    guarded_stop,
    pressed_path,
    stiffness_of,
)
from .resolve import (
    resolve_position,
    stated_configuration,
    target_position,
    unreachable_in,
)

__all__ = [
    "Segment",
    "ProgramPlan",
    "PlanningLimits",
    "plan_program",
    "tool_of",
    "cell_of",
    "cell_path",
    "frame_problem",
    "STATEMENT_PLANNERS",
]

Statement = Motion | Wait
Stored = Trajectory | PtpTrajectory | MotionSummary
"""How a segment keeps its motion: samples, a PTP's profile, or (checked) a summary."""


@dataclass(frozen=True)
class PlanningLimits:
    """How much planning one program may take; the statement that would exceed a limit gets
    an error finding and planning stops there (the plan is then not :attr:`complete`).

    The numbers keep ``pendant check`` of any program up to 1 MB of text within a minute and
    500 MB on two cores, for every robot (inverse kinematics costs 7 us a sample in closed
    form, 80 us numerically), while every program that is meant to run is far inside them.
    """

    cycle_time: float = 86_400.0
    """Longest program [s] (24 h, WAITs included): code 'cycle-time'."""
    ik_samples: int = 300_000
    """Most inverse kinematics solutions: one per LIN or CIRC sample (20 min of Cartesian
    motion at the 4 ms control period), two per pose target of a motion: 'plan-limit'."""
    ptp_samples: int = 4_000_000
    """Most configurations at which PTP paths are checked for singularities (ten a radian of
    joint motion away from them, more near them; 4 us each; a TCP position for the T1 speed,
    1 us, counts a quarter): 'plan-limit'."""
    errors: int = 100
    """Planning stops after this many error findings (a target out of reach costs up to
    0.15 s of numeric inverse kinematics): 'plan-limit'."""

    def __post_init__(self):
        if not (
            self.cycle_time > 0 and self.ik_samples > 0 and self.ptp_samples > 0 and self.errors > 0
        ):
            raise ValueError(f"invalid planning limits {self}")


@dataclass(frozen=True)
class Segment:
    """One executable statement, planned."""

    line: int
    kind: str
    """'PTP', 'LIN', 'CIRC' or 'WAIT'."""
    motion: Stored
    """The statement's motion as stored: a :class:`~pendant.motion.Trajectory` (LIN, CIRC,
    a WAIT's two samples), a :class:`~pendant.motion.PtpTrajectory`, or a
    :class:`~pendant.motion.MotionSummary` (planned without samples); times from its own
    start, findings attributed to its line."""
    start_time: float
    """Time from the start of the program [s]."""

    @property
    def trajectory(self) -> Trajectory:
        """The samples of this statement, one per control period (a PTP is sampled now)."""
        if isinstance(self.motion, MotionSummary):
            raise ValueError(f"line {self.line}: planned without samples (keep_samples=False)")
        return self.motion.sampled()

    @property
    def findings(self) -> tuple[Finding, ...]:
        return self.motion.findings

    @property
    def ok(self) -> bool:
        return self.motion.ok

    @property
    def duration(self) -> float:
        """[s]"""
        return self.motion.duration

    @property
    def end_time(self) -> float:
        return self.start_time + self.motion.duration

    @property
    def q_end(self) -> np.ndarray:
        """(n,) joint values where it ends [rad or m]."""
        return self.motion.q_end

    def at(self, t: float) -> np.ndarray:
        """(n,) joint values at time `t` from the segment's start [s]."""
        return self.motion.at(t)


@dataclass(frozen=True)
class ProgramPlan:
    """A program planned for a robot: segments, every finding, cycle time."""

    program: Program
    robot: Robot
    """The robot the plan was made for, with the program's tool."""
    segments: tuple[Segment, ...]
    findings: tuple[Finding, ...]
    """Parse errors, resolution errors and motion findings, sorted by line."""
    q_start: np.ndarray
    """Configuration the plan starts from [rad or m]."""
    complete: bool = True
    """False when planning stopped at a :class:`PlanningLimits` limit (the segments end at
    the statement that reached it) or did not start (parse errors)."""
    cell: CellSpec | None = None
    """The program's work cell (its CELL statement's file, in SI), or None: without a CELL,
    or when the cell file has an error (then a 'cell' finding says so)."""
    contacts: tuple[ContactStop | Pressing, ...] = ()
    """The motions in contact, in order: where each UNTIL CONTACT stopped
    (:class:`~pendant.execution.contact_motion.ContactStop`) and the simulated force of
    each COMPLIANT motion (:class:`~pendant.execution.contact_motion.Pressing`)."""
    clearance: SmallestClearance | None = None
    """The smallest distance between a link or the tool and a cell object over the planned
    motions, within :data:`~pendant.workcell.collision.CLEARANCE_TOLERANCE`, at which
    motion (:mod:`pendant.execution.contact` says how it is sought), or None: without a
    cell, or no motion measured."""
    blends: tuple[BlendRecord, ...] = ()
    """The blends made, in order (:class:`~pendant.execution.blending.BlendRecord`: where,
    the zone used, the overlap, the largest distance from the target)."""
    exact_stop_cycle_time: float | None = None
    """What the program would take with every motion an exact stop [s] (its zones ignored),
    or None when it has no zone. The motions are the same; a blend saves its overlap."""

    @property
    def robot_name(self) -> str:
        return self.robot.name

    @property
    def ok(self) -> bool:
        """True when no finding is an error."""
        return not any(f.severity == "error" for f in self.findings)

    @property
    def cycle_time(self) -> float:
        """Duration of the whole program [s]."""
        return self.segments[-1].end_time if self.segments else 0.0

    @property
    def trajectory(self) -> Trajectory | None:
        """All segments one after the other, every sample (a PTP sampled at every control
        period: for display use :meth:`sampled`), or None when there are none."""
        if not self.segments:
            return None
        return Trajectory.concatenate([s.trajectory for s in self.segments])

    def sampled(self, max_samples: int, *, until: float | None = None) -> Trajectory | None:
        """The segments one after the other (up to program time `until` [s], as
        :meth:`Trajectory.until`) in about `max_samples` samples: every sample when they
        have no more; else each segment gets a share in proportion to its duration, and one
        whose share is under two samples is drawn as where it ends (at rest, or where its
        blend ends). None when there are none."""
        if not self.segments:
            return None
        segs = self.segments
        if sum(s.motion.sample_count for s in segs) <= max_samples:
            traj = Trajectory.concatenate([s.motion.sampled() for s in segs])
            return traj if until is None else traj.until(until)
        if until is not None:
            segs = segs[:1] + tuple(s for s in segs[1:] if s.start_time <= until + 1e-9)
        span = sum(s.duration for s in segs) or 1.0
        parts: list[Trajectory] = []
        ends: list[Segment] = []  # segments drawn by their ends, waiting to be drawn at once
        q_before = self.q_start
        for seg in segs:
            share = int(max_samples * seg.duration / span)
            if share < 2:
                ends.append(seg)
                continue
            if ends:
                parts.append(_rest_points(self.robot, q_before, ends, max_samples / span))
                ends = []
            parts.append(seg.motion.sampled(share))
            q_before = seg.q_end
        if ends:
            parts.append(_rest_points(self.robot, q_before, ends, max_samples / span))
        traj = Trajectory.concatenate(parts)
        return traj if until is None else traj.until(until)

    def segment_at(self, t: float) -> int:
        """Index of the segment playing at program time `t` [s]."""
        for i, s in enumerate(self.segments):
            if t < s.end_time:
                return i
        return len(self.segments) - 1


def _rest_points(robot: Robot, q_before: np.ndarray, segs: list[Segment], rate: float):
    """Segments drawn as the configurations they end in (after `q_before`), at their end
    times, at most `rate` [1/s] of them (evenly chosen, the last always), with all their
    findings: one batched forward kinematics for all of them."""
    t0 = segs[0].start_time
    findings = tuple(f.at(time_offset=s.start_time - t0) for s in segs for f in s.findings)
    most = max(1, int(rate * (segs[-1].end_time - t0)))
    if len(segs) > most:
        pick = np.unique(np.linspace(len(segs) - 1, 0, most).round().astype(int))
        segs = [segs[i] for i in pick]
    q = np.array([q_before, *(s.q_end for s in segs)], dtype=float)
    tcp, sigma = sample_kinematics(robot, q)
    zeros = np.zeros_like(q)
    return Trajectory(
        t=np.array([0.0, *(s.end_time - t0 for s in segs)]),
        q=q,
        qd=zeros,
        qdd=zeros.copy(),
        tcp=tcp,
        sigma_min=sigma,
        line=np.array([segs[0].line, *(s.line for s in segs)], dtype=int),
        findings=findings,
        segment_starts=tuple(range(len(segs))),
        kinds=tuple(s.kind for s in segs),
    )


def frame_problem(exc: UnknownFrameError, *, shown: int = 40) -> str:
    """What is wrong with the frame of `exc`, in words: why it cannot be the TCP, or that
    the robot has no such frame, with (the first `shown` of) the frames it has."""
    if exc.reason is not None:
        return exc.reason
    names = sorted(set(exc.available))
    more = f" and {len(names) - shown} more" if len(names) > shown else ""
    return f"the robot has no such frame; frames: {', '.join(names[:shown])}{more}"


def tool_of(program: Program, robot: Robot) -> tuple[Robot, Finding | None]:
    """The robot with the program's tool (its TOOL statement, or the robot's own TCP when it
    has none), or the robot unchanged and an 'unknown-frame' finding."""
    st = program.tool
    if st is None:
        return robot.with_tool(None), None
    tool = (
        Tool(st.frame) if st.offset is None else Tool(st.frame, pose_from_mm_deg(st.offset.values))
    )
    try:
        return robot.with_tool(tool), None
    except UnknownFrameError as exc:
        return robot, Finding(
            "unknown-frame",
            "error",
            f"TOOL {st.frame}: {frame_problem(exc)}",
            line=st.line,
            col=st.col,
        )


def cell_path(program: Program) -> Path | None:
    """The file of the program's CELL statement (a relative path taken relative to the
    program's folder, or to the working folder for a program not read from a file), or
    None without a CELL."""
    if program.cell is None:
        return None
    path = Path(program.cell.path)
    if program.path is not None and not path.is_absolute():
        path = program.path.parent / path
    return path


def cell_of(program: Program) -> tuple[CellSpec | None, list[Finding]]:
    """The program's work cell read from the file of its CELL statement (:func:`cell_path`),
    or None and the 'cell' errors that say why it cannot be used: one per problem of the
    cell file, at the CELL statement's line and column, each message starting with the cell
    file's own ``FILE:LINE:COL:``. (None and no findings without a CELL.)"""
    path = cell_path(program)
    if path is None:
        return None, []
    cell, problems = load_cell(path)
    st = program.cell
    findings = [
        Finding(
            "cell",
            "error",
            f"{path}:{f.line or 1}:{f.col or 1}: {f.message}",
            line=st.line,
            col=st.col,
            data={"cell_file": str(path), "cell_line": f.line, "cell_col": f.col},
        )
        for f in problems
    ]
    return cell, findings


def _collision_model(program: Program, robot: Robot, cell: CellSpec | None):
    """(the collision model of `robot` in `cell`, None) — (None, None) without a cell — or
    (None, a 'cell' error at the CELL line) when the cell cannot be built for this robot (a
    tool shape on a frame it does not have)."""
    if cell is None:
        return None, None
    try:
        return CollisionModel.for_cell(robot, cell), None
    except PendantError as exc:
        st = program.cell
        return None, Finding("cell", "error", str(exc), line=st.line, col=st.col)


_SAME_CLEARANCE = 1e-9
"""[m] A motion's smallest clearance no smaller than the program's so far by more than this
is the same (where a motion starts as the last ended, to rounding): the first line keeps it."""


def plan_program(
    program: Program,
    robot: Robot,
    *,
    q_start=None,
    options: MotionOptions | None = None,
    start_line: int | None = None,
    limits: PlanningLimits | None = None,
    keep_samples: bool = True,
    zones: bool = True,
) -> ProgramPlan:
    """Plan every statement of `program` for `robot`, from `q_start` (default: the robot's
    home), collecting every finding. Starting at `start_line` plans from the first executable
    statement on or after it (the first motion then approaches its target from `q_start`).

    The program's TOOL statement selects the TCP: the plan is made with
    ``robot.with_tool(...)`` (`robot` itself never changes). Its CELL statement's file is
    read (:func:`cell_of`; the plan's :attr:`ProgramPlan.cell`): a cell file with an error is
    a 'cell' finding, and the program is not planned. X positions are solved by IK
    nearest the configuration before the motion. After a statement with an error, planning
    goes on from the configuration that statement was meant to reach, so that one bad line
    does not hide the findings of the others. A statement that cannot be planned at all (an
    unreachable or invalid target) still gets a segment: one sample at rest, carrying its
    error, so that execution stops there. So does the statement at which planning reaches
    one of the `limits` (default :class:`PlanningLimits`); planning stops there.

    A LIN with ``UNTIL CONTACT`` or ``COMPLIANT force=...`` moves in contact with the cell
    (:mod:`~pendant.execution.contact_motion`): the plan's :attr:`ProgramPlan.contacts`
    say where each guarded move stopped (the next statement starts there) and what force
    each compliant one pressed with.

    Every POINT is checked first, where it is written, whether a motion uses it or not:
    the number of values, a J(...) point's joint limits, an X(...) point's reach (inverse
    kinematics nearest `q_start`); one no motion uses is an 'unused-point' warning. A
    motion to a point with such an error fails with that same finding, reported once.

    A motion with ``zone=`` flies by its target into the next motion
    (:mod:`~pendant.execution.blending`: the rules, 'zone-reduced' and 'blend-dropped';
    :mod:`~pendant.motion.blend`: the mathematics): every statement is planned to an exact
    stop first, then the motions are re-cut around their blends, the blended samples checked
    like every other (and swept through the cell), and the segments' start times follow the
    blends; :attr:`ProgramPlan.exact_stop_cycle_time` is the time without them.

    A program with parse errors (or a TOOL the robot does not have) is not planned: the plan
    has no segments and its findings are those errors.

    Args:
        keep_samples: False keeps of each segment only its duration, end and findings
            (:class:`~pendant.motion.MotionSummary`): what ``pendant check`` needs, in
            memory that does not grow with the motion; such a plan cannot be played.
        zones: False: every motion an exact stop (its ``zone=`` is not flown by: Step mode).
    """
    opt = options or MotionOptions()
    findings: list[Finding] = list(program.errors)
    q = robot.home.copy() if q_start is None else robot.check_q(q_start, "q_start").copy()
    q0 = q.copy()
    robot, tool_error = tool_of(program, robot)
    if tool_error is not None:
        findings.append(tool_error)
    cell, cell_errors = cell_of(program) if program.ok else (None, [])
    findings += cell_errors
    if any(f.severity == "error" for f in findings):
        # parse errors: the statements we have may not be what the author meant; a wrong
        # TOOL: every pose would be off; a broken cell: nothing could be checked against it
        return ProgramPlan(program, robot, (), tuple(_sorted(findings)), q0, complete=False)
    collision_model, model_error = _collision_model(program, robot, cell)
    if model_error is not None:
        findings.append(model_error)
        return ProgramPlan(
            program, robot, (), tuple(_sorted(findings)), q0, complete=False, cell=cell
        )
    budget = _Budget(limits or PlanningLimits(), collision=collision_model, cell=cell)
    segments: list[Segment] = []
    contacts: list[ContactStop | Pressing] = []
    try:
        point_findings, bad_points = _check_points(robot, program, q, budget)
    except _LimitReached as exc:
        findings.append(exc.finding)
        return ProgramPlan(
            program, robot, (), tuple(_sorted(findings)), q0, complete=False, cell=cell
        )
    findings += point_findings
    reported = set(point_findings)
    complete = True
    clearance = None
    statements = [st for st in program.statements if start_line is None or st.line >= start_line]
    fly = fly_by_plan(statements, zones=zones)
    findings += fly.findings
    deferred: dict[int, tuple | None] = {}
    """Statements that blend: their cell check waits for their blended samples (index ->
    the contact the statement before ended in)."""
    for index, st in enumerate(statements):
        try:
            budget.check_errors(st)
            bad = _bad_target(st, bad_points)
            if bad is not None:
                # reported once, at the point's POINT line; the motion cannot run
                raise ResolveError(bad)
            planner = _plan_contact if _in_contact(st) else STATEMENT_PLANNERS[_kind(st)]
            # samples are kept, swept through the cell or blended; else only the summary is
            budget.samples = keep_samples or collision_model is not None or fly.blended(index)
            seg, q = planner(robot, program, st, q, opt, budget)
            budget.check_time(st, seg.duration)
        except ResolveError as exc:
            seg = _failed(robot, q, st, exc.finding)
        except _LimitReached as exc:
            seg, complete = _failed(robot, q, st, exc.finding), False
        if collision_model is not None and fly.blended(index) and seg.ok:
            deferred[index] = budget.after_contact
        elif collision_model is not None:
            seg, clearance = _checked_in_cell(
                robot,
                collision_model,
                cell,
                st,
                seg,
                clearance,
                budget.touching if isinstance(budget.contact, Pressing) else None,
                budget.touching,
                budget.after_contact,
            )
        if budget.contact is not None:
            contacts.append(replace(budget.contact, start_time=budget.time))
        if budget.touching is not None or _kind(st) != "WAIT":
            budget.after_contact = budget.touching  # a WAIT stays where it is: still close
        budget.contact = budget.touching = None
        new = [f for f in seg.findings if f not in reported]
        findings += new
        budget.errors += sum(f.severity == "error" for f in new)
        blends_here = fly.blended(index) and seg.ok
        stored = seg if keep_samples or blends_here else seg.summary()
        segments.append(Segment(st.line, _kind(st), stored, budget.time))
        budget.time += seg.duration
        if not complete:
            break
    zoned = any(isinstance(st, Motion) and st.zone is not None for st in statements)
    exact_stop = budget.time if zoned else None
    blends = []
    if any(fly.ends):
        segments, clearance, blends = _fly_by(
            robot,
            statements[: len(segments)],
            segments,
            fly,
            opt,
            findings,
            deferred,
            collision_model,
            cell,
            clearance,
            keep_samples,
        )
    return ProgramPlan(
        program,
        robot,
        tuple(segments),
        tuple(_sorted(findings)),
        q0,
        complete=complete,
        cell=cell,
        contacts=tuple(contacts),
        clearance=clearance,
        blends=tuple(blends),
        exact_stop_cycle_time=exact_stop,
    )


def _checked_in_cell(
    robot, model, cell, st, seg, clearance, pressing, touching, after_contact
) -> tuple:
    """`seg` with its 'collision' and 'clearance' findings, and the program's smallest
    clearance so far with it."""
    known = clearance.distance if clearance is not None else float("inf")
    found, closest = _cell_check(
        robot,
        model,
        cell,
        seg,
        known,
        pressing=pressing,
        touching=touching,
        after_contact=after_contact,
    )
    found = [f.at(line=st.line, col=st.col) for f in found]
    if found:
        seg = seg.with_findings(found)
    if closest is not None and closest.distance < known - _SAME_CLEARANCE:
        clearance = replace(closest, line=st.line, col=st.col)  # the first of equals
    return seg, clearance


def _fly_by(
    robot,
    statements,
    segments,
    fly,
    opt,
    findings,
    deferred,
    model,
    cell,
    clearance,
    keep_samples,
):
    """The segments re-cut around their blends (:func:`~.blending.blend_motions`), the
    blended ones checked in the cell, start times from the blends; findings extended."""
    motions = [s.motion for s in segments]
    # without samples kept nor a cell to sweep them through, a PTP is sampled only at its
    # blends
    motions, _, records = blend_motions(
        robot, statements, motions, fly, opt, samples=keep_samples or model is not None
    )
    out, start = [], 0.0
    old, new = set(), []
    for i, (seg, blended) in enumerate(zip(segments, motions, strict=True)):
        motion = blended
        if i in deferred:
            motion, clearance = _checked_in_cell(
                robot, model, cell, statements[i], motion, clearance, None, None, deferred[i]
            )
        if motion is not seg.motion:  # its findings replace those planned to an exact stop
            old.update(seg.motion.findings)
            new += motion.findings
        if not keep_samples:
            motion = motion.summary()
        out.append(replace(seg, motion=motion, start_time=start))
        start += motion.duration
    findings[:] = [f for f in findings if f not in old] + new
    return out, clearance, records


def _check_points(
    robot: Robot, program: Program, q: np.ndarray, budget: _Budget
) -> tuple[list[Finding], dict[str, Finding]]:
    """Every POINT checked where it is written, whether a motion uses it or not: the number
    of values, the joint limits of a J(...) point, the reach of an X(...) point (inverse
    kinematics nearest `q`, the configuration the plan starts from); a point no motion
    names is an 'unused-point' warning. Returns the findings and, by point name, the error
    that makes a point unusable (its motions fail with it, without repeating it)."""
    used = {t.name for st in program.statements if isinstance(st, Motion) for t in st.targets}
    findings: list[Finding] = []
    bad: dict[str, Finding] = {}
    for name, point in program.points.items():
        if name not in used:
            findings.append(
                Finding(
                    "unused-point",
                    "warning",
                    f"point {name} is defined but no motion uses it (checked all the same)",
                    line=point.line,
                    col=point.col,
                )
            )
        error = _point_error(robot, program, point, q, budget)
        if error is not None:
            findings.append(error)
            bad[name] = error
            budget.errors += 1
    return findings, bad


def _point_error(
    robot: Robot, program: Program, point: PointDef, q: np.ndarray, budget: _Budget
) -> Finding | None:
    pos = point.position
    try:
        kind, value = _resolved(robot, program, pos, q, budget)
        config = stated_configuration(robot, pos) if kind == "X" else None
    except ResolveError as exc:
        f = exc.finding
        return replace(f, message=f"point {point.name}: {f.message}")
    if kind == "J":
        return None
    if budget.errors >= budget.limits.errors:
        return None  # the plan stops at its first statement anyway: no more IK spent here
    try:
        robot.check_reach(value)
        solved = _ik(robot, value, q, point, budget, f"point {point.name}", config)
    except UnreachableError as exc:
        solved = exc
    if solved is None:
        return Finding(
            "unreachable",
            "error",
            f"point {point.name}: {unreachable_in(robot, value, config)}",
            line=pos.line,
            col=pos.configuration_col,
        )
    if not isinstance(solved, UnreachableError):
        return None
    return Finding(
        "unreachable",
        "error",
        f"point {point.name} is out of reach: {solved}",
        line=pos.line,
        col=pos.col,
    )


def _bad_target(st, bad_points: dict[str, Finding]) -> Finding | None:
    if not bad_points or not isinstance(st, Motion):
        return None
    return next((bad_points[t.name] for t in st.targets if t.name in bad_points), None)


_MEMO_ENTRIES = 1024  # motions remembered by one plan
_MEMO_SAMPLES = 20_000  # ... and their samples at most (LIN and CIRC: 80 s of motion)


class _LimitReached(Exception):
    """Planning reached one of its limits at a statement (carries the finding)."""

    def __init__(self, finding: Finding):
        self.finding = finding


@dataclass
class _Budget:
    """What one plan has used of its :class:`PlanningLimits`."""

    limits: PlanningLimits
    time: float = 0.0
    """Program time planned before the current statement [s]."""
    ik: int = 0
    ptp: int = 0
    errors: int = 0
    memo: dict = field(default_factory=dict)
    """Motions and IK solutions already planned in this plan, by everything they depend on:
    a program repeats its moves (a cycle written out, PTP a / PTP b), and the same inputs
    give the same motion. Hits cost no budget: they do no work. Each entry is (value, its
    samples); the least recently used go first when the memo is full."""
    memo_samples: int = 0
    collision: CollisionModel | None = None
    """The robot in the program's cell, or None without one."""
    cell: CellSpec | None = None
    contact: ContactStop | Pressing | None = None
    """What the statement being planned found in contact (UNTIL CONTACT, COMPLIANT)."""
    touching: tuple[str, str] | None = None
    """(probe, object) the statement being planned ends touching or pressing on (a
    COMPLIANT statement's, with its :class:`Pressing` in `contact`: not a collision in it)."""
    after_contact: tuple[str, str] | None = None
    """(probe, object) the statement before ended touching (the next starts close to it)."""
    samples: bool = True
    """Whether the samples of the statement being planned are used once it is planned (kept
    in the plan, swept through the cell, blended); False: only its summary is (a WAIT is then
    made as its summary, without samples, and a LIN or CIRC is only checked, kept and
    remembered as its summary: :meth:`~pendant.motion.CartesianMotion.summary`, the same
    findings in memory that does not grow with its duration)."""
    resolved: dict = field(default_factory=dict)
    """Written positions in SI that do not depend on where the arm is (J, and X but the
    three-value X of an arm without orientation), by the position's id: a program names its
    points again and again."""
    poses: dict = field(default_factory=dict)
    """T_base_tcp of taught joint values, by their bytes (a LIN or CIRC to a J point)."""

    def recall(self, key):
        entry = self.memo.pop(key, None)
        if entry is None:
            return None
        self.memo[key] = entry  # the most recently used last
        return entry[0]

    def remember(self, key, value, samples: int = 0):
        if samples > _MEMO_SAMPLES:
            return value
        memo = self.memo
        while memo and (len(memo) >= _MEMO_ENTRIES or self.memo_samples + samples > _MEMO_SAMPLES):
            self.memo_samples -= memo.pop(next(iter(memo)))[1]
        memo[key] = (value, samples)
        self.memo_samples += samples
        return value

    def check_time(self, st: Statement, duration: float) -> None:
        limit = self.limits.cycle_time
        if self.time + duration > limit:
            raise _LimitReached(
                Finding(
                    "cycle-time",
                    "error",
                    f"{_kind(st)} would end the program at {_hours(self.time + duration)}, over "
                    f"the longest cycle time planned, {_hours(limit)}: planning stops here",
                    line=st.line,
                    col=st.col,
                    time=0.0,
                    data={"end": self.time + duration, "limit": limit},
                )
            )

    def use_ik(self, st: Statement, samples: int, what: str) -> None:
        limit = self.limits.ik_samples
        if self.ik + samples > limit:
            raise _LimitReached(
                _plan_limit(
                    st,
                    f"{what} needs {samples} inverse kinematics solutions, and {self.ik} came "
                    f"before it: a program may have {limit} (LIN and CIRC samples, two per "
                    "pose target): planning stops here; split the program",
                )
            )
        self.ik += samples

    def check_ptp(self, st: Statement) -> None:
        limit = self.limits.ptp_samples
        if self.ptp >= limit:
            raise _LimitReached(
                _plan_limit(
                    st,
                    f"the PTP paths before this line were checked at {self.ptp} configurations, "
                    f"the most a program may have ({limit}): planning stops here; split the "
                    "program",
                )
            )

    def check_errors(self, st: Statement) -> None:
        if self.errors >= self.limits.errors:
            raise _LimitReached(
                _plan_limit(
                    st,
                    f"planning stopped after {self.errors} errors before this line: fix "
                    "those first",
                )
            )


def _resolved(robot: Robot, program: Program, pos, q: np.ndarray, budget: _Budget):
    """:func:`~.resolve.resolve_position` of `pos` near `q`, once per plan for a position
    whose value does not depend on `q` (a copy each time: the caller may keep it)."""
    known = budget.resolved.get(id(pos))
    if known is not None:
        return known[0], known[1].copy()
    kind, value = resolve_position(robot, program, pos, q)
    if kind == "J" or robot.full_pose or len(pos.values) != 3:
        budget.resolved[id(pos)] = (kind, value.copy())
    return kind, value


def _pose_of(robot: Robot, q: np.ndarray, budget: _Budget) -> np.ndarray:
    """``robot.fk(q)``, once per plan for the same joint values (a copy each time)."""
    key = q.tobytes()
    T = budget.poses.get(key)
    if T is None:
        T = budget.poses[key] = robot.fk(q)
    return T.copy()


def _plan_limit(st: Statement, message: str) -> Finding:
    return Finding("plan-limit", "error", message, line=st.line, col=st.col, time=0.0)


def _hours(seconds: float) -> str:
    """'86400.216 s (24.0 h)'."""
    return f"{seconds:.3f} s" + (f" ({seconds / 3600:.1f} h)" if seconds >= 3600 else "")


# ---------------------------------------------------------------- one planner per statement
def _kind(st: Statement) -> str:
    return st.kind if isinstance(st, Motion) else "WAIT"


def _plan_wait(
    robot: Robot, program: Program, st: Wait, q, opt, budget
) -> tuple[Stored, np.ndarray]:
    if not budget.samples:  # what the summary of its two samples would be
        duration = st.seconds if st.seconds > 0 else 0.0
        return MotionSummary(duration, q.copy(), (), ("WAIT",)), q
    return _still(robot, q, st.seconds).with_line(st.line), q


def _plan_ptp(robot: Robot, program: Program, st: Motion, q, opt, budget):
    line, col = st.line, st.col
    pos = target_position(program, st.targets[0])
    kind, value = _resolved(robot, program, pos, q, budget)
    if kind == "X":
        config = stated_configuration(robot, pos)
        solved = _ik(robot, value, q, st, budget, "the PTP target", config)
        if solved is None:
            raise ResolveError(
                Finding(
                    "unreachable",
                    "error",
                    f"PTP target out of reach: {unreachable_in(robot, value, config)}",
                    line=line,
                    col=pos.configuration_col if st.targets[0].position else st.targets[0].col,
                )
            )
        if isinstance(solved, UnreachableError):
            raise ResolveError(
                Finding(
                    "unreachable",
                    "error",
                    f"PTP target out of reach: {solved}",
                    line=line,
                    col=st.targets[0].col,
                )
            )
        value = solved
    v, a = st.param("v"), st.param("a")
    key = ("PTP", q.tobytes(), value.tobytes(), v, a)
    ptp = budget.recall(key)
    if ptp is None:
        budget.check_ptp(st)
        ptp = ptp_trajectory(robot, q, value, velocity=v, acceleration=a, options=opt)
        budget.ptp += ptp.checked_samples
        budget.remember(key, ptp)
    return _at(ptp, line, col), value


def _ik(robot: Robot, T: np.ndarray, q: np.ndarray, st, budget, what: str, config=None):
    """The IK solution nearest `q` for pose `T`, or the UnreachableError (remembered). With
    a stated `config` (:class:`~pendant.arm_configuration.Configuration`): the solution on
    its branch and turns, other turns nearest `q`, or None where it does not reach `T`."""
    key = ("IK", T.tobytes(), q.tobytes(), config)
    solved = budget.recall(key)
    if solved is None:
        if config is not None:
            budget.use_ik(st, 8, what)  # every branch of the pose
            solved = solve_configuration(robot, T, config, q)
            budget.remember(key, _NOT_IN_CONFIGURATION if solved is None else solved)
            return solved
        budget.use_ik(st, 2, what)
        try:
            solved = robot.ik(T, q)
        except UnreachableError as exc:
            solved = exc
        budget.remember(key, solved)
    return None if solved is _NOT_IN_CONFIGURATION else solved


_NOT_IN_CONFIGURATION = object()
"""Remembered for a pose its stated configuration does not reach."""


def _plan_path(robot: Robot, program: Program, st: Motion, q, opt, budget):
    """LIN and CIRC: the TCP on a path through targets given as poses or taught joints."""
    line, col = st.line, st.col
    targets = [
        _resolved(robot, program, target_position(program, t), q, budget) for t in st.targets
    ]
    end_pos = target_position(program, st.targets[-1])
    config = stated_configuration(robot, end_pos) if targets[-1][0] == "X" else None
    for written, (kind, value) in zip(st.targets, targets, strict=True):
        if kind == "X":
            stated_configuration(robot, target_position(program, written))  # known words
            # a pose the arm cannot get near: no path to sample (1e200 m would not fit)
            try:
                robot.check_reach(value)
            except UnreachableError as exc:
                raise ResolveError(
                    Finding(
                        "unreachable",
                        "error",
                        f"{st.kind} target out of reach: {exc}",
                        line=line,
                        col=written.col,
                    )
                ) from None
    poses = [_pose_of(robot, v, budget) if k == "J" else v for k, v in targets]
    angle = st.params["angle"].value if "angle" in st.params else None
    v, a = st.param("v"), st.param("a")
    samples = budget.samples
    key = (st.kind, samples, q.tobytes(), *(p.tobytes() for p in poses), v, a, angle)
    traj = budget.recall(key)
    if traj is None:
        try:
            if st.kind == "LIN":
                motion = lin_motion(robot, q, poses[0], speed=v, acceleration=a, options=opt)
            else:
                motion = circ_motion(
                    robot,
                    q,
                    poses[0],
                    poses[1],
                    speed=v,
                    acceleration=a,
                    angle=angle,
                    options=opt,
                )
        except CircleDegenerateError as exc:
            raise ResolveError(
                Finding("circle-degenerate", "error", str(exc), line=line, col=st.targets[0].col)
            ) from None
        # the cheap limits first: the duration and the samples are known before any IK
        budget.check_time(st, motion.duration)
        budget.use_ik(st, motion.sample_count, st.kind)
        if samples:
            traj = motion.trajectory()
            budget.remember(key, traj, len(traj))
        else:  # checked chunk by chunk, its samples dropped as it goes
            traj = budget.remember(key, motion.summary())
    traj = _at(traj, line, col)
    end_kind, end_value = targets[-1]
    solved_any = _has_samples(traj)
    q_next = traj.q_end if solved_any else q
    if traj.ok and end_kind == "J" and st.params.get("angle") is None:
        changed = _taught_joints_mismatch(robot, st, q_next, end_value, traj.duration)
        if changed is not None:
            traj = traj.with_findings((changed,))
    cut_short = any(f.code in ("unreachable", "joint-limit") for f in traj.errors)
    if config is not None and solved_any and not cut_short:
        col = end_pos.configuration_col if st.targets[-1].position else st.targets[-1].col
        mismatch = _configuration_mismatch(robot, st, q_next, config, traj.duration, col)
        if mismatch is not None:
            traj = traj.with_findings((mismatch,))
    if cut_short or not solved_any:
        # the path stops before its end: carry on from where it was meant to end (a path
        # that is complete but too fast or near a singularity does end there)
        if end_kind == "J":
            q_next = end_value
        else:
            try:
                solved = _ik(robot, end_value, q, st, budget, "the target")
            except PendantError:
                solved = None
            if solved is None or isinstance(solved, PendantError):
                solved = traj.q_end if solved_any else q
            q_next = solved
    return traj, q_next


STATEMENT_PLANNERS: dict[str, Callable] = {
    "WAIT": _plan_wait,
    "PTP": _plan_ptp,
    "LIN": _plan_path,
    "CIRC": _plan_path,
}
"""Statement kind -> its planner: (robot, program, statement, q, options, budget) ->
(motion attributed to the line, configuration to continue from). The budget counts what
the plan has used of its :class:`PlanningLimits`."""


# ---------------------------------------------------------------- motion in contact
def _in_contact(st: Statement) -> bool:
    return isinstance(st, Motion) and st.contact is not None


def _plan_contact(robot: Robot, program: Program, st: Motion, q, opt, budget):
    """A LIN ... UNTIL CONTACT or LIN ... COMPLIANT force=F in the program's cell
    (:mod:`~pendant.execution.contact_motion`): the LIN planned to its target, then stopped
    where the tool first touches the cell, or pressed on the surface it slides along."""
    contact = st.contact
    model, cell = budget.collision, budget.cell
    if model is None:
        raise ResolveError(
            Finding(
                "contact-cell",
                "error",
                f"LIN ... {contact.kind} moves in contact with the work cell, and this program "
                "has none: give it a CELL file (CELL cell.toml) with the objects the tool is "
                "to touch",
                line=st.line,
                col=contact.col,
            )
        )
    traj, q_next = _plan_path(robot, program, st, q, opt, budget)
    if not len(traj) or not traj.ok:
        return traj, q_next  # the LIN itself cannot run: nothing to touch along it
    if contact.kind == "UNTIL CONTACT":
        return _plan_guarded(robot, st, traj, q_next, opt, budget)
    d, pair = closest_to_probe(model, robot, cell, traj.q[0])
    if pair is None:
        raise ResolveError(
            Finding(
                "contact-cell",
                "error",
                "COMPLIANT presses the tool on a cell object, and the cell has none",
                line=st.line,
                col=contact.col,
            )
        )
    stiffness = stiffness_of(cell, pair[1])
    if stiffness is None:
        where = f"{cell.path}" if cell.path is not None else "the cell file"
        obj = next(o for o in cell.objects if o.name == pair[1])
        at = f", the [[object]] on line {obj.line}" if obj.line is not None else ""
        raise ResolveError(
            Finding(
                "contact-cell",
                "error",
                f"COMPLIANT presses {pair[0]} on {pair[1]}, and {where} gives {pair[1]} no "
                f"stiffness: add stiffness = ... (N/mm) to its table{at}",
                line=st.line,
                col=contact.col,
                data={"object": pair[1], "cell_file": str(cell.path)},
            )
        )
    pressed, record = pressed_path(
        model,
        robot,
        traj,
        pair,
        contact.force,
        stiffness,
        line=st.line,
        col=contact.col,
        max_force=next(o.max_force for o in cell.objects if o.name == pair[1]),
    )
    budget.use_ik(st, len(pressed), "COMPLIANT")
    pressed = _at(pressed, st.line, st.col)
    budget.contact, budget.touching = record, pair
    return pressed, (pressed.q[-1].copy() if pressed.ok else q_next)


def _plan_guarded(robot: Robot, st: Motion, traj: Trajectory, q_next, opt, budget):
    """UNTIL CONTACT: the LIN `traj` stopped where the probe first touches the cell, as the
    LIN from its start to that pose (it decelerates to rest there); or `traj` with a
    'no-contact' warning."""
    model, cell = budget.collision, budget.cell
    hit = guarded_stop(model, robot, cell, traj)
    if hit is None:
        d, pair = closest_to_probe(model, robot, cell, traj.q[-1])
        near = (
            f" ({pair[0]} ends {d / MM:.1f} mm from {pair[1]}, the nearest object)"
            if pair is not None
            else ""
        )
        return traj.with_findings(
            (
                Finding(
                    "no-contact",
                    "warning",
                    f"LIN ... UNTIL CONTACT reaches its target without touching the cell{near}: "
                    "the program goes on from the target; move the target beyond the surface",
                    line=st.line,
                    col=st.contact.col,
                    time=traj.duration,
                ),
            )
        ), q_next
    s, q_stop, d, pair = hit
    T_stop = robot.fk(q_stop)
    stopped = None
    if s > 0:
        motion = lin_motion(
            robot, traj.q[0], T_stop, speed=st.param("v"), acceleration=st.param("a"), options=opt
        )
        budget.use_ik(st, motion.sample_count, "LIN ... UNTIL CONTACT")
        stopped = _at(motion.trajectory(), st.line, st.col)
        d_end, _ = closest_to_probe(model, robot, cell, stopped.q[-1])
        if not (CONTACT_GOAL - 1e-9 <= d_end <= CONTACT_DISTANCE) or not stopped.ok:
            stopped = None  # the re-planned LIN does not end where the contact is: cut instead
        else:
            q_stop, d, T_stop = stopped.q[-1].copy(), d_end, stopped.tcp[-1]
    if stopped is None:
        stopped = _cut(robot, traj, s, q_stop)
    budget.contact = ContactStop(
        st.line,
        st.contact.col,
        pair[0],
        pair[1],
        float(d),
        np.array(T_stop[:3, 3]),
        np.array(T_stop),
        stopped.duration,
    )
    budget.touching = pair
    return stopped, q_stop


def _cut(robot: Robot, traj: Trajectory, s: float, q_stop) -> Trajectory:
    """`traj` up to fractional sample `s`, where it is at `q_stop`, held there (the stop is
    abrupt: the fallback when the LIN re-planned to the stop does not end at the contact)."""
    k = int(s) + 1
    t, q, qd, qdd = traj.t[:k], traj.q[:k], traj.qd[:k].copy(), traj.qdd[:k].copy()
    tcp, line = traj.tcp[:k], traj.line[:k]
    sigma = traj.sigma_stored[:k]  # of the part kept only, when computed on read
    if isinstance(sigma, SigmaOnRead):
        sigma = sigma.values(q)
    if s > k - 1:
        t_stop = float(np.interp(s, np.arange(len(traj.t)), traj.t))
        tcp_stop, sigma_stop = sample_kinematics(robot, np.asarray(q_stop)[None])
        t, q = np.append(t, t_stop), np.vstack([q, q_stop])
        qd, qdd = np.vstack([qd, qd[-1:]]), np.vstack([qdd, qdd[-1:]])
        tcp, sigma = np.concatenate([tcp, tcp_stop]), np.append(sigma, sigma_stop)
        line = np.append(line, line[0])
    qd[-1] = qdd[-1] = 0.0
    t_end = float(t[-1])
    return replace(
        traj,
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        tcp=tcp,
        sigma_min=sigma,
        line=line,
        findings=tuple(f for f in traj.findings if (f.time or 0.0) <= t_end),
    )


def _cell_check(
    robot: Robot,
    model: CollisionModel,
    cell: CellSpec,
    seg,
    known: float,
    *,
    pressing: tuple[str, str] | None,
    touching: tuple[str, str] | None,
    after_contact: tuple[str, str] | None,
) -> tuple[list, SmallestClearance | None]:
    """The statement's 'collision' and 'clearance' findings, and its smallest clearance to
    the cell sought down to `known` (:func:`~pendant.execution.contact.cell_check`). A
    COMPLIANT motion's pressing on its object is no collision (that pair is not checked in
    it, nor measured); an UNTIL CONTACT's coming close to what it touches, and the next
    motion's leaving it from there, is no clearance warning, and no smallest clearance of the
    program (it is close on purpose)."""
    if pressing is not None:
        pair = pressing
        allowed = replace(cell, allowed_pairs=(*cell.allowed_pairs, pair))
        return cell_check(CollisionModel.for_cell(robot, allowed), seg, cell.margin, known)
    if touching is not None:
        return contact_cell_findings(model, seg, cell.margin, touching=touching), None
    if after_contact is not None and not isinstance(seg, MotionSummary):
        pair = after_contact
        q0 = seg.q_start if isinstance(seg, PtpTrajectory) else seg.q[0]
        start = model.distances(q0).per_pair.get(pair)
        found = contact_cell_findings(model, seg, cell.margin, touching=pair, start_distance=start)
        return found, None
    return cell_check(model, seg, cell.margin, known)


def _configuration_mismatch(
    robot, st: Motion, q_end, config: Configuration, duration: float, col: int
) -> Finding | None:
    """A LIN / CIRC to an X target with ``config=`` that arrives in another configuration
    (or other turns) than the one stated: 'configuration-mismatch', an error at the end of
    the motion (the program states what it needs; ABB's ConfL \\On would stop)."""
    arrived = configuration_of(robot, q_end)
    if config.admits(arrived):
        return None
    shown = arrived.with_turns(
        tuple(
            a if i < len(config.turns) and config.turns[i] else None
            for i, a in enumerate(arrived.turns)
        )
    )
    return Finding(
        "configuration-mismatch",
        "error",
        f"{st.kind} arrives at its target in {shown} but the target states {config}: a "
        f"{st.kind} keeps the configuration it starts in; get into {config.text} before it "
        "(a PTP), or state the configuration it arrives in",
        line=st.line,
        col=col,
        time=duration,
        data={"stated": str(config), "arrived": str(shown)},
    )


def _taught_joints_mismatch(robot, st: Motion, q_end, q_taught, duration) -> Finding | None:
    """A LIN / CIRC to a taught J(...) point that ends on another branch than the one
    taught: 'configuration-mismatch' as a warning at the end of the motion."""
    diff = np.abs(q_end - q_taught)
    if np.max(diff) <= 1e-3:
        return None
    i = int(np.argmax(diff))
    rev = bool(robot.revolute[i])
    turns = rev and abs(diff[i] / (2 * math.pi) - round(diff[i] / (2 * math.pi))) < 1e-4
    arrived, taught = configuration_of(robot, q_end), configuration_of(robot, q_taught)
    named = (
        f" ({arrived.text}; taught: {taught.text})"
        if arrived is not None and arrived.branch() != taught.branch()
        else ""
    )
    how = (
        "a whole number of turns away from the taught joint values"
        if turns
        else f"in another arm configuration than the taught joint values{named}"
    )
    return Finding(
        "configuration-mismatch",
        "warning",
        f"{st.kind} reaches the pose of its target {how} (joint "
        f"{robot.joint_names[i]} differs by {format_joint_value(float(diff[i]), rev)}): teach "
        f"the target again at the end of this {st.kind}, or use PTP to reach the taught joint "
        "values",
        line=st.line,
        col=st.targets[-1].col,
        time=duration,
        data={"joint": robot.joint_names[i], "difference": float(diff[i])},
    )


# ---------------------------------------------------------------- helpers
def _still(robot: Robot, q, duration: float) -> Trajectory:
    """The robot at rest at `q` for `duration` [s]: a dwell is two samples, its start and
    its end (one when it lasts no time); playback holds `q` between them."""
    t = np.array([0.0, duration]) if duration > 0 else np.zeros(1)
    qq = np.tile(q, (len(t), 1))
    tcp, sigma = sample_kinematics(robot, qq[:1])
    return Trajectory(
        t=t,
        q=qq,
        qd=np.zeros_like(qq),
        qdd=np.zeros_like(qq),
        tcp=np.repeat(tcp, len(t), axis=0),
        sigma_min=np.repeat(sigma, len(t)),
        line=np.zeros(len(t), dtype=int),
        kinds=("WAIT",),
    )


def _failed(robot: Robot, q, st: Statement, finding: Finding) -> Trajectory:
    """The segment of a statement that cannot be planned: at rest where the robot is."""
    rest = _still(robot, q, 0.0).with_line(st.line)
    # the finding stays where it is written (a bad point's: on its POINT line)
    if finding.line is None:
        finding = finding.at(line=st.line, col=st.col)
    return replace(rest, findings=(finding,), kinds=(_kind(st),))


def _has_samples(traj) -> bool:
    """The motion solved at least one sample (a summary: its end is known)."""
    if isinstance(traj, MotionSummary):
        return bool(np.isfinite(traj.q_end).all())
    return len(traj) > 0


def _at(traj: Trajectory | PtpTrajectory | MotionSummary, line: int, col: int):
    """`traj` attributed to `line`, its findings without a column placed at `col`."""
    findings = tuple(f.at(line=line, col=col if f.col is None else None) for f in traj.findings)
    if isinstance(traj, MotionSummary):
        return replace(traj, findings=findings)
    if isinstance(traj, PtpTrajectory):
        return replace(traj, line=line, findings=findings)
    return traj.replaced(line=np.full(len(traj.t), line, dtype=int), findings=findings)


def _sorted(findings):
    return sorted(findings, key=lambda f: (f.line or 0, f.col or 0, f.time or 0.0))
