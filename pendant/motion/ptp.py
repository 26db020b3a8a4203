"""Synchronized point-to-point motion (the chapter's figure 3.9)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..errors import InvalidInputError
from ..findings import Finding
from .checks import joint_limit_finding, sample_kinematics, singularity_findings
from .profile import Trapezoid
from .protocol import Kinematics
from .trajectory import MotionOptions, Trajectory

__all__ = ["plan_ptp", "ptp_profile"]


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
    v = robot.velocity_limits * velocity
    a = robot.acceleration_limits * acceleration
    mag = np.abs(dq)
    moving = mag > 1e-12
    if not np.any(moving):
        return Trapezoid(0.0, 1.0, 1.0), None
    vs = float(np.min(v[moving] / mag[moving]))
    as_ = float(np.min(a[moving] / mag[moving]))
    own = [
        Trapezoid(float(mag[i]), float(v[i]), float(a[i])).natural_duration if moving[i] else 0
        for i in range(len(dq))
    ]
    return Trapezoid(1.0, vs, as_), int(np.argmax(own))


def plan_ptp(
    robot: Kinematics,
    q_start,
    q_target,
    *,
    velocity: float = 1.0,
    acceleration: float = 1.0,
    options: MotionOptions | None = None,
) -> Trajectory:
    """Synchronized PTP from `q_start` to `q_target` [rad or m].

    Args:
        velocity: Fraction of every axis' velocity limit, in (0, 1].
        acceleration: Fraction of every axis' acceleration limit, in (0, 1].

    The duration is rounded up to whole control periods (the profile is stretched, which only
    lowers speeds and accelerations). Targets outside the joint limits give a 'joint-limit'
    error finding and a trajectory that stops at the start.
    """
    opt = options or MotionOptions()
    q0 = robot.check_q(q_start, "q_start")
    q1 = robot.check_q(q_target, "q_target")
    for name, frac in (("velocity", velocity), ("acceleration", acceleration)):
        if not (0 < frac <= 1) or not math.isfinite(frac):
            raise InvalidInputError(f"must be a fraction in (0, 1], got {frac}", argument=name)
    findings = []
    outside = np.flatnonzero((q1 < robot.lower_limits - 1e-9) | (q1 > robot.upper_limits + 1e-9))
    if outside.size:
        for i in outside:
            findings.append(joint_limit_finding(robot, int(i), float(q1[i]), time=0.0))
        return _still(robot, q0, opt, tuple(findings))
    dq = q1 - q0
    profile, lead = ptp_profile(robot, dq, velocity, acceleration)
    n_steps = max(1, math.ceil(profile.natural_duration / opt.dt - 1e-9))
    profile = profile.stretched_to(n_steps * opt.dt)
    t = np.arange(n_steps + 1) * opt.dt
    s, sd, sdd = profile.sample(t)
    q = q0 + s[:, None] * dq
    q[-1] = q1
    qd = sd[:, None] * dq
    qdd = sdd[:, None] * dq
    traj = _finish(robot, t, q, qd, qdd, opt, tuple(findings), kind="PTP")
    if opt.reduced_speed:
        traj = _limit_tcp_speed(robot, traj, q0, q1, velocity, acceleration, opt)
    return traj


def _limit_tcp_speed(robot, traj, q0, q1, velocity, acceleration, opt) -> Trajectory:
    """In T1 a PTP is slowed until the TCP stays under the reduced-speed limit."""
    peak = float(np.max(traj.tcp_speed)) if len(traj) > 1 else 0.0
    if peak <= opt.reduced_speed_limit:
        return traj
    # time scaling by f divides every TCP speed by f; aim 2 % under the limit, since the
    # peak is measured between samples, and re-check (rounding to control periods moves it)
    plain = replace(opt, reduced_speed=False)
    factor, slower = 1.0, traj
    for _ in range(5):
        factor *= float(np.max(slower.tcp_speed)) / (0.98 * opt.reduced_speed_limit)
        slower = plan_ptp(
            robot,
            q0,
            q1,
            velocity=velocity / factor,
            acceleration=acceleration / factor**2,
            options=plain,
        )
        if float(np.max(slower.tcp_speed)) <= 0.98 * opt.reduced_speed_limit:
            break
    note = Finding(
        "tcp-speed",
        "warning",
        f"PTP would move the TCP at {peak * 1e3:.0f} mm/s, over the T1 limit of "
        f"{opt.reduced_speed_limit * 1e3:.0f} mm/s: slowed by a factor {factor:.2f}",
        time=0.0,
        data={"peak_speed": peak, "factor": factor},
    )
    return slower.with_findings((note,))


def _still(robot, q0, opt, findings) -> Trajectory:
    t = np.zeros(1)
    return _finish(
        robot,
        t,
        q0[None],
        np.zeros((1, robot.dof)),
        np.zeros((1, robot.dof)),
        opt,
        findings,
        kind="PTP",
    )


def _finish(robot, t, q, qd, qdd, opt, findings, *, kind) -> Trajectory:
    tcp, sigma = sample_kinematics(robot, q)
    findings = tuple(findings) + tuple(singularity_findings(robot, t, q, sigma, opt))
    return Trajectory(
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        tcp=tcp,
        sigma_min=sigma,
        line=np.zeros(len(t), dtype=int),
        findings=findings,
        kinds=(kind,),
    )
