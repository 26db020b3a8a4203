"""Manual motion (jogging) as a controller does it: joint setpoints followed at a limited
rate, Cartesian jog by resolved-rate control (:meth:`pendant.Robot.rmrc_step`, the chapter's
section 3.3), and the T1 limit on the TCP speed. SI units; headless (no viser).

Jogging out of a singularity or off a joint limit always works: ``rmrc_step`` uses damped
least squares near singularities and lets a joint at its limit move away from it; joint
setpoints are clamped into the limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kinematics import Robot
from ..transforms import exp_so3, log_so3
from ..units import T1_SPEED_LIMIT

__all__ = [
    "JOG_AXES",
    "JogSpeeds",
    "jog_twist",
    "advance_pose",
    "pose_error",
    "step_toward",
    "limit_tcp_speed",
    "cartesian_step",
]

JOG_AXES = ("X", "Y", "Z", "A", "B", "C")
"""Cartesian jog axes: translations along x, y, z and rotations A (about z), B (about y),
C (about x), as on KUKA pendants."""
_AXIS_VECTOR = {"X": 0, "Y": 1, "Z": 2, "A": 2, "B": 1, "C": 0}


@dataclass(frozen=True)
class JogSpeeds:
    """Jog speeds at 100 % override."""

    joint_fraction: float = 0.5
    """Joint jog speed as a fraction of each axis' velocity limit."""
    linear: float = T1_SPEED_LIMIT
    """Cartesian jog speed of the TCP [m/s] (the T1 limit)."""
    linear_t2: float = 0.5
    """Cartesian jog speed of the TCP in T2 [m/s]."""
    angular: float = math.radians(30.0)
    """Cartesian jog rotation speed about the TCP [rad/s]."""
    t1_tcp_limit: float = T1_SPEED_LIMIT
    """Largest TCP speed in T1, whatever the motion [m/s] (ISO 10218-1)."""


def jog_twist(
    axis: str, sign: int, frame: str, R_base_tcp: np.ndarray, *, linear: float, angular: float
) -> np.ndarray:
    """The twist (vx, vy, vz [m/s], wx, wy, wz [rad/s]) in the base frame for jogging `axis`
    in direction `sign` (+1 or -1) of `frame` ('base' or 'tool')."""
    if axis not in JOG_AXES:
        raise ValueError(f"unknown jog axis {axis!r}; expected one of {JOG_AXES}")
    if frame not in ("base", "tool"):
        raise ValueError(f"unknown jog frame {frame!r}; expected 'base' or 'tool'")
    e = np.zeros(3)
    e[_AXIS_VECTOR[axis]] = 1.0 if sign > 0 else -1.0
    if frame == "tool":
        e = R_base_tcp @ e
    twist = np.zeros(6)
    if axis in ("X", "Y", "Z"):
        twist[:3] = e * linear
    else:
        twist[3:] = e * angular
    return twist


def advance_pose(T: np.ndarray, twist: np.ndarray, dt: float) -> np.ndarray:
    """The pose `T` moved by `twist` (base frame, rotation about the TCP point) for `dt` [s]."""
    out = T.copy()
    out[:3, 3] = T[:3, 3] + twist[:3] * dt
    out[:3, :3] = exp_so3(twist[3:] * dt) @ T[:3, :3]
    return out


def pose_error(T_from: np.ndarray, T_to: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(dp [m], dr [rad]): the translation and the rotation vector (base frame) from one pose
    to the other."""
    return T_to[:3, 3] - T_from[:3, 3], log_so3(T_to[:3, :3] @ T_from[:3, :3].T)


def step_toward(
    robot: Robot, q: np.ndarray, q_target: np.ndarray, dt: float, speed_fraction: float
) -> np.ndarray:
    """One control step from `q` toward `q_target`, every axis at most `speed_fraction` of
    its velocity limit, all axes scaled together (they arrive at the same time)."""
    dq = q_target - q
    vmax = robot.velocity_limits * speed_fraction * dt
    ratio = float(np.max(np.abs(dq) / vmax)) if dq.size else 0.0
    if ratio > 1.0:
        dq = dq / ratio
    return robot.clip(q + dq)


def limit_tcp_speed(
    robot: Robot, q: np.ndarray, q_next: np.ndarray, dt: float, limit: float
) -> np.ndarray:
    """`q_next`, moved back toward `q` as needed so that the TCP moves at most `limit` [m/s]
    over the step (used in T1 for every manual motion)."""
    p0 = robot.fk(q)[:3, 3]
    for _ in range(3):
        d = float(np.linalg.norm(robot.fk(q_next)[:3, 3] - p0))
        if d <= limit * dt * 1.0001:
            return q_next
        q_next = q + (q_next - q) * (limit * dt / d) * 0.98
    return q_next


def cartesian_step(
    robot: Robot, q: np.ndarray, T_desired: np.ndarray, twist: np.ndarray, dt: float
) -> np.ndarray:
    """One resolved-rate step toward the desired pose with its feed-forward twist; joint
    velocity and position limits respected (:meth:`pendant.Robot.rmrc_step`)."""
    q_next, _ = robot.rmrc_step(q, T_desired, twist, dt=dt)
    return q_next
