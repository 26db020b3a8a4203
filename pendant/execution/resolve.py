"""Positions as written in a program (``J(...)`` in deg/mm, ``X(...)`` in mm/deg, ``IN``
a user frame) turned into SI values for one robot: joint values [rad or m] or a TCP pose
``T_base_tcp`` [m]. Each problem is a :class:`~pendant.errors.ResolveError` carrying the
finding to report, at the line and column where the position is written."""

from __future__ import annotations

from typing import Literal

import numpy as np

from ..errors import ResolveError
from ..findings import Finding
from ..kinematics import Robot
from ..language.syntax import Position, Program, Target
from ..motion.checks import joint_limit_finding
from ..units import from_deg_mm, pose_from_mm_deg

__all__ = ["resolve_position", "resolve_target", "joint_values"]

Resolved = tuple[Literal["J", "X"], np.ndarray]


def resolve_position(robot: Robot, program: Program, pos: Position, q_near: np.ndarray) -> Resolved:
    """A written position in SI: ``('J', q)`` or ``('X', T_base_tcp)``. An X position of an
    arm that does not control orientation (three values) takes the orientation at `q_near`.

    Raises:
        ResolveError: a finding explains why it cannot be used (wrong number of values,
            outside the joint limits).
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
        q = from_deg_mm(pos.values, robot.revolute)
        outside = robot.joints.outside(q)
        if outside.size:
            i = int(outside[0])
            raise ResolveError(
                joint_limit_finding(robot, i, float(q[i])).at(line=pos.line, col=pos.col)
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
    T = pose_from_mm_deg(pos.values)
    if not robot.full_pose and n == 3:
        T[:3, :3] = robot.fk(q_near)[:3, :3]  # orientation is not controlled
    if pos.frame is not None:
        T = pose_from_mm_deg(program.frames[pos.frame].position.values) @ T
    return "X", T


def resolve_target(
    robot: Robot, program: Program, target: Target, q_near: np.ndarray, line: int
) -> Resolved:
    """The target of a motion on `line` (a named point or an inline position) in SI. A
    problem is reported where the position is written: at the ``J(...)`` / ``X(...)`` of the
    POINT statement for a named point (:func:`~pendant.execution.plan_program` checks every
    point there once, whether a motion uses it or not), in place for an inline one.

    Raises:
        ResolveError: as :func:`resolve_position`.
    """
    pos = target.position
    if pos is None:
        pos = program.points[target.name].position
    return resolve_position(robot, program, pos, q_near)


def joint_values(robot: Robot, program: Program, name: str, q_near: np.ndarray) -> np.ndarray:
    """Joint values [rad or m] of point `name` of the program: taught joints as they are,
    poses solved by IK nearest `q_near`.

    Raises:
        ResolveError: the point cannot be used (see :func:`resolve_position`).
        UnreachableError: a pose out of reach.
        KeyError: there is no such point.
    """
    kind, value = resolve_position(robot, program, program.points[name].position, q_near)
    return value if kind == "J" else robot.ik(value, q_near)
