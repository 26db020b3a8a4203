"""Synchronized point-to-point motion (the chapter's figure 3.9).

A PTP is stored as what it is (:class:`PtpTrajectory`): its two configurations and the one
profile every axis follows, sampled at the control period only when asked. Its checks need
no samples where the mathematics answers: joint limits are those of its endpoints, velocity
and acceleration those of the synchronized trapezoid; the singularity and T1 checks evaluate
the kinematics along its straight joint-space path (:func:`singular_stretches`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InvalidInputError
from ..findings import Finding
from .checks import (
    joint_limit_finding,
    sample_kinematics,
    sigma_min_of,
    singularity_finding,
    true_runs,
)
from .profile import Trapezoid
from .protocol import Kinematics
from .trajectory import MotionOptions, MotionSummary, Trajectory, WithFindings, sample_spacing

__all__ = [
    "plan_ptp",
    "ptp_profile",
    "ptp_trajectory",
    "PtpTrajectory",
    "singular_stretches",
    "SIGMA_SLOPE",
]

_GRID = 0.1
"""First spacing of the singularity check along a PTP [rad or m of joint motion, l1]."""

SIGMA_SLOPE = 2.0
"""Assumed bound of |d sigma_min / d q_i| (rad or m), as a multiple of the robot's
:attr:`~Kinematics.curvature_bound` M, by which the PTP check decides the control periods
between two samples. The proven bound (Weyl: sigma_min changes no faster than the Jacobian,
whose derivatives are lever arms no longer than M, giving sqrt(n (M^2 + 1))) is 3 to 5 M and
would cost as many samples as checking every period. Measured on 5000 random configurations
of each shipped robot, the steepest is 0.85 M (UR3; UR5 0.66 M, panda 0.26 M), so 2 M leaves
a factor of 2.35; two samples that differ by more than it allows are refined anyway, and
``tests/test_bounds.py`` compares the check with checking every period."""


def ptp_profile(robot: Kinematics, dq: np.ndarray, velocity: float, acceleration: float):
    """The one normalised profile s(t) in [0, 1] shared by every axis of a synchronized PTP.

    Axis i moves dq_i * s(t). Its speed is |dq_i| * sdot and its acceleration |dq_i| * sddot,
    so the fastest profile that keeps every axis within `velocity` and `acceleration` (fractions
    of its limits) has sdot_max = min_i v_i / |dq_i| and sddot_max = min_i a_i / |dq_i|: the
    axis that needs the longest time leads, the others are slowed to finish with it (fig. 3.9:
    t = dq_m / qdot_m, qdot_i = dq_i / t).

    Returns:
        (profile, leading_axis): a :class:`Trapezoid` over distance 1, and the index of the axis
        whose own time-optimal motion takes longest (None when nothing moves).
    """
    # per axis, in floats: a handful of axes, planned for every PTP of a program
    vs = as_ = math.inf
    lead, longest = None, -1.0
    limits = zip(robot.velocity_limits.tolist(), robot.acceleration_limits.tolist(), strict=True)
    for i, (d, (v_lim, a_lim)) in enumerate(zip(np.asarray(dq).tolist(), limits, strict=True)):
        m = abs(d)
        if not m > 1e-12:
            continue
        v, a = v_lim * velocity, a_lim * acceleration
        vs, as_ = min(vs, v / m), min(as_, a / m)
        cruise = min(v, math.sqrt(m * a))  # the axis' own time-optimal trapezoid
        own = m / cruise + cruise / a
        if own > longest:
            lead, longest = i, own
    if lead is None:
        return Trapezoid(0.0, 1.0, 1.0), None
    return Trapezoid(1.0, vs, as_), lead


@dataclass(frozen=True, eq=False)
class PtpTrajectory(WithFindings):
    """A synchronized PTP, stored as its endpoints and profile: q(t) = q_start + s(t) dq.

    It reads like a :class:`Trajectory` of one sample per control period (``at``, ``duration``,
    ``findings``, ``sampled()`` for the samples themselves), with memory that does not depend
    on how long it lasts.
    """

    robot: Kinematics
    """The robot it moves (with its tool)."""
    q_start: np.ndarray
    """(n,) start [rad or m]."""
    q_target: np.ndarray
    """(n,) end [rad or m] (the start, for a PTP refused at its target)."""
    profile: Trapezoid
    """s(t) over distance 1 (distance 0 when nothing moves), stretched to ``steps * dt``."""
    dt: float
    """Control period [s]."""
    steps: int
    """Control periods it lasts (0: a single sample at rest)."""
    findings: tuple[Finding, ...] = ()
    line: int = 0
    """Program line (0 when not from a program)."""
    checked_samples: int = 0
    """Configurations at which its checks evaluated the kinematics (Jacobian and singular
    values; a TCP position alone, for the T1 speed, counts a quarter)."""

    kinds = ("PTP",)
    segment_starts = (0,)
    max_deviation = 0.0

    def __len__(self) -> int:
        return self.steps + 1

    @property
    def sample_count(self) -> int:
        """Samples at the control period."""
        return self.steps + 1

    @property
    def duration(self) -> float:
        """[s]"""
        return self.steps * self.dt

    @property
    def q_end(self) -> np.ndarray:
        """(n,) joint values at the end [rad or m]."""
        return self.q_target

    def with_line(self, line: int) -> PtpTrajectory:
        """The PTP with its findings attributed to program `line`."""
        return replace(self, line=line, findings=tuple(f.at(line=line) for f in self.findings))

    def with_findings(self, findings) -> PtpTrajectory:
        """The PTP with `findings` added after its own."""
        return replace(self, findings=self.findings + tuple(findings))

    def summary(self) -> MotionSummary:
        """What remains of it once checked: duration, end configuration, findings."""
        return MotionSummary(self.duration, self.q_target, self.findings, self.kinds)

    def at(self, t: float) -> np.ndarray:
        """(n,) joint values at time `t` [s]: linear between the control periods around it,
        as :meth:`Trajectory.at` between its samples (clamped to the start and the end)."""
        n = self.steps
        if n == 0:
            return self.q_start.copy()
        dt = self.dt
        k = int(t // dt) if t > 0 else 0
        if k * dt > t:  # t // dt may round up at a sample
            k -= 1
        elif (k + 1) * dt <= t:
            k += 1
        k = min(max(k, 0), n - 1)
        t0, t1 = k * dt, (k + 1) * dt
        w = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
        q0, q1 = self.q_start, self.q_target
        dq = q1 - q0
        p = self.profile
        qa = q0 + p.position(t0) * dq
        if w == 0.0:
            return qa
        qb = q1 if k + 1 == n else q0 + p.position(t1) * dq
        return (1 - w) * qa + w * qb

    def sampled(self, max_samples: int | None = None) -> Trajectory:
        """The samples: one per control period, or at most `max_samples` (>= 2) of them,
        evenly spread, the first and the last always among them."""
        n = self.steps
        dof = len(self.q_start)
        if n == 0:
            k = np.zeros(1, dtype=int)
        elif max_samples is None or n + 1 <= max_samples:
            k = np.arange(n + 1)
        else:
            k = np.unique(np.linspace(0, n, max(2, max_samples)).round().astype(int))
        t = k * self.dt
        if n == 0:
            q, qd, qdd = self.q_start[None].copy(), np.zeros((1, dof)), np.zeros((1, dof))
        else:
            dq = self.q_target - self.q_start
            s, sd, sdd = self.profile.sample(t)
            q = self.q_start + s[:, None] * dq
            q[-1] = self.q_target
            qd = sd[:, None] * dq
            qdd = sdd[:, None] * dq
        tcp, sigma = sample_kinematics(self.robot, q)
        return Trajectory(
            t=t,
            q=q,
            qd=qd,
            qdd=qdd,
            tcp=tcp,
            sigma_min=sigma,
            line=np.full(len(t), self.line, dtype=int),
            findings=self.findings,
            kinds=self.kinds,
        )


def plan_ptp(
    robot: Kinematics,
    q_start,
    q_target,
    *,
    velocity: float = 1.0,
    acceleration: float = 1.0,
    options: MotionOptions | None = None,
) -> Trajectory:
    """Synchronized PTP from `q_start` to `q_target` [rad or m], sampled: one sample per
    control period (at most ``options.max_samples``, spread evenly over a longer PTP).

    Args:
        velocity: Fraction of every axis' velocity limit, in (0, 1].
        acceleration: Fraction of every axis' acceleration limit, in (0, 1].

    The duration is rounded up to whole control periods (the profile is stretched, which only
    lowers speeds and accelerations). Targets outside the joint limits give a 'joint-limit'
    error finding and a trajectory that stops at the start. See :func:`ptp_trajectory` for
    the PTP without its samples.
    """
    opt = options or MotionOptions()
    ptp = ptp_trajectory(
        robot, q_start, q_target, velocity=velocity, acceleration=acceleration, options=opt
    )
    return ptp.sampled(opt.max_samples)


def ptp_trajectory(
    robot: Kinematics,
    q_start,
    q_target,
    *,
    velocity: float = 1.0,
    acceleration: float = 1.0,
    options: MotionOptions | None = None,
) -> PtpTrajectory:
    """Synchronized PTP from `q_start` to `q_target` [rad or m], checked, without its samples
    (:class:`PtpTrajectory`); arguments as :func:`plan_ptp`."""
    opt = options or MotionOptions()
    q0 = robot.check_q(q_start, "q_start")
    q1 = robot.check_q(q_target, "q_target")
    for name, frac in (("velocity", velocity), ("acceleration", acceleration)):
        if not (0 < frac <= 1) or not math.isfinite(frac):
            raise InvalidInputError(f"must be a fraction in (0, 1], got {frac}", argument=name)
    outside = np.flatnonzero((q1 < robot.lower_limits - 1e-9) | (q1 > robot.upper_limits + 1e-9))
    if outside.size:
        findings = [joint_limit_finding(robot, int(i), float(q1[i]), time=0.0) for i in outside]
        return _checked(robot, q0, q0, Trapezoid(0.0, 1.0, 1.0), 0, opt, tuple(findings))
    dq = q1 - q0
    profile, steps = _timed(robot, dq, velocity, acceleration, opt)
    note, positions = (), 0
    if opt.reduced_speed:
        profile, steps, note, positions = _limit_tcp_speed(
            robot, q0, q1, dq, profile, steps, velocity, acceleration, opt
        )
    ptp = _checked(robot, q0, q1, profile, steps, opt, (), note)
    if positions:  # a TCP position costs about a quarter of a singularity check
        ptp = replace(ptp, checked_samples=ptp.checked_samples + positions // 4)
    return ptp


def _timed(robot, dq, velocity, acceleration, opt) -> tuple[Trapezoid, int]:
    """The PTP's profile, stretched to whole control periods, and their number."""
    profile, _ = ptp_profile(robot, dq, velocity, acceleration)
    n_steps = max(1, math.ceil(profile.natural_duration / opt.dt - 1e-9))
    return profile.stretched_to(n_steps * opt.dt), n_steps


def _checked(robot, q0, q1, profile, steps, opt, findings, note=()) -> PtpTrajectory:
    """The PTP with its singularity findings (warnings: a PTP just passes by), after
    `findings` and before `note`."""
    stretches, evaluated = singular_stretches(
        robot,
        q0,
        q1,
        profile,
        steps,
        opt.dt,
        threshold=opt.singularity_threshold,
        max_samples=opt.max_samples,
    )
    sing = []
    for first, stop, worst in stretches:
        q_worst = _q_at_steps(q0, q1, profile, steps, opt.dt, np.array([worst]))[0]
        dt = opt.dt
        sing.append(
            singularity_finding(robot, q_worst, worst * dt, first * dt, (stop - 1) * dt, opt)
        )
    return PtpTrajectory(
        robot,
        q0,
        q1,
        profile,
        opt.dt,
        steps,
        findings=findings + tuple(sing) + tuple(note),
        checked_samples=evaluated,
    )


def _q_at_steps(q0, q1, profile, steps, dt, k: np.ndarray) -> np.ndarray:
    """(len(k), n) joint values at control periods `k` (as :meth:`PtpTrajectory.sampled`)."""
    if steps == 0:
        return np.repeat(q0[None], len(k), axis=0)
    s, _, _ = profile.sample(k * dt)
    q = q0 + s[:, None] * (q1 - q0)
    q[k == steps] = q1
    return q


def singular_stretches(
    robot: Kinematics,
    q_start: np.ndarray,
    q_end: np.ndarray,
    profile: Trapezoid,
    steps: int,
    dt: float,
    *,
    threshold: float,
    max_samples: int,
) -> tuple[list[tuple[int, int, int]], int]:
    """The stretches of a PTP's control-period samples (q_start + s(k dt) (q_end - q_start),
    k = 0..steps, the last one q_end) with sigma_min under `threshold`, without evaluating the
    kinematics at every sample.

    sigma_min is evaluated on a grid of about one sample per 0.1 (rad or m, l1 norm) of joint
    motion (axes sigma_min does not depend on do not count, see :func:`_free_axes`), then between
    neighbours k_a < k_b until each interval is decided: with a slope of at most
    L = :data:`SIGMA_SLOPE` M per unit of joint motion, every sample between two with sigma_a,
    sigma_b a joint distance g apart lies within (sigma_a + sigma_b -+ L g) / 2. An interval is
    above the threshold when the lower bound is, below it when the upper bound is (and the
    lower bound is above the stretch's worst sample); anything else is halved, down to
    neighbouring samples. The stretches, their ends and their worst samples are therefore those
    of sampling every control period, while a PTP away from singularities (sigma_min over
    about 0.15) costs one grid and one Cholesky factorisation. At most `max_samples`
    configurations are evaluated; beyond (a PTP creeping along a singularity), undecided
    intervals take the values at their ends.

    Returns:
        ([(first, stop, worst), ...], evaluated): sample indices of each stretch (`stop` one
        past its last sample, `worst` its smallest sigma_min), and the number of
        configurations evaluated.
    """
    n = steps
    dq = q_end - q_start
    dist = float(np.sum(np.abs(dq)[~_free_axes(robot)]))
    slope = SIGMA_SLOPE * robot.curvature_bound

    def configurations(k: list[int]) -> tuple[np.ndarray, np.ndarray]:
        if not n:
            s = np.zeros(len(k))
        elif len(k) <= 16:  # a few: in floats; many: in arrays
            s = np.array([profile.position(i * dt) for i in k])
        else:
            s = profile.sample(np.asarray(k) * dt)[0]
        q = q_start + s[:, None] * dq
        if k[-1] == n:
            q[-1] = q_end
        return s, q

    if n == 0 or dist == 0.0:
        _, q = configurations([0])
        _, J = robot.sample(q)
        if sigma_min_of(J)[0] < threshold:
            return [(0, n + 1, 0)], 1
        return [], 1
    # a grid even in joint motion (in s, not in time: the ramps move less)
    m = min(n, max(1, math.ceil(dist / _GRID)))
    ks = sorted({0, n, *(min(n, round(profile.time_at(i / m) / dt)) for i in range(1, m))})
    s, q = configurations(ks)
    _, J = robot.sample(q)
    evaluated = len(ks)
    # the common case first: every grid sample clear of the threshold by more than the
    # largest slack, shown by one Cholesky factorisation of J J^T - c^2 I per sample
    if J.shape[2] >= J.shape[1]:
        c = threshold + 0.5 * slope * float(np.max(np.diff(s))) * dist + 1e-9
        JJt = J @ J.transpose(0, 2, 1)
        try:
            np.linalg.cholesky(JJt - (c * c) * np.eye(J.shape[1]))
            return [], evaluated
        except np.linalg.LinAlgError:
            pass
    ks = np.array(ks)
    sig = sigma_min_of(J)
    while True:
        a, b = ks[:-1], ks[1:]
        g = (s[1:] - s[:-1]) * dist
        slack = slope * g
        both = sig[:-1] + sig[1:]
        lipschitz = np.abs(sig[1:] - sig[:-1]) <= slack
        above = lipschitz & (both - slack >= 2 * threshold)
        below = lipschitz & (both + slack < 2 * threshold)
        if below.any():
            below &= _above_worst(sig, (both - slack) / 2, threshold)
        open_ = (b - a > 1) & ~(above | below)
        if not open_.any() or evaluated >= max_samples:
            break
        mids = (a[open_] + b[open_]) // 2
        mids = mids[: max(0, max_samples - evaluated)]
        s_new, q_new = configurations(mids.tolist())
        sig_new = sigma_min_of(robot.sample(q_new)[1])
        evaluated += len(mids)
        order = np.argsort(np.concatenate([ks, mids]), kind="stable")
        ks = np.concatenate([ks, mids])[order]
        s = np.concatenate([s, s_new])[order]
        sig = np.concatenate([sig, sig_new])[order]
    # a stretch is a run of evaluated samples under the threshold: two neighbours under it
    # are never separated by an interval decided above it, and an interval between one
    # under and one over it is refined down to neighbouring samples (or undecided at the cap)
    low = sig < threshold
    stretches = []
    for i, j in true_runs(low):
        worst = int(ks[i + int(np.argmin(sig[i:j]))])
        stretches.append((int(ks[i]), int(ks[j - 1]) + 1, worst))
    return stretches, evaluated


def _free_axes(robot: Kinematics) -> np.ndarray:
    """(n,) bool: the axes sigma_min does not depend on. The first: turning the whole arm
    about it (or shifting it along a prismatic one) turns (shifts) the TCP's Jacobian with it,
    which keeps its singular values, when the task rows are the whole twist or its position.
    The last, when revolute with the TCP on its axis (a flange's rotation: the tool frame):
    turning it moves no axis and not the TCP point, so no column of the Jacobian changes."""
    key = id(robot)
    known = _FREE_AXES.get(key)
    if known is not None and known[0] is robot:
        return known[1]
    n = robot.dof
    free = np.zeros(n, dtype=bool)
    rows = tuple(robot.task_rows)
    free[0] = not bool(robot.revolute[0]) or rows in ((0, 1, 2, 3, 4, 5), (0, 1, 2))
    if n > 1 and bool(robot.revolute[-1]):
        # the TCP's distance from the last axis is the same in every configuration: measure it
        # by turning that axis at two configurations between the limits
        lo, hi = robot.lower_limits, robot.upper_limits
        mid = np.where(np.isfinite(lo + hi), (lo + hi) / 2, 0.0)
        Q = np.array([mid, mid + 0.25 * np.where(np.isfinite(hi - lo), hi - lo, 1.0)])
        turned = Q.copy()
        turned[:, -1] += 1.0
        moved = np.linalg.norm(robot.fk_positions(Q) - robot.fk_positions(turned), axis=1)
        free[-1] = bool(np.max(moved) < 1e-12)
    if len(_FREE_AXES) > 64:
        _FREE_AXES.clear()
    _FREE_AXES[key] = (robot, free)
    return free


_FREE_AXES: dict[int, tuple[Kinematics, np.ndarray]] = {}
"""Per robot (with its tool): :func:`_free_axes`."""


def _above_worst(sig: np.ndarray, lower: np.ndarray, threshold: float) -> np.ndarray:
    """For each interval between evaluated samples: False when both ends are under the
    threshold and its lower bound is not above the worst evaluated sample of their stretch
    (an inner sample could be the worst), else True."""
    low = sig < threshold
    ok = np.ones(len(sig) - 1, dtype=bool)
    for i, j in true_runs(low):
        worst = float(np.min(sig[i:j]))
        ok[i : j - 1] = lower[i : j - 1] > worst
    return ok


def _limit_tcp_speed(robot, q0, q1, dq, profile, steps, velocity, acceleration, opt):
    """In T1 a PTP is slowed until the TCP stays under the reduced-speed limit. Returns its
    profile, control periods, the 'tcp-speed' warning (none when it is slow enough) and the
    number of TCP positions computed."""
    # |p_dot| <= M sum |q_dot_i| (every column of the position Jacobian is a lever arm <= M):
    # when that bound is under the limit, no sampled speed can exceed it
    peak_sdot = profile.cruise_speed / profile.stretch
    if robot.curvature_bound * float(np.sum(np.abs(dq))) * peak_sdot <= opt.reduced_speed_limit:
        return profile, steps, (), 0
    peak, computed = _peak_tcp_speed(robot, q0, q1, profile, steps, opt)
    if peak <= opt.reduced_speed_limit:
        return profile, steps, (), computed
    # time scaling by f divides every TCP speed by f; aim 2 % under the limit, since the
    # peak is measured between samples, and re-check (rounding to control periods moves it)
    factor, slower_peak = 1.0, peak
    for _ in range(5):
        factor *= slower_peak / (0.98 * opt.reduced_speed_limit)
        profile, steps = _timed(robot, dq, velocity / factor, acceleration / factor**2, opt)
        slower_peak, more = _peak_tcp_speed(robot, q0, q1, profile, steps, opt)
        computed += more
        if slower_peak <= 0.98 * opt.reduced_speed_limit:
            break
    note = Finding(
        "tcp-speed",
        "warning",
        f"PTP would move the TCP at {peak * 1e3:.0f} mm/s, over the T1 limit of "
        f"{opt.reduced_speed_limit * 1e3:.0f} mm/s: slowed by a factor {factor:.2f}",
        time=0.0,
        data={"peak_speed": peak, "factor": factor},
    )
    return profile, steps, (note,), computed


def _peak_tcp_speed(robot, q0, q1, profile, steps, opt) -> tuple[float, int]:
    """Largest TCP speed of the samples [m/s], by finite differences of their positions (as
    :attr:`Trajectory.tcp_speed` of :meth:`PtpTrajectory.sampled`; at most
    ``opt.max_samples`` of them over a slow PTP), and the number of positions computed.

    Every sample is computed: a bound on the path's speed between samples (its second
    derivative is at most M (sum |dq_i|)^2) decides too few of them near the flat top of a
    cruise to pay for itself."""
    intervals, _ = sample_spacing(steps, opt)
    if intervals == steps:
        k = np.arange(steps + 1)
    else:
        k = np.unique(np.linspace(0, steps, intervals + 1).round().astype(int))
    if len(k) < 2:
        return 0.0, 0
    p = robot.fk_positions(_q_at_steps(q0, q1, profile, steps, opt.dt, k))
    return float(np.max(np.linalg.norm(np.gradient(p, k * opt.dt, axis=0), axis=1))), len(k)
