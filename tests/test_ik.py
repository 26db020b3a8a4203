"""Inverse kinematics: round trips FK(IK(T)) = T, within limits, nearest the seed."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from pendant import Robot, UnreachableError

POS_TOL = 1e-6  # [m]
ROT_TOL = 1e-6  # [rad]


def pose_error(T, T_target):
    return (
        float(np.linalg.norm(T[:3, 3] - T_target[:3, 3])),
        float(np.linalg.norm(pin.log3(T[:3, :3].T @ T_target[:3, :3]))),
    )


def random_q(robot, rng):
    lo = np.maximum(robot.lower_limits, -2 * math.pi)
    hi = np.minimum(robot.upper_limits, 2 * math.pi)
    return rng.uniform(lo, hi)


@pytest.fixture(scope="module", params=["ur5", "irb120"])
def arm(request):
    return Robot.load(request.param)


def test_six_axis_arms_use_closed_form_ik(arm):
    assert arm.closed_form_family in ("ur", "spherical-wrist")


def test_round_trip_from_random_seeds(arm):
    """>= 99.9 % of 1000 random reachable poses from random seeds (restarts allowed)."""
    rng = np.random.default_rng(2026)
    n, ok = 1000, 0
    for _ in range(n):
        T = arm.fk(random_q(arm, rng))
        seed = random_q(arm, rng)
        try:
            q = arm.ik(T, seed)
        except UnreachableError:
            continue
        assert arm.within_limits(q)
        dp, dr = pose_error(arm.fk(q), T)
        if dp <= POS_TOL and dr <= ROT_TOL:
            ok += 1
    assert ok / n >= 0.999


def test_round_trip_from_nearby_seeds_always_succeeds_and_stays_on_the_branch(arm):
    rng = np.random.default_rng(7)
    for _ in range(1000):
        q_true = random_q(arm, rng)
        T = arm.fk(q_true)
        seed = arm.clip(q_true + rng.normal(0.0, 0.05, arm.dof))
        q = arm.ik(T, seed)
        assert arm.within_limits(q)
        dp, dr = pose_error(arm.fk(q), T)
        assert dp <= POS_TOL and dr <= ROT_TOL
        # the solution returned is the one nearest the seed: at least as near as the
        # configuration the target came from (which it is, away from where branches meet)
        w = 1.0 / arm.velocity_limits
        assert np.sum(((q - seed) * w) ** 2) <= np.sum(((q_true - seed) * w) ** 2) + 1e-12
        if arm.singularity(q_true).sigma_min > 0.05:
            np.testing.assert_allclose(q, q_true, atol=1e-6)


def test_ik_solutions_lists_the_distinct_branches(arm):
    rng = np.random.default_rng(11)
    q_true = arm.clip(
        np.array([0.3, -1.2, 1.1, -1.3, -1.4, 0.2])
        if arm.name == "ur5"
        else np.array([0.3, 0.2, 0.3, 0.4, 0.7, 0.2])
    )
    T = arm.fk(q_true)
    sols = arm.ik_solutions(T)
    assert 2 <= len(sols) <= 8
    for q in sols:
        assert arm.within_limits(q)
        dp, dr = pose_error(arm.fk(q), T)
        assert dp <= POS_TOL and dr <= ROT_TOL
    # the configuration we started from is one of them (modulo 2 pi)
    assert any(np.allclose(np.angle(np.exp(1j * (q - q_true))), 0, atol=1e-6) for q in sols)
    # and they are pairwise distinct
    for i in range(len(sols)):
        for j in range(i):
            assert np.max(np.abs(np.angle(np.exp(1j * (sols[i] - sols[j]))))) > 1e-4
    del rng


def test_unreachable_pose_raises_with_the_residual(arm):
    T = arm.fk(arm.home)
    T[:3, 3] = [5.0, 0.0, 0.5]
    with pytest.raises(UnreachableError) as info:
        arm.ik(T, arm.home)
    assert info.value.position_error > 3.0
    assert "mm" in str(info.value)


def test_tool_offset_is_respected_by_fk_and_ik():
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.0, 0.15]
    robot = Robot.load("ur5", tool=tool)
    plain = Robot.load("ur5")
    q = np.array([0.1, -1.0, 1.2, -1.5, -1.3, 0.4])
    np.testing.assert_allclose(robot.fk(q), plain.fk(q) @ tool, atol=1e-12)
    q2 = robot.ik(robot.fk(q), q + 0.02)
    np.testing.assert_allclose(q2, q, atol=1e-7)


def test_tcp_frame_is_selectable():
    robot = Robot.load("ur5", tcp_frame="wrist_3_link")
    plain = Robot.load("ur5")
    q = np.array([0.1, -1.0, 1.2, -1.5, -1.3, 0.4])
    np.testing.assert_allclose(robot.fk(q), plain.frame_pose(q, "wrist_3_link"), atol=1e-12)
    assert robot.tcp_frame == "wrist_3_link"


# ---------------------------------------------------------------- numerical IK (other arms)
def test_redundant_panda_round_trips():
    robot = Robot.load("panda")
    assert robot.closed_form_family == "spherical-shoulder-7r"  # tests/test_redundant_ik.py
    rng = np.random.default_rng(3)
    for _ in range(50):
        q_true = random_q(robot, rng)
        T = robot.fk(q_true)
        q = robot.ik(T, robot.clip(q_true + rng.normal(0, 0.05, 7)))
        assert robot.within_limits(q)
        dp, dr = pose_error(robot.fk(q), T)
        assert dp <= POS_TOL and dr <= ROT_TOL


def test_planar_rr_solves_position_only_and_both_elbows():
    robot = Robot.load("rr_planar")
    T = np.eye(4)
    T[:3, 3] = [1.2, 0.7, 0.0]
    sols = robot.ik_solutions(T)
    assert len(sols) == 2  # elbow up and elbow down
    assert {np.sign(q[1]) for q in sols} == {-1.0, 1.0}
    q = robot.ik(T, [0.0, 1.0])
    assert q[1] > 0
    np.testing.assert_allclose(robot.fk(q)[:3, 3], T[:3, 3], atol=1e-9)
    # the textbook's closed form: cos(theta2) = (x^2 + y^2 - 2) / 2
    assert math.cos(q[1]) == pytest.approx((1.2**2 + 0.7**2 - 2) / 2, abs=1e-9)


def test_planar_rr_rejects_targets_outside_its_plane_or_reach():
    robot = Robot.load("rr_planar")
    T = np.eye(4)
    T[:3, 3] = [1.0, 0.5, 0.3]
    with pytest.raises(UnreachableError):
        robot.ik(T, [0.0, 1.0])
    T[:3, 3] = [2.5, 0.0, 0.0]
    with pytest.raises(UnreachableError) as info:
        robot.ik(T, [0.0, 1.0])
    assert info.value.position_error == pytest.approx(0.5, abs=1e-2)


def test_rtt_ik_round_trips_within_limits():
    robot = Robot.load("rtt_cylindrical")
    rng = np.random.default_rng(4)
    for _ in range(100):
        q_true = random_q(robot, rng)
        T = robot.fk(q_true)
        q = robot.ik(T, robot.home)
        assert robot.within_limits(q)
        np.testing.assert_allclose(robot.fk(q)[:3, 3], T[:3, 3], atol=1e-7)
