"""The one place rotations change representation: A B C angles (R = Rz(A) Ry(B) Rx(C), as in
program files), quaternions, rotation vectors and slerp, tested by round trips."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pendant.transforms import (
    abc_from_rotation,
    exp_so3,
    log_so3,
    quaternion_from_rotation,
    rotation_from_abc,
    rotation_from_quaternion,
    slerp,
    transform_from_xyz_abc,
)

angle = st.floats(-math.pi, math.pi)
vec = st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3)


@settings(max_examples=300, deadline=None)
@given(angle, st.floats(-1.5, 1.5), angle)
def test_abc_round_trip_and_convention(a, b, c):
    R = rotation_from_abc(a, b, c)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    # the KUKA convention is URDF's rpy read backwards: roll = C, pitch = B, yaw = A
    np.testing.assert_allclose(R, pin.rpy.rpyToMatrix(c, b, a), atol=1e-12)
    np.testing.assert_allclose(rotation_from_abc(*abc_from_rotation(R)), R, atol=1e-9)


def test_abc_at_gimbal_lock_still_reproduces_the_rotation():
    for b in (math.pi / 2, -math.pi / 2):
        R = rotation_from_abc(0.3, b, -0.7)
        np.testing.assert_allclose(rotation_from_abc(*abc_from_rotation(R)), R, atol=1e-9)


@settings(max_examples=300, deadline=None)
@given(vec)
def test_quaternion_and_rotation_vector_round_trips(w):
    R = exp_so3(w)
    np.testing.assert_allclose(R, pin.exp3(np.array(w)), atol=1e-12)
    q = quaternion_from_rotation(R)
    assert q[0] >= 0 and np.linalg.norm(q) == pytest.approx(1.0)
    np.testing.assert_allclose(rotation_from_quaternion(q), R, atol=1e-9)
    np.testing.assert_allclose(exp_so3(log_so3(R)), R, atol=1e-9)
    assert np.linalg.norm(log_so3(R)) <= math.pi + 1e-9


@settings(max_examples=200, deadline=None)
@given(vec, vec, st.floats(0.0, 1.0))
def test_slerp_turns_about_one_axis_at_a_constant_rate(w0, w1, s):
    Ra, Rb = exp_so3(w0), exp_so3(w1)
    R = slerp(Ra, Rb, s)
    rel = log_so3(Ra.T @ Rb)
    np.testing.assert_allclose(R, Ra @ exp_so3(s * rel), atol=1e-9)
    np.testing.assert_allclose(slerp(Ra, Rb, np.array([0.0, s, 1.0]))[1], R, atol=1e-9)
    np.testing.assert_allclose(slerp(Ra, Rb, 1.0), Rb, atol=1e-9)


def test_transform_from_xyz_abc():
    T = transform_from_xyz_abc(0.4, 0.1, 0.3, math.pi, 0.0, math.pi / 2)
    np.testing.assert_allclose(T[:3, 3], [0.4, 0.1, 0.3])
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    np.testing.assert_allclose(T[:3, :3], rotation_from_abc(math.pi, 0.0, math.pi / 2))
