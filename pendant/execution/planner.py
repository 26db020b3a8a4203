"""Planning a program: every statement turned into a trajectory segment, every finding
collected, the cycle time known before anything moves.

Pure: :func:`plan_program` reads the program and the robot and returns a value. The
program's TOOL selects the TCP by :meth:`~pendant.kinematics.Robot.with_tool` (the robot
given is never changed), so any number of plans may be made at once on one robot.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..errors import (
    CircleDegenerateError,
    PendantError,
    ResolveError,
    UnknownFrameError,
    UnreachableError,
)
from ..findings import Finding
from ..kinematics import Robot, Tool
from ..language.syntax import Motion, Program, Wait
from ..motion import MotionOptions, Trajectory, plan_circ, plan_lin, plan_ptp
from ..motion.checks import sample_kinematics
from ..units import format_joint_value, pose_from_mm_deg
from .resolve import resolve_target

__all__ = ["Segment", "ProgramPlan", "plan_program", "tool_of", "STATEMENT_PLANNERS"]

Statement = Motion | Wait


@dataclass(frozen=True)
class Segment:
    """One executable statement, planned."""

    line: int
    kind: str
    """'PTP', 'LIN', 'CIRC' or 'WAIT'."""
    trajectory: Trajectory
    """Samples of this statement, times from its own start, findings attributed to its line."""
    start_time: float
    """Time from the start of the program [s]."""

    @property
    def ok(self) -> bool:
        return self.trajectory.ok

    @property
    def end_time(self) -> float:
        return self.start_time + self.trajectory.duration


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
        """All segments one after the other, or None when there are none."""
        if not self.segments:
            return None
        return Trajectory.concatenate([s.trajectory for s in self.segments])

    def segment_at(self, t: float) -> int:
        """Index of the segment playing at program time `t` [s]."""
        for i, s in enumerate(self.segments):
            if t < s.end_time:
                return i
        return len(self.segments) - 1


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
            f"TOOL {st.frame}: the robot has no such frame; frames: {', '.join(exc.available)}",
            line=st.line,
            col=st.col,
        )


def plan_program(
    program: Program,
    robot: Robot,
    *,
    q_start=None,
    options: MotionOptions | None = None,
    start_line: int | None = None,
) -> ProgramPlan:
    """Plan every statement of `program` for `robot`, from `q_start` (default: the robot's
    home), collecting every finding. Starting at `start_line` plans from the first executable
    statement on or after it (the first motion then approaches its target from `q_start`).

    The program's TOOL statement selects the TCP: the plan is made with
    ``robot.with_tool(...)`` (`robot` itself never changes). X positions are solved by IK
    nearest the configuration before the motion. After a statement with an error, planning
    goes on from the configuration that statement was meant to reach, so that one bad line
    does not hide the findings of the others. A statement that cannot be planned at all (an
    unreachable or invalid target) still gets a segment: one sample at rest, carrying its
    error, so that execution stops there.

    A program with parse errors (or a TOOL the robot does not have) is not planned: the plan
    has no segments and its findings are those errors.
    """
    opt = options or MotionOptions()
    findings: list[Finding] = list(program.errors)
    q = robot.home.copy() if q_start is None else robot.check_q(q_start, "q_start").copy()
    q0 = q.copy()
    robot, tool_error = tool_of(program, robot)
    if tool_error is not None:
        findings.append(tool_error)
    if any(f.severity == "error" for f in findings):
        # parse errors: the statements we have may not be what the author meant; a wrong
        # TOOL: every pose would be off
        return ProgramPlan(program, robot, (), tuple(_sorted(findings)), q0)
    segments: list[Segment] = []
    t = 0.0
    for st in program.statements:
        if start_line is not None and st.line < start_line:
            continue
        try:
            seg, q = STATEMENT_PLANNERS[_kind(st)](robot, program, st, q, opt)
        except ResolveError as exc:
            seg = _failed(robot, q, st, exc.finding)
        findings += seg.findings
        segments.append(Segment(st.line, seg.kinds[0] if seg.kinds else "WAIT", seg, t))
        t += seg.duration
    return ProgramPlan(program, robot, tuple(segments), tuple(_sorted(findings)), q0)


# ---------------------------------------------------------------- one planner per statement
def _kind(st: Statement) -> str:
    return st.kind if isinstance(st, Motion) else "WAIT"


def _plan_wait(robot: Robot, program: Program, st: Wait, q, opt) -> tuple[Trajectory, np.ndarray]:
    return _still(robot, q, st.seconds, opt.dt).with_line(st.line), q


def _plan_ptp(robot: Robot, program: Program, st: Motion, q, opt):
    line, col = st.line, st.col
    kind, value = resolve_target(robot, program, st.targets[0], q, line)
    if kind == "X":
        try:
            value = robot.ik(value, q)
        except UnreachableError as exc:
            raise ResolveError(
                Finding(
                    "unreachable",
                    "error",
                    f"PTP target out of reach: {exc}",
                    line=line,
                    col=st.targets[0].col,
                )
            ) from None
    traj = plan_ptp(
        robot, q, value, velocity=st.param("v"), acceleration=st.param("a"), options=opt
    )
    return _at(traj, line, col), value


def _plan_path(robot: Robot, program: Program, st: Motion, q, opt):
    """LIN and CIRC: the TCP on a path through targets given as poses or taught joints."""
    line, col = st.line, st.col
    targets = [resolve_target(robot, program, t, q, line) for t in st.targets]
    for written, (kind, value) in zip(st.targets, targets, strict=True):
        if kind == "X":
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
    poses = [robot.fk(v) if k == "J" else v for k, v in targets]
    try:
        if st.kind == "LIN":
            traj = plan_lin(
                robot, q, poses[0], speed=st.param("v"), acceleration=st.param("a"), options=opt
            )
        else:
            angle = st.params["angle"].value if "angle" in st.params else None
            traj = plan_circ(
                robot,
                q,
                poses[0],
                poses[1],
                speed=st.param("v"),
                acceleration=st.param("a"),
                angle=angle,
                options=opt,
            )
    except CircleDegenerateError as exc:
        raise ResolveError(
            Finding("circle-degenerate", "error", str(exc), line=line, col=st.targets[0].col)
        ) from None
    traj = _at(traj, line, col)
    end_kind, end_value = targets[-1]
    q_next = traj.q[-1] if len(traj) else q
    if traj.ok and end_kind == "J" and st.params.get("angle") is None:
        changed = _configuration_change(robot, st, q_next, end_value, traj.duration)
        if changed is not None:
            traj = traj.with_findings((changed,))
    cut_short = any(f.code in ("unreachable", "joint-limit") for f in traj.errors)
    if cut_short or not len(traj):
        # the path stops before its end: carry on from where it was meant to end (a path
        # that is complete but too fast or near a singularity does end there)
        if end_kind == "J":
            q_next = end_value
        else:
            try:
                q_next = robot.ik(end_value, q)
            except PendantError:
                q_next = traj.q[-1] if len(traj) else q
    return traj, q_next


STATEMENT_PLANNERS: dict[str, Callable] = {
    "WAIT": _plan_wait,
    "PTP": _plan_ptp,
    "LIN": _plan_path,
    "CIRC": _plan_path,
}
"""Statement kind -> its planner: (robot, program, statement, q, options) ->
(trajectory attributed to the line, configuration to continue from)."""


def _configuration_change(robot, st: Motion, q_end, q_taught, duration) -> Finding | None:
    """A LIN / CIRC to a taught J(...) point that ends on another branch than the one
    taught: 'configuration-change' as a warning at the end of the motion."""
    diff = np.abs(q_end - q_taught)
    if np.max(diff) <= 1e-3:
        return None
    i = int(np.argmax(diff))
    rev = bool(robot.revolute[i])
    turns = rev and abs(diff[i] / (2 * math.pi) - round(diff[i] / (2 * math.pi))) < 1e-4
    how = (
        "a whole number of turns away from the taught joint values"
        if turns
        else "in another arm configuration than the taught joint values"
    )
    return Finding(
        "configuration-change",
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
def _still(robot: Robot, q, duration: float, dt: float) -> Trajectory:
    """The robot at rest at `q` for `duration` [s], sampled every `dt`."""
    n = max(1, math.ceil(duration / dt - 1e-9)) if duration > 0 else 0
    t = np.arange(n + 1) * dt
    if n:
        t[-1] = duration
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
    rest = _still(robot, q, 0.0, 1.0)
    return replace(rest, findings=(finding,), kinds=(_kind(st),)).with_line(st.line)


def _at(traj: Trajectory, line: int, col: int) -> Trajectory:
    """`traj` attributed to `line`, its findings without a column placed at `col`."""
    t = traj.with_line(line)
    return replace(t, findings=tuple(f.at(col=col) if f.col is None else f for f in t.findings))


def _sorted(findings):
    return sorted(findings, key=lambda f: (f.line or 0, f.col or 0, f.time or 0.0))
