"""The program interpreter: plans a program into trajectory segments, checks it, and executes
it on an injected clock, emitting events that any front end (the CLI, the web pendant, tests)
subscribes to. Deterministic and headless: nothing here imports viser or reads the wall clock.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .errors import PendantError, ResolveError, UnknownFrameError, UnreachableError
from .findings import Finding
from .language import Motion, Position, Program, Target, Wait
from .motion import (
    CircleDegenerateError,
    MotionOptions,
    Trajectory,
    plan_circ,
    plan_lin,
    plan_ptp,
)
from .motion.checks import sample_kinematics
from .robot import Robot
from .transforms import transform_from_xyz_abc

__all__ = [
    "Segment",
    "ProgramPlan",
    "plan_program",
    "Event",
    "Interpreter",
    "ResolveError",
    "resolve_position",
]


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
    robot_name: str
    segments: tuple[Segment, ...]
    findings: tuple[Finding, ...]
    """Parse errors, resolution errors and motion findings, sorted by line."""
    q_start: np.ndarray
    """Configuration the plan starts from [rad or m]."""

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


def resolve_position(robot: Robot, program: Program, pos: Position, q_near: np.ndarray):
    """A written position in SI: ('J', q) or ('X', T_base_tcp).

    Raises:
        ResolveError: a finding explains why it cannot be used.
    """
    if pos.kind == "J":
        if len(pos.values) != robot.dof:
            raise ResolveError(
                Finding(
                    "wrong-arity",
                    "error",
                    f"J(...) has {len(pos.values)} values, robot {robot.name} has {robot.dof} "
                    f"joints ({', '.join(robot.joint_names)})",
                    line=pos.line,
                    col=pos.col,
                )
            )
        q = np.array(
            [
                math.radians(v) if rev else v / 1000.0
                for v, rev in zip(pos.values, robot.revolute, strict=True)
            ]
        )
        outside = np.flatnonzero((q < robot.lower_limits - 1e-9) | (q > robot.upper_limits + 1e-9))
        if outside.size:
            i = int(outside[0])
            scale, unit = (180 / math.pi, "deg") if robot.revolute[i] else (1000.0, "mm")
            raise ResolveError(
                Finding(
                    "joint-limit",
                    "error",
                    f"joint {robot.joint_names[i]} = {q[i] * scale:.2f} {unit} is outside its "
                    f"limits [{robot.lower_limits[i] * scale:.2f}, "
                    f"{robot.upper_limits[i] * scale:.2f}] {unit}",
                    line=pos.line,
                    col=pos.col,
                    data={"joint": robot.joint_names[i]},
                )
            )
        return "J", q
    n = len(pos.values)
    if not (n == 6 or (n == 3 and not robot.full_pose)):
        need = "6 values (x, y, z [mm], A, B, C [deg])" + (
            "" if robot.full_pose else " or 3 (x, y, z [mm])"
        )
        raise ResolveError(
            Finding(
                "wrong-arity",
                "error",
                f"X(...) needs {need}, found {n}",
                line=pos.line,
                col=pos.col,
            )
        )
    x, y, z = (v / 1000.0 for v in pos.values[:3])
    a, b, c = (math.radians(v) for v in pos.values[3:]) if n == 6 else (0.0, 0.0, 0.0)
    T = transform_from_xyz_abc(x, y, z, a, b, c)
    if not robot.full_pose and n == 3:
        T[:3, :3] = robot.fk(q_near)[:3, :3]  # orientation is not controlled
    if pos.frame is not None:
        fdef = program.frames[pos.frame]
        fx, fy, fz = (v / 1000.0 for v in fdef.position.values[:3])
        fa, fb, fc = (math.radians(v) for v in fdef.position.values[3:])
        T = transform_from_xyz_abc(fx, fy, fz, fa, fb, fc) @ T
    return "X", T


def _target(robot, program, target: Target, q_near, line):
    pos = target.position
    if pos is None:
        point = program.points[target.name]
        pos = point.position
    try:
        return resolve_position(robot, program, pos, q_near)
    except ResolveError as exc:
        f = exc.finding
        if target.name is not None:  # report at the use, mention the definition
            f = Finding(
                f.code,
                f.severity,
                f"point {target.name} (line {pos.line}): {f.message}",
                line=line,
                col=target.col,
                data=f.data,
            )
        raise ResolveError(f) from None


def _still(robot, q, duration, dt) -> Trajectory:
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

    The program's TOOL statement selects the robot's TCP (this changes `robot`).
    X positions are solved by IK nearest the configuration before the motion. After a
    statement with an error, planning goes on from the configuration that statement was
    meant to reach, so that one bad line does not hide the findings of the others. A statement
    that cannot be planned at all (an unreachable or invalid target) still gets a segment: one
    sample at rest, carrying its error, so that execution stops there.

    A program with parse errors (or a TOOL the robot does not have) is not planned: the plan
    has no segments and its findings are those errors.
    """
    opt = options or MotionOptions()
    findings: list[Finding] = list(program.errors)
    q = robot.home.copy() if q_start is None else robot._check_q(q_start, "q_start").copy()
    q0 = q.copy()
    segments: list[Segment] = []
    if program.tool is None:
        robot.reset_tcp()  # a program without TOOL uses the robot's own TCP
    else:
        frame, offset = program.tool.frame, program.tool.offset
        line, col = program.tool.line, program.tool.col
        tool = None
        if offset is not None:
            v = offset.values
            tool = transform_from_xyz_abc(
                v[0] / 1000, v[1] / 1000, v[2] / 1000, *(math.radians(a) for a in v[3:])
            )
        try:
            robot.set_tcp(frame, tool=tool)
        except UnknownFrameError as exc:
            findings.append(
                Finding(
                    "unknown-frame",
                    "error",
                    f"TOOL {frame}: the robot has no such frame; "
                    f"frames: {', '.join(exc.available)}",
                    line=line,
                    col=col,
                )
            )
    if any(f.severity == "error" for f in findings):
        # parse errors: the statements we have may not be what the author meant; a wrong
        # TOOL: every pose would be off
        return ProgramPlan(program, robot.name, (), tuple(_sorted(findings)), q0)
    t = 0.0
    for st in program.statements:
        if start_line is not None and st.line < start_line:
            continue
        try:
            seg, q = _plan_statement(robot, program, st, q, opt)
        except ResolveError as exc:
            seg = _failed(robot, q, st, exc.finding)
        findings += seg.findings
        segments.append(Segment(st.line, seg.kinds[0] if seg.kinds else "WAIT", seg, t))
        t += seg.duration
    return ProgramPlan(program, robot.name, tuple(segments), tuple(_sorted(findings)), q0)


def _failed(robot, q, st, finding: Finding) -> Trajectory:
    """The segment of a statement that cannot be planned: at rest where the robot is."""
    rest = _still(robot, q, 0.0, 1.0)
    kind = st.kind if isinstance(st, Motion) else "WAIT"
    return Trajectory(**{**rest.__dict__, "findings": (finding,), "kinds": (kind,)}).with_line(
        st.line
    )


def _sorted(findings):
    return sorted(findings, key=lambda f: (f.line or 0, f.col or 0, f.time or 0.0))


def _plan_statement(robot, program, st, q, opt):
    """(trajectory attributed to the line, configuration to continue from)."""
    if isinstance(st, Wait):
        return _still(robot, q, st.seconds, opt.dt).with_line(st.line), q
    assert isinstance(st, Motion)
    line, col = st.line, st.col
    if st.kind == "PTP":
        kind, value = _target(robot, program, st.targets[0], q, line)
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
    targets = [_target(robot, program, t, q, line) for t in st.targets]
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
    extra = []
    if traj.ok and end_kind == "J" and st.params.get("angle") is None:
        # a taught point is its joint values: ending elsewhere is another arm configuration
        diff = np.abs(q_next - end_value)
        if np.max(diff) > 1e-3:
            i = int(np.argmax(diff))
            value = (
                f"{math.degrees(diff[i]):.1f} deg"
                if robot.revolute[i]
                else f"{diff[i] * 1000:.1f} mm"
            )
            turns = (
                robot.revolute[i]
                and abs(diff[i] / (2 * math.pi) - round(diff[i] / (2 * math.pi))) < 1e-4
            )
            how = (
                "a whole number of turns away from the taught joint values"
                if turns
                else "in another arm configuration than the taught joint values"
            )
            extra.append(
                Finding(
                    "configuration-change",
                    "warning",
                    f"{st.kind} reaches the pose of its target {how} (joint "
                    f"{robot.joint_names[i]} differs by {value}): teach the target again at the "
                    f"end of this {st.kind}, or use PTP to reach the taught joint values",
                    line=line,
                    col=st.targets[-1].col,
                    time=traj.duration,
                    data={"joint": robot.joint_names[i], "difference": float(diff[i])},
                )
            )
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
    if extra:
        traj = Trajectory(**{**traj.__dict__, "findings": traj.findings + tuple(extra)})
    return traj, q_next


def _at(traj: Trajectory, line: int, col: int) -> Trajectory:
    t = traj.with_line(line)
    return Trajectory(
        **{
            **t.__dict__,
            "findings": tuple(f.at(col=col) if f.col is None else f for f in t.findings),
        }
    )


# ---------------------------------------------------------------- execution
EventKind = Literal[
    "line-started", "line-finished", "finding", "paused", "stopped", "done", "error"
]


@dataclass(frozen=True)
class Event:
    """Something the interpreter did. ``time`` is program time [s]."""

    kind: EventKind
    line: int | None = None
    time: float = 0.0
    finding: Finding | None = None
    message: str = ""


State = Literal["idle", "running", "paused", "stepping", "done", "stopped", "error"]


@dataclass
class _Playback:
    plan: ProgramPlan
    seg: int = 0
    t_seg: float = 0.0  # time within the current segment [s]
    entered: bool = False  # line-started emitted for the current segment


class Interpreter:
    """Executes a program on an injected clock: call :meth:`advance` with the elapsed time.

    Thread-safe: every method takes the interpreter's lock, so a UI thread may call
    :meth:`pause` while another thread calls :meth:`advance`. Subscribers are called with each
    :class:`Event` from inside the method that caused it (keep them quick; do not call back
    into the interpreter from them).
    """

    def __init__(
        self, robot: Robot, program: Program, *, options: MotionOptions | None = None, q_start=None
    ):
        self.robot = robot
        self.options = options or MotionOptions()
        self._lock = threading.RLock()
        self._subscribers: list[Callable[[Event], None]] = []
        self._program = program
        self._q = robot.home.copy() if q_start is None else robot._check_q(q_start).copy()
        self._override = 1.0
        self._state: State = "idle"
        self._play: _Playback | None = None
        self._plan: ProgramPlan | None = None
        self._stop_after_segment = False

    # -------------------------------------------------------------- observing
    def subscribe(self, callback: Callable[[Event], None]) -> Callable[[], None]:
        """Call `callback` with every event; returns a function that unsubscribes it."""
        with self._lock:
            self._subscribers.append(callback)

        def unsubscribe():
            with self._lock:
                if callback in self._subscribers:
                    self._subscribers.remove(callback)

        return unsubscribe

    def _emit(self, event: Event) -> None:
        for cb in list(self._subscribers):
            cb(event)

    @property
    def state(self) -> State:
        return self._state

    @property
    def q(self) -> np.ndarray:
        """Current joint values [rad or m] (a copy)."""
        with self._lock:
            return self._q.copy()

    @property
    def program(self) -> Program:
        return self._program

    @property
    def current_line(self) -> int | None:
        """Line of the statement being executed, or None."""
        with self._lock:
            if self._play is None or not self._play.plan.segments:
                return None
            return self._play.plan.segments[self._play.seg].line

    @property
    def time(self) -> float:
        """Program time of the playback [s]."""
        with self._lock:
            if self._play is None or not self._play.plan.segments:
                return 0.0
            return self._play.plan.segments[self._play.seg].start_time + self._play.t_seg

    @property
    def override(self) -> float:
        """Program speed override, a fraction in (0, 1]."""
        return self._override

    @override.setter
    def override(self, value: float) -> None:
        value = float(value)
        if not (0.0 < value <= 1.0) or not math.isfinite(value):
            raise ValueError(f"override must be in (0, 1], got {value}")
        self._override = value

    # -------------------------------------------------------------- control
    def set_program(self, program: Program) -> None:
        """Replace the program (stops a running one)."""
        with self._lock:
            self.stop()
            self._program = program
            self._plan = None

    def set_q(self, q) -> None:
        """Set the current configuration (jogging); refused while a program runs."""
        with self._lock:
            if self._state in ("running", "stepping"):
                raise PendantError("cannot move the robot by hand while a program runs")
            self._q = self.robot._check_q(q).copy()

    def plan(self, start_line: int | None = None) -> ProgramPlan:
        """Plan the program from the current configuration (see :func:`plan_program`)."""
        with self._lock:
            return plan_program(
                self._program,
                self.robot,
                q_start=self._q,
                options=self.options,
                start_line=start_line,
            )

    def start(self, start_line: int | None = None, *, step: bool = False) -> ProgramPlan:
        """Plan from the current configuration and start executing (from `start_line`).
        With errors in the plan, execution still starts and stops before the first segment
        that has one. With `step`, pause after the first instruction."""
        with self._lock:
            plan = self.plan(start_line)
            self._plan = plan
            self._play = _Playback(plan)
            for f in plan.findings:
                if f.line is not None and not plan.segments:
                    self._emit(Event("finding", f.line, 0.0, f, f.message))
            if not plan.segments:
                self._state = "done" if plan.ok else "error"
                self._emit(
                    Event(
                        "done" if plan.ok else "error",
                        None,
                        0.0,
                        message="nothing to execute" if plan.ok else "the program has errors",
                    )
                )
                return plan
            self._state = "stepping" if step else "running"
            self._stop_after_segment = step
            self._enter_segment()
            return plan

    def step(self) -> None:
        """Execute one instruction, then pause (starts the program if it is not running)."""
        with self._lock:
            if self._state in ("idle", "done", "stopped", "error") or self._play is None:
                self.start(step=True)
            elif self._state == "paused":
                self._state = "stepping"
                self._stop_after_segment = True

    def pause(self) -> None:
        with self._lock:
            if self._state in ("running", "stepping"):
                self._state = "paused"
                self._emit(Event("paused", self.current_line, self.time))

    def resume(self) -> None:
        with self._lock:
            if self._state == "paused":
                self._state = "running"
                self._stop_after_segment = False

    def stop(self) -> None:
        """Stop at once (the robot stays where it is)."""
        with self._lock:
            if self._state in ("running", "stepping", "paused"):
                self._state = "stopped"
                self._emit(Event("stopped", self.current_line, self.time))

    def _enter_segment(self) -> bool:
        """Emit the start of the current segment; False (and stop) if it has errors."""
        play = self._play
        play.entered = True
        seg = play.plan.segments[play.seg]
        for f in seg.trajectory.findings:
            self._emit(Event("finding", seg.line, seg.start_time + (f.time or 0.0), f, f.message))
        if not seg.ok:
            self._state = "error"
            first = seg.trajectory.errors[0]
            self._emit(
                Event(
                    "error",
                    seg.line,
                    seg.start_time,
                    first,
                    f"line {seg.line}: {first.code}: {first.message}",
                )
            )
            return False
        self._emit(Event("line-started", seg.line, seg.start_time))
        return True

    def advance(self, dt: float) -> np.ndarray:
        """Move playback on by `dt` [s] of wall time (times the override) and return the
        joint values at the new time."""
        if not (dt >= 0) or not math.isfinite(dt):
            raise ValueError(f"dt must be a non-negative duration, got {dt}")
        with self._lock:
            if self._state not in ("running", "stepping") or self._play is None:
                return self._q.copy()
            play = self._play
            if not play.entered and not self._enter_segment():
                return self._q.copy()
            remaining = dt * self._override
            while True:
                seg = play.plan.segments[play.seg]
                traj = seg.trajectory
                if play.t_seg + remaining < traj.duration:
                    play.t_seg += remaining
                    self._q = _interp_q(traj, play.t_seg)
                    return self._q.copy()
                remaining -= traj.duration - play.t_seg
                self._q = traj.q[-1].copy()
                self._emit(Event("line-finished", seg.line, seg.end_time))
                if play.seg + 1 >= len(play.plan.segments):
                    play.t_seg = traj.duration
                    self._state = "done"
                    self._emit(
                        Event(
                            "done",
                            None,
                            seg.end_time,
                            message=f"cycle time {play.plan.cycle_time:.3f} s",
                        )
                    )
                    return self._q.copy()
                play.seg += 1
                play.t_seg = 0.0
                play.entered = False
                if self._stop_after_segment:
                    # step: pause between instructions; the next one starts on resume/step
                    self._state = "paused"
                    self._stop_after_segment = False
                    self._emit(Event("paused", play.plan.segments[play.seg].line, self.time))
                    return self._q.copy()
                if not self._enter_segment():
                    return self._q.copy()

    def run_to_end(
        self, dt: float | None = None, *, max_steps: int = 10_000_000
    ) -> list[np.ndarray]:
        """Execute (from the current state) until done, stopped or an error, sampling every
        `dt` [s] (default: the control period). Returns the joint values visited."""
        dt = dt or self.options.dt
        out = []
        for _ in range(max_steps):
            if self._state not in ("running", "stepping"):
                break
            out.append(self.advance(dt))
        return out


def _interp_q(traj: Trajectory, t: float) -> np.ndarray:
    k = int(np.searchsorted(traj.t, t, side="right")) - 1
    k = min(max(k, 0), len(traj.t) - 2)
    if len(traj.t) < 2:
        return traj.q[0].copy()
    t0, t1 = traj.t[k], traj.t[k + 1]
    w = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
    return (1 - w) * traj.q[k] + w * traj.q[k + 1]
