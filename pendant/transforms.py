"""Rigid transforms: the one place where rotations change representation.

Conventions used everywhere in pendant:

* A transform is a 4x4 homogeneous numpy array named ``T_parent_child``; it maps coordinates
  in the child frame to the parent frame, so ``T_base_tcp = T_base_flange @ T_flange_tcp``.
* Euler angles are the industrial ``A B C`` of KUKA (equal to URDF's ``rpy`` read backwards):
  ``R = Rz(A) @ Ry(B) @ Rx(C)``. Inside, radians; degrees only at the edges.
* Quaternions are ``(w, x, y, z)``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "rot_x",
    "rot_y",
    "rot_z",
    "rotation_from_abc",
    "abc_from_rotation",
    "transform",
    "transform_from_urdf_origin",
    "transform_from_xyz_abc",
    "quaternion_from_rotation",
    "rotation_from_quaternion",
    "slerp",
    "log_so3",
    "exp_so3",
]


def rot_x(angle: float) -> np.ndarray:
    """Rotation about x by `angle` [rad], 3x3."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """Rotation about y by `angle` [rad], 3x3."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """Rotation about z by `angle` [rad], 3x3."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_from_abc(a: float, b: float, c: float) -> np.ndarray:
    """``Rz(a) @ Ry(b) @ Rx(c)`` for the angles A, B, C [rad]."""
    return rot_z(a) @ rot_y(b) @ rot_x(c)


def abc_from_rotation(R: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`rotation_from_abc`: (A, B, C) [rad], B in [-pi/2, pi/2].

    At B = +-90 deg (gimbal lock) only A - C (or A + C) is defined; C is then set to 0.
    """
    sb = -float(R[2, 0])
    sb = max(-1.0, min(1.0, sb))
    b = math.asin(sb)
    if abs(sb) < 1.0 - 1e-12:
        a = math.atan2(float(R[1, 0]), float(R[0, 0]))
        c = math.atan2(float(R[2, 1]), float(R[2, 2]))
    else:
        c = 0.0
        a = math.atan2(-float(R[0, 1]), float(R[1, 1]))
    return a, b, c


def transform(R: np.ndarray | None = None, p=None) -> np.ndarray:
    """A 4x4 transform from a 3x3 rotation (default identity) and a translation [m]."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def transform_from_xyz_abc(x, y, z, a=0.0, b=0.0, c=0.0) -> np.ndarray:
    """4x4 transform from a position [m] and A, B, C angles [rad]."""
    return transform(rotation_from_abc(a, b, c), (x, y, z))


def transform_from_urdf_origin(xyz, rpy) -> np.ndarray:
    """4x4 transform of a URDF ``<origin xyz rpy>`` [m, rad]: R = Rz(yaw) Ry(pitch) Rx(roll),
    KUKA's A B C read backwards."""
    roll, pitch, yaw = rpy
    return transform(rotation_from_abc(yaw, pitch, roll), xyz)


def quaternion_from_rotation(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) with w >= 0 of a 3x3 rotation matrix."""
    m = np.asarray(R, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def rotation_from_quaternion(q) -> np.ndarray:
    """3x3 rotation matrix of a quaternion (w, x, y, z) (normalised first)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def exp_so3(w) -> np.ndarray:
    """Rotation matrix of the rotation vector `w` [rad] (Rodrigues)."""
    w = np.asarray(w, dtype=float)
    theta = math.sqrt(float(w @ w))
    K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if theta < 1e-9:
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + math.sin(theta) / theta * K + (1.0 - math.cos(theta)) / theta**2 * K @ K


def log_so3(R: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of a rotation matrix (angle in [0, pi])."""
    q = quaternion_from_rotation(R)
    s = math.sqrt(float(q[1:] @ q[1:]))
    if s < 1e-12:
        return 2.0 * q[1:]
    angle = 2.0 * math.atan2(s, q[0])
    return q[1:] / s * angle


def slerp(R_a: np.ndarray, R_b: np.ndarray, s: float | np.ndarray) -> np.ndarray:
    """Spherical linear interpolation between two rotations, ``s`` in [0, 1].

    Returns one 3x3 matrix for a scalar ``s``, or an (N, 3, 3) array for an array of ``s``.
    Constant-angular-rate: the rotation ``R_a^T R_b`` is followed about its fixed axis.
    """
    w = log_so3(R_a.T @ R_b)
    if np.ndim(s) == 0:
        return R_a @ exp_so3(w * float(s))
    s = np.asarray(s, dtype=float)
    theta = float(np.linalg.norm(w))
    if theta < 1e-12:
        return np.broadcast_to(R_a, (len(s), 3, 3)).copy()
    k = w / theta
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    ang = s * theta
    rel = (
        np.eye(3)[None]
        + np.sin(ang)[:, None, None] * K[None]
        + (1.0 - np.cos(ang))[:, None, None] * (K @ K)[None]
    )
    return R_a[None] @ rel
