"""The kinematics core against the textbook chapter's closed forms, by property, and against
finite differences of the forward kinematics for every robot shipped."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pendant import Robot, available_robots

angles = st.floats(-math.pi, math.pi, allow_nan=False)


def rr_jacobian_eq_3_10(t1, t2, l1=1.0, l2=1.0):
    """The chapter's eq. 3.10."""
    return np.array(
        [
            [-l1 * math.sin(t1) - l2 * math.sin(t1 + t2), -l2 * math.sin(t1 + t2)],
            [l1 * math.cos(t1) + l2 * math.cos(t1 + t2), l2 * math.cos(t1 + t2)],
        ]
    )


# ---------------------------------------------------------------- planar RR (3.7, 3.10)
@settings(max_examples=300, deadline=None)
@given(angles, angles)
def test_rr_fk_is_eq_3_7(rr_planar, t1, t2):
    T = rr_planar.fk([t1, t2])
    assert T[0, 3] == pytest.approx(math.cos(t1) + math.cos(t1 + t2), abs=1e-12)
    assert T[1, 3] == pytest.approx(math.sin(t1) + math.sin(t1 + t2), abs=1e-12)
    assert T[2, 3] == pytest.approx(0.0, abs=1e-12)


@settings(max_examples=300, deadline=None)
@given(angles, angles)
def test_rr_jacobian_is_eq_3_10(rr_planar, t1, t2):
    J = rr_planar.jacobian([t1, t2])
    np.testing.assert_allclose(J[:2], rr_jacobian_eq_3_10(t1, t2), atol=1e-12)
    # planar: no z velocity, no roll/pitch, yaw rate = t1dot + t2dot
    np.testing.assert_allclose(J[2:5], 0.0, atol=1e-12)
    np.testing.assert_allclose(J[5], [1.0, 1.0], atol=1e-12)
    assert rr_planar.task_rows == (0, 1)


@settings(max_examples=100, deadline=None)
@given(angles)
def test_rr_singular_when_stretched_or_folded_for_any_theta1(rr_planar, t1):
    for t2 in (0.0, math.pi, -math.pi):
        s = rr_planar.singularity([t1, t2])
        assert abs(np.linalg.det(rr_planar.task_jacobian([t1, t2]))) < 1e-12
        assert s.sigma_min < 1e-12
        assert s.manipulability < 1e-12
        assert s.condition > 1e10
        # the lost direction is radial (along the arm) in both postures
        radial = np.array([math.cos(t1), math.sin(t1), 0.0])
        assert abs(s.lost_direction[:3] @ radial) == pytest.approx(1.0, abs=1e-6)
        assert s.kind.startswith("along (")


@settings(max_examples=100, deadline=None)
@given(angles, st.floats(0.05, math.pi - 0.05))
def test_rr_manipulability_is_abs_sin_theta2(rr_planar, t1, t2):
    # det J = l1 l2 sin(theta2), derived from eq. 3.10
    for sign in (1, -1):
        s = rr_planar.singularity([t1, sign * t2])
        assert s.manipulability == pytest.approx(abs(math.sin(t2)), rel=1e-9)
        assert s.sigma_min > 0


def jinv_eq_3_14_as_printed(t1, t2):
    s2 = math.sin(t2)
    return np.array(
        [
            [math.cos(t1 + t2) / s2, math.sin(t1 + t2) / s2],
            [(math.cos(t1) + math.cos(t1 + t2)) / s2, (math.sin(t1) + math.sin(t1 + t2)) / s2],
        ]
    )


def jinv_eq_3_14_corrected(t1, t2):
    """The inverse of eq. 3.13, derived: det J = sin(theta2) and the second row is negated."""
    s2 = math.sin(t2)
    return np.array(
        [
            [math.cos(t1 + t2) / s2, math.sin(t1 + t2) / s2],
            [-(math.cos(t1) + math.cos(t1 + t2)) / s2, -(math.sin(t1) + math.sin(t1 + t2)) / s2],
        ]
    )


@settings(max_examples=200, deadline=None)
@given(angles, st.floats(0.1, math.pi - 0.1), st.floats(-1, 1), st.floats(-1, 1))
def test_inverse_velocity_inverts_J_and_exposes_the_erratum_in_eq_3_14(rr_planar, t1, t2, vx, vy):
    q = [t1, t2]
    J = rr_planar.task_jacobian(q)
    v = np.array([vx, vy])
    qdot = rr_planar.inverse_velocity(q, v)
    np.testing.assert_allclose(J @ qdot, v, atol=1e-9)  # J J^-1 = I
    np.testing.assert_allclose(qdot, jinv_eq_3_14_corrected(t1, t2) @ v, atol=1e-9)
    np.testing.assert_allclose(jinv_eq_3_14_corrected(t1, t2) @ J, np.eye(2), atol=1e-9)
    # the chapter prints eq. 3.14 (and 3.15) without the minus signs of the second row:
    # its product with J is not the identity.
    assert not np.allclose(jinv_eq_3_14_as_printed(t1, t2) @ J, np.eye(2), atol=1e-3)


def test_inverse_velocity_stays_bounded_near_singularities(rr_planar):
    v = np.array([0.1, 0.1])
    damping = 1e-2
    for t2 in (1e-3, 1e-6, 0.0, math.pi - 1e-6, math.pi):
        qdot = rr_planar.inverse_velocity([0.4, t2], v, damping=damping)
        assert np.all(np.isfinite(qdot))
        assert np.linalg.norm(qdot) <= np.linalg.norm(v) / (2 * damping) + 1e-9


# ---------------------------------------------------------------- cylindrical RTT (sec. 3.1)
A2, D1 = 0.2, 0.4


@settings(max_examples=300, deadline=None)
@given(st.floats(-2.9, 2.9), st.floats(0.0, 0.6), st.floats(0.2, 0.8))
def test_rtt_fk_and_jacobian_are_the_chapters(rtt_cylindrical, t1, s2, s3):
    q = [t1, s2, s3]
    T = rtt_cylindrical.fk(q)
    np.testing.assert_allclose(
        T[:3, 3],
        [A2 * math.cos(t1) + s3 * math.sin(t1), A2 * math.sin(t1) - s3 * math.cos(t1), D1 + s2],
        atol=1e-12,
    )
    J_chapter = np.array(
        [
            [s3 * math.cos(t1) - A2 * math.sin(t1), 0.0, math.sin(t1)],
            [s3 * math.sin(t1) + A2 * math.cos(t1), 0.0, -math.cos(t1)],
            [0.0, 1.0, 0.0],
        ]
    )
    np.testing.assert_allclose(rtt_cylindrical.jacobian(q)[:3], J_chapter, atol=1e-12)
    assert rtt_cylindrical.task_rows == (0, 1, 2)
    # det J = -s3 * ... : |det| = s3 (singular only with the arm retracted onto the column)
    assert rtt_cylindrical.singularity(q).manipulability == pytest.approx(s3, rel=1e-9)


# ---------------------------------------------------------------- every robot shipped
def fd_jacobian(robot, q, eps=1e-6):
    J = np.zeros((6, robot.dof))
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = eps
        Tp, Tm = robot.fk(q + dq), robot.fk(q - dq)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * eps)
        J[3:, i] = pin.log3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * eps)
    return J


@pytest.mark.parametrize("name", available_robots())
def test_jacobian_equals_finite_differences_of_fk(name):
    robot = Robot.load(name)
    rng = np.random.default_rng(3)
    for _ in range(25):
        lo = np.maximum(robot.lower_limits, -math.pi)
        hi = np.minimum(robot.upper_limits, math.pi)
        q = rng.uniform(lo + 1e-5, hi - 1e-5)
        np.testing.assert_allclose(robot.jacobian(q), fd_jacobian(robot, q), atol=1e-7)


@pytest.mark.parametrize("name", available_robots())
def test_fk_is_a_rigid_transform(name):
    robot = Robot.load(name)
    T = robot.fk(robot.home)
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    assert robot.within_limits(robot.home)


# ---------------------------------------------------------------- six-axis singularities
@pytest.mark.parametrize("name", ["irb120", "ur5", "ur3", "ur10"])
def test_wrist_singularity_of_six_axis_arms(name):
    robot = Robot.load(name)
    rng = np.random.default_rng(5)
    for _ in range(20):
        q = rng.uniform(-1.0, 1.0, 6)
        q[2] = rng.uniform(0.5, 1.0) * rng.choice([-1, 1])  # keep the elbow bent
        q[4] = 0.0  # axes 4 and 6 aligned
        q = robot.clip(q)
        s = robot.singularity(q)
        assert s.kind == "wrist", s.measures
        assert s.sigma_min < 1e-9
        assert s.measures["wrist"] < 1e-9
        q[4] = 0.6
        assert robot.singularity(q).sigma_min > 1e-3


def test_elbow_singularity_of_the_spherical_wrist_arm():
    robot = Robot.load("irb120")
    # stretched: axis 3 to wrist centre points along the upper arm
    offset = math.atan2(0.07, 0.302)
    q = np.array([0.3, 0.2, -(math.pi / 2 - offset), 0.4, 0.8, 0.1])
    s = robot.singularity(q)
    assert s.kind == "elbow"
    assert s.sigma_min < 1e-9


def test_shoulder_singularity_when_wrist_centre_is_on_axis_1():
    robot = Robot.load("irb120")
    t3 = 0.6

    def wrist_x(t2):
        return robot.frame_pose([0, t2, t3, 0, 0.8, 0], "link_5")[0, 3]

    lo, hi = -1.5, 0.0
    assert wrist_x(lo) * wrist_x(hi) < 0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if wrist_x(lo) * wrist_x(mid) > 0 else (lo, mid)
    q = [0.2, lo, t3, 0.3, 0.8, 0.1]
    s = robot.singularity(q)
    assert s.kind == "shoulder"
    assert s.sigma_min < 1e-8


def test_ur5_elbow_singularity_when_the_arm_is_stretched():
    robot = Robot.load("ur5")
    s = robot.singularity([0.3, -1.0, 0.0, -0.6, 1.2, 0.4])
    assert s.kind == "elbow"
    assert s.sigma_min < 1e-9


# ---------------------------------------------------------------- resolved motion rate control
@pytest.mark.parametrize("name", ["ur5", "irb120", "panda"])
def test_rmrc_converges_to_a_nearby_pose(name):
    robot = Robot.load(name)
    q = robot.home.copy()
    T_goal = robot.fk(q)
    T_goal[:3, 3] += [0.03, -0.02, 0.04]
    for _ in range(400):
        q, _ = robot.rmrc_step(q, T_goal, dt=0.004, gain=20.0)
    T = robot.fk(q)
    assert np.linalg.norm(T[:3, 3] - T_goal[:3, 3]) < 1e-6
    assert np.linalg.norm(pin.log3(T[:3, :3].T @ T_goal[:3, :3])) < 1e-6


def test_rmrc_feedforward_moves_at_the_commanded_speed():
    robot = Robot.load("ur5")
    q = robot.home.copy()
    T0 = robot.fk(q)
    v = np.array([0.05, 0.0, 0.0, 0.0, 0.0, 0.0])
    dt = 0.004
    for k in range(1, 101):
        Td = T0.copy()
        Td[0, 3] += v[0] * k * dt
        q, qdot = robot.rmrc_step(q, Td, v, dt=dt)
    np.testing.assert_allclose(robot.jacobian(q) @ qdot, v, atol=1e-3)


def test_jogging_out_of_a_wrist_singularity_and_off_a_limit_works():
    robot = Robot.load("irb120")
    q = np.array([0.0, 0.2, 0.3, 0.0, 0.0, 0.0])  # wrist singular
    T = robot.fk(q)
    Td = T.copy()
    Td[:3, 3] += [0.0, 0.0, 0.01]
    q1, qdot = robot.rmrc_step(q, Td, dt=0.004)
    assert np.all(np.isfinite(qdot)) and np.all(np.abs(qdot) <= robot.velocity_limits + 1e-12)
    assert robot.fk(q1)[2, 3] > T[2, 3]
    # at the upper limit of joint 1, a command that needs joint 1 to decrease moves it
    q = robot.home.copy()
    q[0] = robot.upper_limits[0]
    T = robot.fk(q)
    Td = T.copy()
    Td[:3, :3] = pin.exp3(np.array([0, 0, -0.05])) @ T[:3, :3]
    Td[:3, 3] = pin.exp3(np.array([0, 0, -0.05])) @ T[:3, 3]
    q1, _ = robot.rmrc_step(q, Td, dt=0.004)
    assert q1[0] < q[0]
