"""Degrees and millimetres at the UI's edge; SI (rad, m) everywhere behind it."""

from __future__ import annotations

import math

import numpy as np

from ..kinematics import Robot

__all__ = ["joint_scale", "joint_unit", "to_deg_mm", "from_deg_mm", "format_values"]


def joint_scale(robot: Robot) -> np.ndarray:
    """(n,) factors from SI to the display unit: 180/pi for revolute joints, 1000 for
    prismatic ones."""
    return np.where(robot.revolute, 180.0 / math.pi, 1000.0)


def joint_unit(robot: Robot, index: int) -> str:
    """'deg' or 'mm'."""
    return "deg" if robot.revolute[index] else "mm"


def to_deg_mm(robot: Robot, q) -> np.ndarray:
    """Joint values [rad or m] in degrees or millimetres."""
    return np.asarray(q, dtype=float) * joint_scale(robot)


def from_deg_mm(robot: Robot, values) -> np.ndarray:
    """Joint values in degrees or millimetres, in [rad or m]."""
    return np.asarray(values, dtype=float) / joint_scale(robot)


def format_values(values, digits: int = 2) -> str:
    """'0, -90, 90.5' with at most `digits` decimals."""
    out = []
    for v in values:
        s = f"{v:.{digits}f}".rstrip("0").rstrip(".")
        out.append("0" if s in ("-0", "") else s)
    return ", ".join(out)
