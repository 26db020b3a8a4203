"""LIN and CIRC: the TCP on a straight line or a circular arc, interpolated in Cartesian
space, solved by inverse kinematics at every control period (figures 3.10-3.13)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import CircleDegenerateError, InvalidInputError
from ..findings import Finding
from ..kinematics.checks import check_transform
from ..transforms import log_so3, slerp
from .checks import (
    configuration_change_finding,
    first_jump,
    joint_acceleration_finding,
    joint_velocity_finding,
    jump_findings,
    limit_rate_findings,
    sample_kinematics,
    sigma_min_screened_with_mask,
    singularity_finding,
    singularity_findings,
    true_runs,
    worst_acceleration,
    worst_velocity,
)
from .profile import Trapezoid
from .protocol import Kinematics
from .trajectory import MotionOptions, MotionSummary, SigmaOnRead, Trajectory, sample_spacing

__all__ = [
    "plan_lin",
    "plan_circ",
    "lin_motion",
    "circ_motion",
    "CartesianMotion",
    "CircleDegenerateError",
    "LinePath",
    "ArcPath",
    "circle_through",
]


# ---------------------------------------------------------------- path geometry
@dataclass(frozen=True)
class LinePath:
    """The straight line from `start` to `end` (eqs. 3.16, 3.17), u in [0, 1]."""

    start: np.ndarray
    end: np.ndarray

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.end - self.start))

    def point(self, u: np.ndarray) -> np.ndarray:
        return self.start + np.asarray(u)[:, None] * (self.end - self.start)

    def tangent(self, u: np.ndarray) -> np.ndarray:
        """d point / du, (N, 3) [m]."""
        return np.broadcast_to(self.end - self.start, (len(u), 3))

    def distance(self, p: np.ndarray) -> np.ndarray:
        """(N,) distance of points from the segment [m]."""
        d = self.end - self.start
        L2 = float(d @ d)
        if L2 == 0:
            return np.linalg.norm(p - self.start, axis=1)
        u = np.clip(((p - self.start) @ d) / L2, 0.0, 1.0)
        return np.linalg.norm(p - (self.start + u[:, None] * d), axis=1)


@dataclass(frozen=True)
class ArcPath:
    """A circular arc: centre, radius, in-plane basis (e1 towards the start, e2 = n x e1) and
    the swept angle; point(u) = c + r (cos(u*phi) e1 + sin(u*phi) e2) (eqs. 3.19, 3.20)."""

    center: np.ndarray
    radius: float
    e1: np.ndarray
    e2: np.ndarray
    angle: float
    """Swept angle [rad], positive about the normal n = e1 x e2."""

    @property
    def normal(self) -> np.ndarray:
        return np.cross(self.e1, self.e2)

    @property
    def length(self) -> float:
        return abs(self.angle) * self.radius

    def point(self, u: np.ndarray) -> np.ndarray:
        a = np.asarray(u) * self.angle
        return self.center + self.radius * (
            np.cos(a)[:, None] * self.e1 + np.sin(a)[:, None] * self.e2
        )

    def tangent(self, u: np.ndarray) -> np.ndarray:
        a = np.asarray(u) * self.angle
        return (
            self.radius
            * self.angle
            * (-np.sin(a)[:, None] * self.e1 + np.cos(a)[:, None] * self.e2)
        )

    def distance(self, p: np.ndarray) -> np.ndarray:
        """(N,) distance of points from the circle [m]."""
        rel = p - self.center
        n = self.normal
        h = rel @ n
        inplane = rel - h[:, None] * n
        return np.hypot(np.linalg.norm(inplane, axis=1) - self.radius, h)


def circle_through(
    start, aux, end, *, angle: float | None = None, min_distance: float = 1e-4
) -> ArcPath:
    """The arc from `start` through `aux` to `end` [m] (or sweeping `angle` [rad] from
    `start` in the direction of `aux`, like KUKA's CA; 2 pi for a full circle).

    The plane through the three points is eq. 3.18; the centre is where the perpendicular
    bisectors of S-I and S-T meet in it.

    Raises:
        CircleDegenerateError: two points closer than `min_distance` [m] or the three on one
            line (aux closer than `min_distance` to the line through the others).
    """
    S, I, T = (np.asarray(p, dtype=float) for p in (start, aux, end))
    # with a swept angle too, the target is the third point that fixes the circle
    pairs = {
        "start and auxiliary": (S, I),
        "auxiliary and target": (I, T),
        "start and target": (S, T),
    }
    for what, (a, b) in pairs.items():
        d = float(np.linalg.norm(a - b))
        if d < min_distance:
            hint = (
                "" if angle is None else " (with angle= as well: the target only fixes the circle)"
            )
            raise CircleDegenerateError(
                f"CIRC {what} points coincide ({d * 1e3:.3f} mm apart): three distinct points "
                f"are needed to define a circle{hint}",
                distance=d,
            )
    u, v = I - S, T - S
    n = np.cross(u, v)
    base = max(float(np.linalg.norm(u)), float(np.linalg.norm(v)))
    off_line = float(np.linalg.norm(n)) / base  # distance of one point from the other's line
    if off_line < min_distance:
        raise CircleDegenerateError(
            f"CIRC points are collinear (the auxiliary point is {off_line * 1e3:.3f} mm from the "
            "line through start and target): a circle needs three points not on one line",
            distance=off_line,
        )
    n = n / np.linalg.norm(n)
    # centre c = S + x u + y v with |c - S| = |c - I| = |c - T|
    uu, vv, uv = u @ u, v @ v, u @ v
    den = 2.0 * (uu * vv - uv**2)
    x = vv * (uu - uv) / den
    y = uu * (vv - uv) / den
    c = S + x * u + y * v
    r = float(np.linalg.norm(S - c))
    e1 = (S - c) / r
    e2 = np.cross(n, e1)

    def ang(p):
        w = p - c
        return math.atan2(float(w @ e2), float(w @ e1)) % (2 * math.pi)

    if angle is None:
        sweep = ang(T)
        if sweep < ang(I):  # cannot happen with n = (I - S) x (T - S); guard anyway
            sweep += 2 * math.pi
    else:
        sweep = float(angle)
        if sweep == 0 or not math.isfinite(sweep):
            raise CircleDegenerateError(
                "CIRC angle must be a non-zero number of degrees", distance=0.0
            )
    return ArcPath(center=c, radius=r, e1=e1, e2=e2, angle=sweep)


# ---------------------------------------------------------------- planning
@dataclass(frozen=True, eq=False)
class CartesianMotion:
    """A LIN or CIRC before its inverse kinematics: the path, the orientation and the one
    profile both follow, so that its duration and number of samples are known before any
    sample is solved. :meth:`trajectory` solves and checks it."""

    robot: Kinematics
    """The robot (with its tool)."""
    kind: str
    """'LIN' or 'CIRC'."""
    q_start: np.ndarray
    """(n,) start [rad or m]."""
    T_start: np.ndarray
    """(4, 4) TCP pose at the start, base frame [m]."""
    T_target: np.ndarray
    """(4, 4) TCP pose at the end, base frame [m]."""
    path: LinePath | ArcPath
    """The TCP's path [m]."""
    rotation: np.ndarray
    """(3,) the turn from the start orientation to the target's, log(R0^T R1) [rad] (zero
    when the orientation is not controlled)."""
    profile: Trapezoid | None
    """s(t) over distance 1, stretched to ``steps * dt``; None when already there."""
    steps: int
    """Control periods it lasts."""
    options: MotionOptions
    findings: tuple[Finding, ...] = ()
    """What was found before solving (the speed limited in T1)."""

    @property
    def duration(self) -> float:
        """[s]"""
        return self.steps * self.options.dt

    @property
    def sample_count(self) -> int:
        """Samples :meth:`trajectory` solves: one per control period, at most
        ``options.max_samples``."""
        if self.profile is None:
            return 1
        return sample_spacing(self.steps, self.options)[0] + 1

    def trajectory(self) -> Trajectory:
        """Inverse kinematics at every sample, the joint rates and every check."""
        return _solve(self)

    def summary(self) -> MotionSummary:
        """What :meth:`trajectory` finds, without keeping its samples: ``trajectory().summary()``
        (the same findings, duration and end), in memory that does not grow with the motion's
        duration (solved and checked :data:`CHECK_CHUNK` samples at a time)."""
        return _solve(self, keep=False)


def plan_lin(
    robot: Kinematics,
    q_start,
    T_target,
    *,
    speed: float,
    acceleration: float,
    frame: np.ndarray | None = None,
    options: MotionOptions | None = None,
) -> Trajectory:
    """LIN from the configuration `q_start` to the pose `T_target` (4x4, in the base frame,
    or in the user (workpiece) frame ``frame`` = T_base_user when given).

    The TCP follows the straight line at `speed` [m/s] with `acceleration` [m/s^2]
    (trapezoidal along the path); the orientation turns by slerp from start to target (it stays
    constant when both are equal, as in the chapter). Arms with fewer than six axes follow the
    line with their TCP position only. Sampled every control period, or at most
    ``options.max_samples`` times over a slower motion.
    """
    return lin_motion(
        robot,
        q_start,
        T_target,
        speed=speed,
        acceleration=acceleration,
        frame=frame,
        options=options,
    ).trajectory()


def lin_motion(
    robot: Kinematics,
    q_start,
    T_target,
    *,
    speed: float,
    acceleration: float,
    frame: np.ndarray | None = None,
    options: MotionOptions | None = None,
) -> CartesianMotion:
    """The LIN of :func:`plan_lin`, before its inverse kinematics (:class:`CartesianMotion`)."""
    opt = options or MotionOptions()
    q0 = robot.check_q(q_start, "q_start")
    T1 = _in_base(robot, T_target, frame, "T_target")
    T0 = robot.fk(q0)
    path = LinePath(T0[:3, 3].copy(), T1[:3, 3].copy())
    return _timed(robot, q0, T0, T1, path, speed, acceleration, opt, kind="LIN")


def plan_circ(
    robot: Kinematics,
    q_start,
    T_aux,
    T_target,
    *,
    speed: float,
    acceleration: float,
    angle: float | None = None,
    frame: np.ndarray | None = None,
    options: MotionOptions | None = None,
) -> Trajectory:
    """CIRC from `q_start` through the position of `T_aux` to `T_target` (4x4, in the base
    frame or in the user frame ``frame`` = T_base_user), or sweeping `angle` [rad] (2 pi: a
    full circle). Orientation by slerp from start to target over the arc; speed profile and
    sampling as LIN.

    Raises:
        CircleDegenerateError: collinear or coincident points.
    """
    return circ_motion(
        robot,
        q_start,
        T_aux,
        T_target,
        speed=speed,
        acceleration=acceleration,
        angle=angle,
        frame=frame,
        options=options,
    ).trajectory()


def circ_motion(
    robot: Kinematics,
    q_start,
    T_aux,
    T_target,
    *,
    speed: float,
    acceleration: float,
    angle: float | None = None,
    frame: np.ndarray | None = None,
    options: MotionOptions | None = None,
) -> CartesianMotion:
    """The CIRC of :func:`plan_circ`, before its inverse kinematics.

    Raises:
        CircleDegenerateError: collinear or coincident points.
    """
    opt = options or MotionOptions()
    q0 = robot.check_q(q_start, "q_start")
    Ta = _in_base(robot, T_aux, frame, "T_aux")
    T1 = _in_base(robot, T_target, frame, "T_target")
    T0 = robot.fk(q0)
    path = circle_through(T0[:3, 3], Ta[:3, 3], T1[:3, 3], angle=angle)
    return _timed(robot, q0, T0, T1, path, speed, acceleration, opt, kind="CIRC")


def _in_base(robot, T, frame, argument) -> np.ndarray:
    T = check_transform(T, argument)
    if frame is None:
        return T
    return check_transform(frame, "frame") @ T


def _timed(robot, q0, T0, T1, path, speed, acceleration, opt, *, kind) -> CartesianMotion:
    """The motion's profile: one for position and orientation, so that both finish
    together, stretched to whole control periods."""
    for name, value in (("speed", speed), ("acceleration", acceleration)):
        if not (math.isfinite(value) and value > 0):
            raise InvalidInputError(f"must be positive, got {value}", argument=name)
    findings: list[Finding] = []
    if opt.reduced_speed and speed > opt.reduced_speed_limit:
        findings.append(
            Finding(
                "tcp-speed",
                "warning",
                f"{kind} at {speed * 1e3:.0f} mm/s exceeds the T1 limit of "
                f"{opt.reduced_speed_limit * 1e3:.0f} mm/s: limited to it",
                time=0.0,
                data={"programmed": speed, "factor": speed / opt.reduced_speed_limit},
            )
        )
        speed = opt.reduced_speed_limit
    R0, R1 = T0[:3, :3], T1[:3, :3]
    w = log_so3(R0.T @ R1) if robot.full_pose else np.zeros(3)
    theta = float(np.linalg.norm(w))
    L = path.length
    v_lim = [speed / L] if L > 1e-12 else []
    a_lim = [acceleration / L] if L > 1e-12 else []
    if theta > 1e-12:
        v_lim.append(opt.orientation_speed / theta)
        a_lim.append(opt.orientation_acceleration / theta)
    profile, n_steps = None, 0
    if v_lim:  # else already there
        profile = Trapezoid(1.0, min(v_lim), min(a_lim))
        n_steps = max(1, math.ceil(profile.natural_duration / opt.dt - 1e-9))
        profile = profile.stretched_to(n_steps * opt.dt)
    return CartesianMotion(robot, kind, q0, T0, T1, path, w, profile, n_steps, opt, tuple(findings))


SOLVE_CHUNK = 1024
"""Most samples of a LIN or CIRC solved at once. A longer one is solved and checked chunk by
chunk, each chunk's IK taken up from the sample before it, with the same samples and the
same findings as all at once, so that what solving holds (about 1.4 kB a sample: targets, IK,
poses, Jacobians) does not grow with its duration; without its samples kept
(:meth:`CartesianMotion.summary`) nothing does."""

CHECK_CHUNK = 512
""":data:`SOLVE_CHUNK` of :meth:`CartesianMotion.summary`, which keeps no samples: what it
holds at once is what a motion of 2 s at the 4 ms control period needs."""


def _solve(m: CartesianMotion, *, keep: bool = True) -> Trajectory | MotionSummary:
    """The motion's samples and findings (`keep`), or its summary: the same findings."""
    robot, opt, kind, path, q0, T0 = m.robot, m.options, m.kind, m.path, m.q_start, m.T_start
    if m.profile is None:  # already there
        traj = _result(
            robot,
            np.zeros(1),
            q0[None],
            np.zeros((1, robot.dof)),
            T0[None],
            list(m.findings),
            opt,
            opt.dt,
            kind,
            path,
            0.0,
        )
        return traj if keep else traj.summary()
    # one sample per control period, or fewer, evenly spaced, over a very slow motion
    intervals, h = sample_spacing(m.steps, opt)
    N = intervals + 1
    chunk = SOLVE_CHUNK if keep else CHECK_CHUNK
    if N > chunk:
        return _solve_in_chunks(m, h, N, chunk, keep=keep)
    traj = _solve_whole(m, h, N, keep=keep)
    return traj if keep else traj.summary()


def _path_samples(m: CartesianMotion, lo: int, hi: int, h: float, N: int):
    """Times, path parameter, its rate, target poses and twists of samples lo..hi-1 of N."""
    R0, R1 = m.T_start[:3, :3], m.T_target[:3, :3]
    w = m.rotation
    theta = float(np.linalg.norm(w))
    t = np.arange(lo, hi) * h
    s, sd, _ = m.profile.sample(t)
    if hi == N:
        s[-1] = 1.0
    n = hi - lo
    targets = np.zeros((n, 4, 4))
    targets[:, 3, 3] = 1.0
    targets[:, :3, 3] = m.path.point(s)
    targets[:, :3, :3] = slerp(R0, R1, s) if theta > 1e-12 else R0
    if m.robot.full_pose and m.kind == "LIN" and hi == N:
        targets[-1] = m.T_target  # exact target pose
    twist = np.zeros((n, 6))
    twist[:, :3] = m.path.tangent(s) * sd[:, None]
    twist[:, 3:] = (R0 @ w)[None, :] * sd[:, None]
    return t, targets, twist


def _rates(robot, J, sigma, v_task):
    """Joint rates J^-1 v (J^+ v for fewer task rows than joints) and which samples are
    regular (the others, exactly singular, are left zero)."""
    if J.shape[1] != J.shape[2]:
        return np.einsum("kij,kj->ki", np.linalg.pinv(J), v_task), np.ones(len(J), dtype=bool)
    regular = sigma > 1e-9
    qd = np.zeros((len(J), J.shape[2]))
    if regular.all():  # no copies of J for the common case
        qd = np.linalg.solve(J, v_task[..., None])[..., 0]
    elif regular.any():
        qd[regular] = np.linalg.solve(J[regular], v_task[regular][..., None])[..., 0]
    return qd, regular


def _poses_and_jacobians(robot, res, q):
    """(N, 4, 4) TCP poses and (N, m, n) task Jacobians at the `N` joint values `q` the IK
    `res` solved: those it computed on the way (closed forms), else ``robot.sample``."""
    J = res.jacobian
    if J is not None and len(J) == len(q) and J.shape[1] == len(robot.task_rows):
        return res.tcp, J
    if not len(q):
        return np.zeros((0, 4, 4)), np.zeros((0, len(robot.task_rows), robot.dof))
    return robot.sample(q)


def _solve_whole(m: CartesianMotion, h: float, N: int, *, keep: bool = True) -> Trajectory:
    """The trajectory of the motion's `N` samples `h` apart (sigma_min computed only where
    the findings take it from, see :func:`sigma_min_screened`; the samples' own when read);
    not `keep`: for its summary only."""
    robot, opt, kind, path, q0 = m.robot, m.options, m.kind, m.path, m.q_start
    findings = list(m.findings)
    t, targets, twist = _path_samples(m, 0, N, h, N)
    res = robot.ik_path(targets, q0)
    q = res.q
    if res.failed_at is not None:
        k = res.failed_at
        findings.append(_ik_failure_finding(robot, res, float(t[k]), kind))
        t, twist = t[:k], twist[:k]
        q = q[:k]
    tcp, J = _poses_and_jacobians(robot, res, q)
    # exact where the checks need it; the samples' own values when read (SigmaOnRead)
    sigma, exact = sigma_min_screened_with_mask(J, opt.singularity_threshold)
    # joint rates: the chapter's inverse velocity (3.12), q_dot = J^+ v, at every sample
    qd, regular = _rates(robot, J, sigma, twist[:, list(robot.task_rows)])
    if not regular.all():  # exactly singular samples: finite differences instead
        fd = np.gradient(q, h, axis=0) if len(q) > 1 else np.zeros_like(q)
        qd[~regular] = fd[~regular]
    if len(q):
        qd[-1] = 0.0 if res.failed_at is None else qd[-1]
        qd[0] = 0.0
    dev = _deviation(robot, q, path, tcp[:, :3, 3], opt.path_tolerance, exact=keep)
    stored = SigmaOnRead(robot, sigma, exact) if keep else None
    return _result(
        robot, t, q, qd, tcp, findings, opt, h, kind, path, dev, sigma=sigma, stored=stored
    )


def _solve_in_chunks(m: CartesianMotion, h: float, N: int, chunk: int, *, keep: bool):
    """:func:`_solve_whole` chunk by chunk (:data:`SOLVE_CHUNK`): the same samples (kept
    when `keep`) and findings."""
    robot, kind, q0 = m.robot, m.kind, m.q_start
    findings = list(m.findings)
    rows = list(robot.task_rows)
    checks = _StreamedChecks(m, h)
    out = None
    if keep:
        out = {
            "q": np.empty((N, robot.dof)),
            "qd": np.empty((N, robot.dof)),
            "qdd": np.empty((N, robot.dof)),
            "tcp": np.empty((N, 4, 4)),
            "sigma": np.empty(N),
            "exact": np.zeros(N, dtype=bool),
        }
    seed, lo, count = q0, 0, N
    while lo < N:
        hi = min(lo + chunk, N)
        # from the sample before on (solved again from itself: the same joint values), so
        # that the follower continues the branch it was on, and no chunk has one sample
        first = lo - 1 if lo else 0
        t, targets, twist = _path_samples(m, first, hi, h, N)
        res = robot.ik_path(targets, seed)
        k = len(targets) if res.failed_at is None else res.failed_at
        q = res.q[:k]
        tcp, J = _poses_and_jacobians(robot, res, q)
        skip = lo - first  # the sample before, already checked
        if res.failed_at is not None:
            k = max(k, skip)
            count = first + k
            findings.append(_ik_failure_finding(robot, res, float(t[k]), kind))
        q, tcp, J, twist = q[skip:k], tcp[skip:k], J[skip:k], twist[skip:k]
        if len(q):
            sigma, exact = sigma_min_screened_with_mask(J, m.options.singularity_threshold)
            qd, regular = _rates(robot, J, sigma, twist[:, rows])
        else:
            sigma, regular = np.zeros(0), np.zeros(0, dtype=bool)
            qd, tcp = np.zeros((0, robot.dof)), np.zeros((0, 4, 4))
        done = count <= hi
        if out is not None:
            out["tcp"][lo : lo + len(q)] = tcp
            if len(q):
                out["sigma"][lo : lo + len(q)], out["exact"][lo : lo + len(q)] = sigma, exact
        checks.feed(
            q,
            qd,
            regular,
            sigma,
            tcp[:, :3, 3],
            last=done,
            failed=res.failed_at is not None,
            out=out,
        )
        if done:
            break
        seed, lo = q[-1].copy(), hi
        # this chunk's arrays go before the next is solved (what is held is one chunk's)
        del res, targets, twist, q, qd, tcp, J, sigma, regular
    findings += checks.findings(findings)
    if out is None:
        q_end = checks.q_end if count else np.full(robot.dof, np.nan)
        duration = float(checks.t_end) if count else 0.0
        return MotionSummary(duration, q_end, tuple(findings), (kind,))
    return Trajectory(
        t=np.arange(count) * h,
        q=out["q"][:count],
        qd=out["qd"][:count],
        qdd=out["qdd"][:count],
        tcp=out["tcp"][:count],
        sigma_min=SigmaOnRead(robot, out["sigma"][:count], out["exact"][:count]),
        line=np.zeros(count, dtype=int),
        findings=tuple(findings),
        max_deviation=checks.deviation,
        kinds=(kind,),
    )


class _StreamedChecks:
    """The checks of :func:`_result` (and the rates' finishing of :func:`_solve_whole`) over
    samples fed chunk by chunk, with the same findings: what needs the samples around one
    (finite differences, the pairs of neighbours) waits for them; the worst values keep the
    first of equals, as argmax over all samples does; a stretch near a singularity may span
    chunks."""

    CARRY = 4
    """Samples kept from one chunk for the next: an exactly singular sample's rate is the
    finite difference of its neighbours' joint values, its acceleration that of its
    neighbours' rates."""

    def __init__(self, m: CartesianMotion, h: float):
        self.m, self.h = m, h
        self.robot, self.opt = m.robot, m.options
        self.buf = None  # q, qd, regular, sigma, p of samples g0 .. g0 + len - 1
        self.g0 = 0
        self.f = 0  # the first sample not checked yet
        self.velocity = None  # (ratio, k, i, value) of the worst so far
        self.acceleration = None
        self.jump = None  # (k, i, step) of the first
        self.speed = None  # (speed, k) of the fastest TCP pair
        self.deviation = 0.0
        self.open = None  # [start, k_min, sigma_min, q_min] of a stretch near a singularity
        self.stretches = []
        self.q_end = None
        self.t_end = 0.0

    def feed(self, q, qd, regular, sigma, p, *, last, failed, out=None):
        new = (q, qd, regular, sigma, p)
        if self.buf is None:
            self.buf = new
        else:
            self.buf = tuple(np.concatenate([a, b]) for a, b in zip(self.buf, new, strict=True))
        q, qd, regular, sigma, p = self.buf
        g0, n, h = self.g0, len(q), self.h
        g1 = g0 + n
        if n:
            self.q_end, self.t_end = q[-1].copy(), (g1 - 1) * h
        end = g1 if last else g1 - 2  # samples checked now: f .. end - 1
        if end > self.f:
            self._check(q, qd, regular, sigma, p, g0, g1, end, last, failed, out)
        keep = max(0, min(n, g1 - (end - 2)) if not last else 0)
        self.buf = tuple(a[n - keep :] for a in self.buf)
        self.g0 = g1 - keep
        self.f = max(self.f, end)

    def _check(self, q, qd, regular, sigma, p, g0, g1, end, last, failed, out):
        robot, opt, h = self.robot, self.opt, self.h
        n = len(q)
        qd = qd.copy()
        # the rates as _solve_whole finishes them: finite differences at exactly singular
        # samples (np.gradient's formulas), zero at the start and, unless cut short, the end
        for j in np.flatnonzero(~regular):
            g = g0 + j
            if last and g1 == 1:
                qd[j] = 0.0
            elif g == 0:
                qd[j] = (q[j + 1] - q[j]) / h
            elif last and g == g1 - 1:
                qd[j] = (q[j] - q[j - 1]) / h
            elif j + 1 < n and j >= 1:
                qd[j] = (q[j + 1] - q[j - 1]) / (2.0 * h)
        if g0 == 0 and n:
            qd[0] = 0.0
        if last and not failed and n:
            qd[-1] = 0.0
        a, b = self.f - g0, end - g0  # the samples checked now, in the buffer
        qdd = np.empty((b - a, q.shape[1]))
        if last and g1 == 1:
            qdd[:] = 0.0
        else:
            lo, hi = max(a, 1), min(b, n - 1)
            if hi > lo:
                qdd[lo - a : hi - a] = (qd[lo + 1 : hi + 1] - qd[lo - 1 : hi - 1]) / (2.0 * h)
            if g0 + a == 0:
                qdd[0] = (qd[1] - qd[0]) / h
            if last and b == n:
                qdd[-1] = (qd[n - 1] - qd[n - 2]) / h
        if out is not None:
            sl = slice(g0 + a, g0 + b)
            out["q"][sl], out["qd"][sl], out["qdd"][sl] = q[a:b], qd[a:b], qdd
        total_at_least_two = g1 >= 2
        if not total_at_least_two:
            self._singular(q, sigma, g0, a, b, last)
            return
        # pairs k, k + 1 for k in a .. c - 1
        c = min(b, n - 1)
        if c > a:
            k, i, ratio, value = worst_velocity(robot, q[a : c + 1], qd[a:c], h)
            if self.velocity is None or ratio > self.velocity[0]:
                self.velocity = (ratio, g0 + a + k, i, value)
            if self.jump is None:
                jump = first_jump(robot, q[a : c + 1], opt)
                if jump is not None:
                    self.jump = (g0 + a + jump[0], jump[1], jump[2])
            self.deviation = max(
                self.deviation,
                _deviation(
                    robot,
                    q[a : c + 1],
                    self.m.path,
                    p[a : c + 1],
                    opt.path_tolerance,
                    exact=out is not None,
                ),
            )
            if opt.reduced_speed:
                speed = np.linalg.norm(np.diff(p[a : c + 1], axis=0), axis=1) / h
                k = int(np.argmax(speed))
                if self.speed is None or speed[k] > self.speed[0]:
                    self.speed = (float(speed[k]), g0 + a + k)
        k, i, ratio, value = worst_acceleration(robot, qdd)
        if self.acceleration is None or ratio > self.acceleration[0]:
            self.acceleration = (ratio, g0 + a + k, i, value)
        self._singular(q, sigma, g0, a, b, last)

    def _singular(self, q, sigma, g0, a, b, last):
        """The stretches of samples a .. b - 1 under the singularity threshold, joined to the
        one open at the end of the samples before."""
        below = sigma[a:b] < self.opt.singularity_threshold
        if self.open is not None and (b == a or not below[0]):
            self._close(g0 + a - 1)
        for ra, rb in true_runs(below):
            k = ra + int(np.argmin(sigma[a + ra : a + rb]))
            s = float(sigma[a + k])
            if ra == 0 and self.open is not None:
                if s < self.open[2]:
                    self.open[1:] = [g0 + a + k, s, q[a + k].copy()]
            else:
                self.open = [g0 + a + ra, g0 + a + k, s, q[a + k].copy()]
            if rb < b - a:
                self._close(g0 + a + rb - 1)
        if last and self.open is not None:
            self._close(g0 + b - 1)

    def _close(self, g_last):
        start, k, _, q_worst = self.open
        self.stretches.append((start, g_last, k, q_worst))
        self.open = None

    def findings(self, before) -> list[Finding]:
        """The findings, in :func:`_result`'s order (`before`: what was found already)."""
        robot, opt, h, kind = self.robot, self.opt, self.h, self.m.kind
        out = []
        if self.velocity is not None and self.velocity[0] > 1.0 + 1e-6:
            ratio, k, i, value = self.velocity
            out.append(joint_velocity_finding(robot, i, value, ratio, float(k * h)))
        if (
            self.acceleration is not None
            and self.acceleration[0] > 1.0 + 1e-6
            and (self.velocity is not None)
        ):
            ratio, k, i, value = self.acceleration
            out.append(joint_acceleration_finding(robot, i, value, ratio, float(k * h)))
        if self.jump is not None:
            k, i, step = self.jump
            out.append(configuration_change_finding(robot, i, step, float((k + 1) * h)))
        for start, g_last, k, q_worst in self.stretches:
            out.append(
                singularity_finding(
                    robot,
                    q_worst,
                    float(k * h),
                    float(start * h),
                    float(g_last * h),
                    opt,
                    "error",
                    kind,
                )
            )
        if self.deviation > opt.path_tolerance:
            out.append(_deviation_finding(kind, self.deviation, opt))
        if self.speed is not None and opt.reduced_speed:
            speed, k = self.speed
            if speed > opt.reduced_speed_limit * 1.001 and not any(
                f.code == "tcp-speed" for f in list(before) + out
            ):
                out.append(_t1_speed_finding(kind, speed, float(k * h), opt))
        return out


def _deviation(robot, q, path, p, tolerance, *, exact: bool = True) -> float:
    """Largest distance from the path of the TCP at the joint-space midpoints between samples
    (where a controller interpolating joints linearly between IK points would put it).

    Computed by FK where it could matter; elsewhere bounded from above without FK: the TCP at
    the joint midpoint is within M/8 (sum |dq_i|)^2 of the midpoint of the chord between the
    two samples (Taylor, with |d2p/dqi dqj| <= M = :attr:`Robot.curvature_bound`), and the
    chord midpoint is within its own distance of the path.

    Not `exact` (for the finding only, as a check's summary needs): FK only where the bound is
    over the tolerance, a bound under it otherwise (the same finding: the largest distance,
    when over the tolerance, is at a sample whose bound is over it too, from the same FK).
    """
    if len(q) < 2:
        return 0.0
    step = np.abs(np.diff(q, axis=0)).sum(axis=1)
    bound = path.distance(0.5 * (p[1:] + p[:-1])) + robot.curvature_bound / 8.0 * step**2
    fk = bound > (0.1 if exact else 1.0) * tolerance
    worst = float(np.max(bound[~fk])) if (~fk).any() else 0.0
    if fk.any():
        mid = 0.5 * (q[1:][fk] + q[:-1][fk])
        # never one configuration alone: the batch's numbers whatever the count (a motion
        # checked in chunks has the same worst)
        p_mid = robot.fk_positions(np.vstack([mid, mid[-1:]]))[:-1]
        worst = max(worst, float(np.max(path.distance(p_mid))))
    return worst


def _ik_failure_finding(robot, res, time, kind) -> Finding:
    if res.reason == "joint-limit":
        i = res.joint
        return Finding(
            "joint-limit",
            "error",
            f"{kind} path leaves the limits of joint {robot.joint_names[i]} at t={time:.3f}s",
            time=time,
            data={"joint": robot.joint_names[i]},
        )
    return Finding(
        "unreachable",
        "error",
        f"{kind} path leaves the workspace at t={time:.3f}s (no IK solution, residual "
        f"{res.residual * 1e3:.2f} mm)",
        time=time,
        data={"residual": res.residual},
    )


def _result(robot, t, q, qd, tcp, findings, opt, h, kind, path, dev, *, sigma=None, stored=None):
    """The trajectory of samples `h` [s] apart, with every check. `sigma`: sigma_min where
    the checks take it from (else computed at every sample); `stored`: the trajectory's own
    (a :class:`~.trajectory.SigmaOnRead`), when not these."""
    if sigma is None:
        tcp, sigma = sample_kinematics(robot, q)
    qdd = np.gradient(qd, h, axis=0) if len(t) > 1 else np.zeros_like(qd)
    findings = list(findings)
    if len(t):
        findings += limit_rate_findings(robot, t, q, qd, qdd, h)
        # a branch change is a jump of 0.2 rad, however far apart the samples of a slow motion
        findings += jump_findings(robot, t, q, opt)
        findings += singularity_findings(robot, t, q, sigma, opt, severity="error", what=kind)
    if dev > opt.path_tolerance:
        findings.append(_deviation_finding(kind, dev, opt))
    if opt.reduced_speed and len(t) > 1:
        speed = np.linalg.norm(np.diff(tcp[:, :3, 3], axis=0), axis=1) / h
        k = int(np.argmax(speed))
        if speed[k] > opt.reduced_speed_limit * 1.001 and not any(
            f.code == "tcp-speed" for f in findings
        ):
            findings.append(_t1_speed_finding(kind, float(speed[k]), float(t[k]), opt))
    return Trajectory(
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        tcp=tcp,
        sigma_min=sigma if stored is None else stored,
        line=np.zeros(len(t), dtype=int),
        findings=tuple(findings),
        max_deviation=dev,
        kinds=(kind,),
    )


def _deviation_finding(kind, dev, opt) -> Finding:
    return Finding(
        "path-deviation",
        "warning",
        f"{kind}: the TCP deviates up to {dev * 1e3:.3f} mm from the path between samples "
        f"(tolerance {opt.path_tolerance * 1e3:.3f} mm): use a shorter control period or "
        "a lower speed",
        data={"deviation": dev},
    )


def _t1_speed_finding(kind, speed, time, opt) -> Finding:
    return Finding(
        "tcp-speed",
        "error",
        f"{kind}: TCP at {speed * 1e3:.0f} mm/s, over the T1 limit of "
        f"{opt.reduced_speed_limit * 1e3:.0f} mm/s",
        time=time,
        data={"speed": speed},
    )
