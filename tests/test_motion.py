"""Motion: trapezoidal profiles, synchronized PTP, LIN and CIRC, and the checks along paths,
tested by their invariants."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pendant import Robot
from pendant.findings import Finding
from pendant.motion import (
    CircleDegenerateError,
    MotionOptions,
    Trajectory,
    Trapezoid,
    circle_through,
    plan_circ,
    plan_lin,
    plan_ptp,
)
from pendant.motion.checks import jump_findings


def codes(traj):
    return sorted({f.code for f in traj.findings})


# ---------------------------------------------------------------- trapezoid
@settings(max_examples=300, deadline=None)
@given(st.floats(1e-4, 10), st.floats(1e-2, 10), st.floats(1e-2, 50))
def test_trapezoid_goes_rest_to_rest_within_limits(distance, v, a):
    p = Trapezoid(distance, v, a)
    t = np.linspace(0, p.duration, 2001)
    s, sd, sdd = p.sample(t)
    assert s[0] == 0 and s[-1] == pytest.approx(distance, rel=1e-12)
    assert sd[0] == 0 and sd[-1] == pytest.approx(0, abs=1e-12)
    assert np.all(np.diff(s) >= -1e-12)
    assert sd.max() <= v * (1 + 1e-12)
    assert np.abs(sdd).max() <= a * (1 + 1e-12)
    assert p.triangular == (distance * a < v * v)
    if not p.triangular:
        assert sd.max() == pytest.approx(v)
    # the velocity integrates to the distance
    t = np.linspace(0, p.duration, 200001)
    assert np.trapezoid(p.sample(t)[1], t) == pytest.approx(distance, rel=1e-3)


def test_stretched_trapezoid_is_slower_with_the_same_shape():
    p = Trapezoid(1.0, 2.0, 4.0)
    q = p.stretched_to(2 * p.duration)
    assert q.duration == pytest.approx(2 * p.duration)
    t = np.linspace(0, p.duration, 101)
    np.testing.assert_allclose(q.sample(2 * t)[0], p.sample(t)[0], atol=1e-12)
    assert q.sample(2 * t)[1].max() == pytest.approx(p.sample(t)[1].max() / 2)


# ---------------------------------------------------------------- PTP (figure 3.9)
def test_ptp_axes_start_and_end_together_on_one_normalised_profile(irb120):
    q0 = np.radians([0, 0, 0, 0, 30, 0])
    q1 = np.radians([40, -20, 30, 150, -60, 200])  # axes with different limits
    traj = plan_ptp(irb120, q0, q1, velocity=0.8, acceleration=0.6)
    dq = q1 - q0
    s = (traj.q - q0) / dq  # one column per axis: all the same curve
    for i in range(1, 6):
        np.testing.assert_allclose(s[:, i], s[:, 0], atol=1e-12)
    np.testing.assert_allclose(traj.q[0], q0)
    np.testing.assert_allclose(traj.q[-1], q1)
    np.testing.assert_allclose(traj.qd[0], 0, atol=1e-12)
    np.testing.assert_allclose(traj.qd[-1], 0, atol=1e-12)
    # within every axis' programmed limits, and the leading axis reaches its own
    v_lim = 0.8 * irb120.velocity_limits
    a_lim = 0.6 * irb120.acceleration_limits
    assert np.all(np.abs(traj.qd) <= v_lim * (1 + 1e-9))
    assert np.all(np.abs(traj.qdd) <= a_lim * (1 + 1e-9))
    use_v = np.abs(traj.qd).max(axis=0) / v_lim
    use_a = np.abs(traj.qdd).max(axis=0) / a_lim
    assert max(use_v.max(), use_a.max()) > 0.97  # the leader is at its limit (up to rounding)
    # the duration is a whole number of control periods
    assert traj.duration / 0.004 == pytest.approx(round(traj.duration / 0.004))
    np.testing.assert_allclose(np.diff(traj.t), 0.004)


def test_ptp_leading_axis_is_the_one_needing_the_longest_time(irb120):
    from pendant.motion import ptp_profile

    dq = np.radians([10, 10, 10, 10, 10, 100])  # axis 6 is fast but has far to go
    _, lead = ptp_profile(irb120, dq, 1.0, 1.0)
    assert lead == 5
    dq = np.radians([90, 10, 10, 10, 10, 10])
    assert ptp_profile(irb120, dq, 1.0, 1.0)[1] == 0


def test_ptp_short_move_is_triangular(ur5):
    q0 = ur5.home.copy()
    traj = plan_ptp(ur5, q0, q0 + np.radians([1, 0, 0, 0, 0, 0]))
    peak = np.abs(traj.qd[:, 0]).max()
    assert peak < 0.5 * ur5.velocity_limits[0]  # never reaches cruise


def test_ptp_to_a_target_outside_the_limits_is_a_joint_limit_error(irb120):
    q1 = np.radians([0, 0, 100, 0, 0, 0])  # axis 3 upper limit is 70 deg
    traj = plan_ptp(irb120, irb120.home, q1)
    assert codes(traj) == ["joint-limit"]
    assert "joint_3" in traj.findings[0].message and "70.00" in traj.findings[0].message


def test_ptp_in_t1_keeps_the_tcp_under_250_mm_s(ur5):
    q0 = ur5.home.copy()
    q1 = q0 + np.radians([60, 20, -30, 0, 0, 0])
    fast = plan_ptp(ur5, q0, q1)
    assert fast.tcp_speed.max() > 0.5
    slow = plan_ptp(ur5, q0, q1, options=MotionOptions(reduced_speed=True))
    assert slow.tcp_speed.max() <= 0.25 + 1e-3
    assert "tcp-speed" in codes(slow) and slow.ok  # a warning: the motion was slowed


def test_ptp_rejects_bad_fractions(ur5):
    from pendant import InvalidInputError

    with pytest.raises(InvalidInputError, match="velocity"):
        plan_ptp(ur5, ur5.home, ur5.home, velocity=1.5)
    with pytest.raises(InvalidInputError, match="q_target"):
        plan_ptp(ur5, ur5.home, [0, 0])


# ---------------------------------------------------------------- LIN (3.16, 3.17)
def lin_target(robot, q, dp, rot=None):
    T = robot.fk(q)
    T[:3, 3] += dp
    if rot is not None:
        T[:3, :3] = pin.exp3(np.asarray(rot, float)) @ T[:3, :3]
    return T


@pytest.mark.parametrize("name", ["ur5", "irb120"])
def test_lin_stays_on_the_line_at_the_programmed_speed(name):
    robot = Robot.load(name)
    q0 = robot.home.copy() if name == "ur5" else np.radians([0, 10, 10, 0, 40, 0])
    T0 = robot.fk(q0)
    T1 = lin_target(robot, q0, [0.15, 0.1, -0.05])
    speed, acc = 0.2, 1.0
    traj = plan_lin(robot, q0, T1, speed=speed, acceleration=acc)
    assert traj.ok, traj.findings
    p = traj.tcp_position
    d = T1[:3, 3] - T0[:3, 3]
    # every sample on the line
    rel = p - T0[:3, 3]
    off = np.linalg.norm(rel - np.outer(rel @ d / (d @ d), d), axis=1)
    assert off.max() < 1e-8
    # between samples too (joint interpolation), within the default 0.1 mm
    assert traj.max_deviation < 1e-4
    # orientation constant, as in the chapter
    for T in traj.tcp[:: max(1, len(traj) // 20)]:
        assert np.linalg.norm(pin.log3(T[:3, :3].T @ T0[:3, :3])) < 1e-8
    # speed: reached in cruise, never exceeded; acceleration within the programmed value
    v = np.linalg.norm(np.diff(p, axis=0), axis=1) / 0.004
    assert v.max() <= speed * (1 + 1e-6)
    assert np.sum(v > 0.999 * speed) > 0.5 * len(v)
    a = np.abs(np.diff(v)) / 0.004
    assert a.max() <= acc * (1 + 1e-3)
    # start and end at rest, ends at the target
    assert np.abs(traj.qd[0]).max() == 0 and np.abs(traj.qd[-1]).max() == 0
    np.testing.assert_allclose(traj.tcp[-1], T1, atol=1e-9)
    # joint rates are J^-1 v (eq. 3.12)
    k = len(traj) // 2
    v_tcp = np.gradient(p, 0.004, axis=0)[k]
    np.testing.assert_allclose((robot.jacobian(traj.q[k]) @ traj.qd[k])[:3], v_tcp, atol=1e-5)


def test_lin_interpolates_orientation_by_slerp(ur5):
    q0 = ur5.home.copy()
    T0 = ur5.fk(q0)
    axis = np.array([0.0, 0.6, 0.8])
    T1 = lin_target(ur5, q0, [0.1, 0.0, 0.0], rot=0.5 * axis)
    traj = plan_lin(ur5, q0, T1, speed=0.1, acceleration=0.5)
    assert traj.ok
    frac = np.linalg.norm(traj.tcp_position - T0[:3, 3], axis=1) / 0.1
    for k in range(0, len(traj), 25):
        w = pin.log3(T0[:3, :3].T @ traj.tcp[k, :3, :3])
        # about one fixed axis, by the same fraction as the position
        np.testing.assert_allclose(T0[:3, :3] @ w, 0.5 * axis * frac[k], atol=1e-7)


def test_lin_in_a_user_frame_is_the_same_line_in_the_base(ur5):
    q0 = ur5.home.copy()
    frame = np.eye(4)
    frame[:3, :3] = pin.exp3(np.array([0.0, 0.0, 0.7]))
    frame[:3, 3] = [0.3, -0.2, 0.1]
    T_user = np.linalg.inv(frame) @ lin_target(ur5, q0, [0.1, 0.05, 0.0])
    a = plan_lin(ur5, q0, T_user, speed=0.1, acceleration=0.5, frame=frame)
    b = plan_lin(ur5, q0, frame @ T_user, speed=0.1, acceleration=0.5)
    np.testing.assert_allclose(a.q, b.q, atol=1e-12)


def test_lin_pure_reorientation(ur5):
    q0 = ur5.home.copy()
    T1 = lin_target(ur5, q0, [0, 0, 0], rot=[0, 0, 0.6])
    traj = plan_lin(ur5, q0, T1, speed=0.1, acceleration=0.5)
    assert traj.ok and traj.duration > 0.2
    assert np.abs(traj.tcp_position - traj.tcp_position[0]).max() < 1e-9


def test_lin_out_of_the_workspace_is_unreachable(ur5):
    q0 = ur5.home.copy()
    T1 = lin_target(ur5, q0, [1.5, 0, 0])
    traj = plan_lin(ur5, q0, T1, speed=0.25, acceleration=1.0)
    assert "unreachable" in codes(traj)
    f = next(f for f in traj.findings if f.code == "unreachable")
    assert 0 < f.time < 10
    assert traj.duration < f.time + 1e-9  # the trajectory stops where the path is lost


def test_lin_beyond_a_prismatic_stroke_is_a_joint_limit():
    robot = Robot.load("rtt_cylindrical")
    q0 = np.array([0.0, 0.2, 0.5])
    T1 = robot.fk(q0)
    T1[:3, 3] += [0.0, 0.0, 0.5]  # s2 would have to go to 0.7 m, its stroke ends at 0.6 m
    traj = plan_lin(robot, q0, T1, speed=0.1, acceleration=0.5)
    f = next(f for f in traj.findings if f.code == "joint-limit")
    assert f.data["joint"] == "s2"
    assert traj.q[:, 1].max() <= 0.6 + 1e-9


def test_lin_too_fast_for_the_joints_reports_the_slow_down_factor(ur5):
    q0 = ur5.home.copy()
    T1 = lin_target(ur5, q0, [0.2, 0.0, 0.0])
    traj = plan_lin(ur5, q0, T1, speed=3.0, acceleration=20.0)
    assert "unreachable" not in codes(traj) and "singularity" not in codes(traj)
    f = next(f for f in traj.findings if f.code == "joint-velocity")
    assert f.severity == "error" and f.data["factor"] > 1
    # running the segment that many times slower (speeds / F, accelerations / F^2) passes
    F = 1.01 * max(g.data["factor"] for g in traj.findings if g.code.startswith("joint-"))
    slow = plan_lin(ur5, q0, T1, speed=3.0 / F, acceleration=20.0 / F**2)
    assert slow.ok, slow.findings


def test_lin_through_a_wrist_singularity_is_flagged(irb120):
    # in the arm's plane (axes 1, 4, 6 at zero) the flange direction is q2 + q3 + q5: keep it
    # constant while q5 goes from +20 to -20 deg, so the straight line between the two poses
    # straightens the wrist on the way
    q0 = np.radians([0, 10, 10, 0, 20, 0])
    T1 = irb120.fk(np.radians([0, 30, 30, 0, -20, 0]))
    traj = plan_lin(irb120, q0, T1, speed=0.1, acceleration=0.5)
    sing = [f for f in traj.findings if f.code == "singularity"]
    assert sing and sing[0].data["kind"] == "wrist"
    assert sing[0].severity == "error"
    assert 0 < sing[0].time < traj.duration


def test_lin_in_t1_is_limited_to_250_mm_s(ur5):
    q0 = ur5.home.copy()
    T1 = lin_target(ur5, q0, [0.2, 0, 0])
    traj = plan_lin(
        ur5, q0, T1, speed=0.5, acceleration=2.0, options=MotionOptions(reduced_speed=True)
    )
    assert "tcp-speed" in codes(traj)
    assert traj.tcp_speed.max() <= 0.25 * 1.001


def test_lin_through_the_base_of_the_planar_arm_folds_it_beyond_its_limit():
    robot = Robot.load("rr_planar")
    # through the origin the arm is folded (theta2 = 180 deg, its limit); the smooth way on
    # would fold it further: the check names theta2, after flagging the folded singularity
    T = np.eye(4)
    T[:3, 3] = [0.3, 0.0, 0.0]
    q0 = robot.ik(T, [0.0, 2.8])
    T[:3, 3] = [-0.3, 0.0, 0.0]
    traj = plan_lin(robot, q0, T, speed=0.1, acceleration=0.5)
    f = next(f for f in traj.findings if f.code == "joint-limit")
    assert f.data["joint"] == "theta2"
    assert f.time == pytest.approx(3.0 + 0.1, abs=0.05)  # 0.3 m at 0.1 m/s plus the ramp
    assert "singularity" in codes(traj)


def test_jump_detector_on_a_synthetic_jump(ur5):
    t = np.arange(5) * 0.004
    q = np.tile(ur5.home, (5, 1))
    q[3:, 3] += 1.5
    (f,) = jump_findings(ur5, t, q, MotionOptions())
    assert f.code == "configuration-change" and f.time == pytest.approx(0.012)
    assert f.data["joint"] == "wrist_1_joint"


# ---------------------------------------------------------------- CIRC (3.18-3.20)
def test_circle_through_three_points():
    S, I, T = np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([-1.0, 0, 0])
    arc = circle_through(S, I, T)
    np.testing.assert_allclose(arc.center, 0, atol=1e-12)
    assert arc.radius == pytest.approx(1)
    assert arc.angle == pytest.approx(math.pi)
    u = np.linspace(0, 1, 11)
    np.testing.assert_allclose(arc.distance(arc.point(u)), 0, atol=1e-12)
    # the arc goes through the auxiliary point, between start and target
    assert np.min(np.linalg.norm(arc.point(np.linspace(0, 1, 1001)) - I, axis=1)) < 1e-3


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=9, max_size=9))
def test_circle_through_random_points_contains_them(xs):
    S, I, T = np.array(xs).reshape(3, 3)
    try:
        arc = circle_through(S, I, T)
    except CircleDegenerateError:
        return
    for p in (S, I, T):
        assert arc.distance(p[None])[0] < 1e-6 * max(1.0, arc.radius)
    np.testing.assert_allclose(arc.point(np.array([1.0]))[0], T, atol=1e-6 * max(1, arc.radius))
    # I lies on the swept part of the arc
    w = I - arc.center
    ang_i = math.atan2(w @ arc.e2, w @ arc.e1) % (2 * math.pi)
    assert 0 <= ang_i <= arc.angle + 1e-9


@pytest.mark.parametrize(
    "pts, what",
    [
        (([0, 0, 0], [0.1, 0, 0], [0.2, 0, 0]), "collinear"),
        (([0, 0, 0], [0, 0, 0], [0.2, 0.1, 0]), "coincide"),
        (([0, 0, 0], [0.1, 0.1, 0], [0, 0, 0]), "coincide"),
    ],
)
def test_degenerate_circles_are_clear_errors(pts, what):
    with pytest.raises(CircleDegenerateError, match=what):
        circle_through(*[np.array(p, float) for p in pts])


def test_circ_follows_the_arc_through_the_auxiliary_point(ur5):
    q0 = ur5.home.copy()
    T0 = ur5.fk(q0)
    Ta = lin_target(ur5, q0, [0.1, 0.1, 0.0])
    T1 = lin_target(ur5, q0, [0.2, 0.0, 0.0])
    traj = plan_circ(ur5, q0, Ta, T1, speed=0.1, acceleration=0.5)
    assert traj.ok, traj.findings
    arc = circle_through(T0[:3, 3], Ta[:3, 3], T1[:3, 3])
    assert arc.distance(traj.tcp_position).max() < 1e-8
    assert traj.max_deviation < 1e-4
    assert np.linalg.norm(traj.tcp_position - Ta[:3, 3], axis=1).min() < 0.1 * 0.004
    np.testing.assert_allclose(traj.tcp_position[-1], T1[:3, 3], atol=1e-9)
    v = np.linalg.norm(np.diff(traj.tcp_position, axis=0), axis=1) / 0.004
    assert v.max() <= 0.1 * (1 + 1e-6)
    assert traj.qd[0].any() == False and traj.qd[-1].any() == False  # noqa: E712


def test_full_circle_returns_to_the_start(ur5):
    q0 = ur5.home.copy()
    T0 = ur5.fk(q0)
    Ta = lin_target(ur5, q0, [0.05, 0.05, 0.0])
    T1 = lin_target(ur5, q0, [0.1, 0.0, 0.0])
    traj = plan_circ(ur5, q0, Ta, T1, speed=0.1, acceleration=0.5, angle=2 * math.pi)
    assert traj.ok
    np.testing.assert_allclose(traj.tcp_position[-1], T0[:3, 3], atol=1e-9)
    assert traj.duration == pytest.approx(2 * math.pi * 0.05 / 0.1 + 0.1 / 0.5, abs=0.01)


def test_circ_with_collinear_points_raises(ur5):
    q0 = ur5.home.copy()
    with pytest.raises(CircleDegenerateError):
        plan_circ(
            ur5,
            q0,
            lin_target(ur5, q0, [0.1, 0, 0]),
            lin_target(ur5, q0, [0.2, 0, 0]),
            speed=0.1,
            acceleration=0.5,
        )


# ---------------------------------------------------------------- the trajectory value
def test_concatenate_keeps_time_continuous_and_lines(ur5):
    q0 = ur5.home.copy()
    a = plan_ptp(ur5, q0, q0 + 0.2).with_line(3)
    b = plan_ptp(ur5, q0 + 0.2, q0).with_line(4)
    both = Trajectory.concatenate([a, b])
    assert len(both) == len(a) + len(b) - 1
    assert both.duration == pytest.approx(a.duration + b.duration)
    assert np.all(np.diff(both.t) > 0)
    assert set(both.line) == {3, 4}
    assert both.segment_starts == (0, len(a) - 1)


def test_finding_at_shifts_times():
    f = Finding("singularity", "warning", "m", time=1.0, data={"start": 0.5, "end": 1.5})
    g = f.at(line=7, time_offset=2.0)
    assert (g.line, g.time, g.data["start"], g.data["end"]) == (7, 3.0, 2.5, 3.5)


@pytest.mark.parametrize("name", ["ur5", "irb120", "rr_planar", "rtt_cylindrical", "panda"])
def test_curvature_bound_bounds_the_midpoint_deviation(name):
    """The deviation check skips FK where |p(q_mid) - chord midpoint| <= M/8 (sum |dq|)^2
    proves the TCP cannot leave the path: check that bound on random steps."""
    robot = Robot.load(name)
    M = robot.curvature_bound
    rng = np.random.default_rng(5)
    lo = np.maximum(robot.lower_limits, -np.pi)
    hi = np.minimum(robot.upper_limits, np.pi)
    for _ in range(500):
        q = rng.uniform(lo, hi)
        dq = rng.normal(0.0, 0.05, robot.dof)
        p0, p1 = robot.fk(q)[:3, 3], robot.fk(q + dq)[:3, 3]
        pm = robot.fk(q + dq / 2)[:3, 3]
        assert np.linalg.norm(pm - (p0 + p1) / 2) <= M / 8 * np.abs(dq).sum() ** 2 + 1e-12
