"""Checks of the arguments of every public kinematics function: the shapes they must have,
finite values, proper rotations. Each raises :class:`~pendant.errors.InvalidInputError`
naming the argument and what was expected; each returns the value as a float array (the
same object when it already is one, so that the fast paths stay fast)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import InvalidInputError

__all__ = [
    "check_q",
    "check_q_floats",
    "check_transform",
    "check_transform_floats",
    "check_twist",
    "TWIST_ROWS",
]

TWIST_ROWS = ("vx", "vy", "vz", "wx", "wy", "wz")
"""Names of the six rows of a twist and of a Jacobian [m/s, rad/s]."""


def check_q(q, dof: int, joint_names: Sequence[str], argument: str = "q") -> np.ndarray:
    """`q` as a finite (dof,) float array.

    Raises:
        InvalidInputError: another shape, or a value that is not finite.
    """
    if type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (dof,):
        a = q
    else:
        try:
            a = np.asarray(q, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(
                f"expected {dof} numbers, got {q!r}", argument=argument
            ) from exc
        if a.shape != (dof,):
            raise InvalidInputError(
                f"expected shape ({dof},) (joints {', '.join(joint_names)}), got shape {a.shape}",
                argument=argument,
            )
    # one dot product is non-finite exactly when a value is NaN or inf (or absurdly large);
    # a.dot(a), not a @ a: 0.4 us less on a short vector
    if not math.isfinite(float(a.dot(a))):
        raise InvalidInputError(f"values must be finite, got {a.tolist()}", argument=argument)
    return a


_F64 = np.dtype(np.float64)
_hypot = math.hypot


def check_q_floats(
    q, dof: int, joint_names: Sequence[str], argument: str = "q"
) -> tuple[np.ndarray, list[float]]:
    """:func:`check_q`, also giving the values as a list of floats (what the fast paths
    compute with).

    Raises:
        InvalidInputError: as :func:`check_q`.
    """
    if type(q) is np.ndarray and q.dtype is _F64 and q.shape == (dof,):
        floats = q.tolist()
        # |q| < 1e150 (hypot neither overflows nor passes NaN) means q.q is finite, which is
        # check_q's condition; anything else is decided by check_q itself
        if _hypot(*floats) < 1e150:
            return q, floats
    a = check_q(q, dof, joint_names, argument)
    return a, a.tolist()


def check_transform(T, argument: str) -> np.ndarray:
    """`T` as a finite 4x4 homogeneous transform whose rotation part is a rotation.

    Raises:
        InvalidInputError: another shape, non-finite values, a last row other than
            (0, 0, 0, 1), a rotation part that is not orthonormal (1e-6) or a reflection.
    """
    return check_transform_floats(T, argument)[0]


def check_transform_floats(T, argument: str) -> tuple[np.ndarray, list[float]]:
    """:func:`check_transform`, also giving the 16 entries of the transform row by row as
    floats (what the fast paths compute with; the check has them anyway).

    Raises:
        InvalidInputError: as :func:`check_transform`.
    """
    if type(T) is np.ndarray and T.dtype == np.float64:
        a = T
    else:
        try:
            a = np.asarray(T, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError("expected a 4x4 transform", argument=argument) from exc
    if a.shape != (4, 4):
        raise InvalidInputError(f"expected a 4x4 transform, got shape {a.shape}", argument=argument)
    # plain floats: a dozen scalar checks cost less than one numpy call each. The rotation
    # entries' finiteness is implied when the rotation checks pass (NaN or inf fails every
    # comparison); only a failing pose is asked which message applies.
    flat = a.ravel().tolist()
    r00, r01, r02, x, r10, r11, r12, y, r20, r21, r22, z, l0, l1, l2, l3 = flat
    if not (x - x == 0.0 and y - y == 0.0 and z - z == 0.0):  # NaN or inf
        raise InvalidInputError("values must be finite", argument=argument)
    if l0 != 0.0 or l1 != 0.0 or l2 != 0.0 or l3 != 1.0:
        _refuse_non_finite(flat, argument)
        raise InvalidInputError("the last row must be (0, 0, 0, 1)", argument=argument)
    # each |.| <= 1e-6 by chained comparisons (no abs() and max() calls: the hot path of IK)
    tol = 1e-6
    if not (
        -tol <= r00 * r00 + r10 * r10 + r20 * r20 - 1.0 <= tol
        and -tol <= r01 * r01 + r11 * r11 + r21 * r21 - 1.0 <= tol
        and -tol <= r02 * r02 + r12 * r12 + r22 * r22 - 1.0 <= tol
        and -tol <= r00 * r01 + r10 * r11 + r20 * r21 <= tol
        and -tol <= r01 * r02 + r11 * r12 + r21 * r22 <= tol
        and -tol <= r02 * r00 + r12 * r10 + r22 * r20 <= tol
    ):
        _refuse_non_finite(flat, argument)
        raise InvalidInputError("the rotation part is not a rotation matrix", argument=argument)
    det = (
        r00 * (r11 * r22 - r12 * r21)
        - r01 * (r10 * r22 - r12 * r20)
        + r02 * (r10 * r21 - r11 * r20)
    )
    if det < 0:
        raise InvalidInputError("the rotation part is a reflection (det < 0)", argument=argument)
    return a, flat


def _refuse_non_finite(flat: list[float], argument: str) -> None:
    if not all(map(math.isfinite, flat[:12])):
        raise InvalidInputError("values must be finite", argument=argument)


def check_twist(v, task_rows: Sequence[int], argument: str) -> np.ndarray:
    """`v` as a finite (6,) twist (vx, vy, vz [m/s], wx, wy, wz [rad/s]); a vector of only
    the task rows is accepted and padded with zeros.

    Raises:
        InvalidInputError: another shape or non-finite values.
    """
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError("expected a twist of 6 numbers", argument=argument) from exc
    rows = len(task_rows)
    if a.shape == (rows,) and rows != 6:
        full = np.zeros(6)
        full[list(task_rows)] = a
        a = full
    if a.shape != (6,):
        raise InvalidInputError(
            f"expected (vx, vy, vz, wx, wy, wz) or the {rows} task rows "
            f"{[TWIST_ROWS[i] for i in task_rows]}, got shape {a.shape}",
            argument=argument,
        )
    if not np.all(np.isfinite(a)):
        raise InvalidInputError("values must be finite", argument=argument)
    return a
