"""The kinematics of a serial arm of revolute joints read from its URDF without Pinocchio:
what a check of a closed-form arm needs (FK, Jacobian, joint axes, every frame) in numpy and
plain Python, with the Pinocchio model of the same TCP built on first use of anything that
needs it (Newton, collision geometry).

Two independent forward kinematics are here. :class:`SerialModel.reference_fk` is the plain
chain of homogeneous transforms of the URDF (each joint's origin, then its rotation about
its own axis), the reference the closed form is verified against when it is recognised
without Pinocchio. :class:`SerialChain` computes the product of exponentials of the joint
screws at q = 0 (``T(q) = exp(S1 q1) ... exp(Sn qn) M``), the same formula as the closed
form's batches (:meth:`~pendant.kinematics.ik.closed_form.ClosedFormIK.forward_jacobian`), for
one configuration in plain Python floats (about 8 us; numpy's per-call cost is larger on
3 x 3 matrices). Both equal Pinocchio's to rounding (``tests/test_serial_kinematics.py``,
1e-12 on every shipped robot).

Frames are named and ordered as Pinocchio's URDF parser makes them (``universe``, the root
link, then depth first: each joint's frame and its child link's, the joints of a link in the
order of their names), so that a robot has the same :attr:`frame_names` either way.
"""

from __future__ import annotations

import math
import sys
import threading
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..transforms import transform_from_urdf_origin
from .tool import Tool
from .urdf import UrdfInfo

if TYPE_CHECKING:
    from .chain import Chain

__all__ = ["SerialModel", "SerialChain", "serial_model"]

_RENT = 8000
"""Single-pose verifications by the product of exponentials (8.5 us more each than
Pinocchio's) before the Pinocchio chain is built for them: 70 ms, about what importing
Pinocchio and building the model cost (ski rental)."""


def _rotations(axis: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations by the angles `q` (N,) [rad] about the unit `axis` (Rodrigues)."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s, v = np.sin(q)[:, None, None], (1.0 - np.cos(q))[:, None, None]
    return np.eye(3) + s * K + v * (K @ K)


class SerialModel:
    """A fixed-base serial arm of revolute joints, as its URDF describes it (immutable).

    Build it with :func:`serial_model`, which says None for anything else (a tree of moving
    joints, prismatic, mimic or locked joints): those robots are Pinocchio's.

    Attributes:
        joint_names: The moving joints, root first (the order of every joint vector).
        lower, upper, velocity: (n,) limits [rad, rad/s] as Pinocchio reads them.
        frame_names: Every frame, in Pinocchio's order.
        axes0: (n, 3) unit joint axes at q = 0 in the base frame.
        points0: (n, 3) joint origins at q = 0 [m].
        placements: (n, 4, 4) each joint's frame in the previous joint's (the first: in the
            base frame), fixed joints between them included [m].
        local_axes: (n, 3) each joint's axis in its own frame.
    """

    def __init__(self, names, lower, upper, velocity, placements, local_axes, frames, order):
        self.joint_names = tuple(names)
        self.lower = np.array(lower, dtype=float)
        self.upper = np.array(upper, dtype=float)
        self.velocity = np.array(velocity, dtype=float)
        self.placements = np.array(placements, dtype=float)
        self.local_axes = np.array(local_axes, dtype=float)
        self._frames = frames  # name -> (moving joints before it, its offset on the last [4x4])
        self.frame_names = tuple(order)
        n = len(self.joint_names)
        self.dof = n
        J = np.eye(4)
        axes0, points0 = np.empty((n, 3)), np.empty((n, 3))
        for i in range(n):
            J = J @ self.placements[i]
            axes0[i] = J[:3, :3] @ self.local_axes[i]
            points0[i] = J[:3, 3]
        self.axes0, self.points0 = axes0, points0

    def parent_joint(self, frame: str) -> int:
        """How many moving joints move `frame` (0: fixed to the base; n: on the last link),
        as Pinocchio's ``parentJoint``. Raises KeyError for an unknown frame."""
        return self._frames[frame][0]

    def offset(self, frame: str) -> np.ndarray:
        """(4, 4) `frame` in the frame of its :meth:`parent_joint` (the base frame for 0)."""
        return self._frames[frame][1]

    def frame_at_zero(self, frame: str) -> np.ndarray:
        """(4, 4) T_base_frame at q = 0."""
        k, offset = self._frames[frame]
        J = np.eye(4)
        for i in range(k):
            J = J @ self.placements[i]
        return J @ offset

    def reference_fk(self, Q: np.ndarray, T_joint_tcp: np.ndarray, k: int | None = None):
        """(N, 4, 4) T_base_tcp and (N, 6, k) the Jacobian (base frame, at the TCP point) at
        (N, n) joint values, by the plain chain of homogeneous transforms: each joint's
        placement, then its rotation about its own axis. `T_joint_tcp` is the TCP in the
        frame of joint `k` (default: the last)."""
        Q = np.asarray(Q, dtype=float)
        k = self.dof if k is None else k
        N = len(Q)
        T = np.broadcast_to(np.eye(4), (N, 4, 4)).copy()
        z, o = np.empty((k, N, 3)), np.empty((k, N, 3))
        for i in range(k):
            T = T @ self.placements[i]
            z[i] = T[:, :3, :3] @ self.local_axes[i]
            o[i] = T[:, :3, 3]
            T[:, :3, :3] = T[:, :3, :3] @ _rotations(self.local_axes[i], Q[:, i])
        T = T @ T_joint_tcp
        J = np.empty((N, 6, k))
        J[:, :3, :] = np.cross(z, T[None, :, :3, 3] - o).transpose(1, 2, 0)
        J[:, 3:, :] = z.transpose(1, 2, 0)
        return T, J


def serial_model(info: UrdfInfo) -> SerialModel | None:
    """The :class:`SerialModel` of a checked URDF, or None when it is not a serial chain of
    revolute joints (without mimic joints) that this module models exactly as Pinocchio."""
    joints = info.placements
    if joints is None:
        return None
    children: dict[str, list] = {}
    for j in joints:
        if j.type not in ("revolute", "fixed") or j.mimic:
            return None
        children.setdefault(j.parent, []).append(j)
    for kids in children.values():
        kids.sort(key=lambda j: j.name)  # urdfdom keeps a link's joints in a std::map
    eye = np.eye(4)
    order = ["universe", info.root_link]
    frames = {"universe": (0, eye), info.root_link: (0, eye)}
    placements: dict[str, np.ndarray] = {}  # moving joint -> its frame in the previous one's
    deepest: list = []

    def walk(link: str, path: list, offset: np.ndarray) -> None:
        # Pinocchio's order: depth first, a joint's frame and its child link's, then below
        nonlocal deepest
        for j in children.get(link, []):
            placed = offset @ transform_from_urdf_origin(j.xyz, j.rpy)
            if j.type == "revolute":
                placements[j.name] = placed
                path_j, own = [*path, j], eye
            else:
                path_j, own = path, placed
            frames.setdefault(j.name, (len(path_j), own))
            frames[j.child] = (len(path_j), own)  # a link before a joint of the same name
            order.extend([j.name, j.child])
            if len(path_j) > len(deepest):
                deepest = path_j
            walk(j.child, path_j, own)

    walk(info.root_link, [], eye)
    if not deepest or len(deepest) != sum(j.type == "revolute" for j in joints):
        return None  # a tree of moving joints
    return SerialModel(
        [j.name for j in deepest],
        [j.lower for j in deepest],
        [j.upper for j in deepest],
        [j.velocity for j in deepest],
        [placements[j.name] for j in deepest],
        [j.axis for j in deepest],
        frames,
        order,
    )


# ------------------------------------------------------------------------------------------
# one TCP
# ------------------------------------------------------------------------------------------


class SerialChain:
    """The kinematics of one TCP on a :class:`SerialModel`, with the methods of
    :class:`~pendant.kinematics.chain.Chain` (which it builds on first use of :attr:`model`
    or :attr:`data`). Immutable and thread-safe.

    Args:
        serial: The arm.
        tool: The TCP (its frame must be one of the arm's).
        pinocchio_model: Gives the loaded Pinocchio model (built on its first call).
    """

    def __init__(self, serial: SerialModel, tool: Tool, pinocchio_model: Callable[[], object]):
        self.serial = serial
        self.tool = tool
        self.dof = serial.dof
        k = serial.parent_joint(tool.frame)
        self.tcp_joint = k
        """How many joints move the TCP (the TCP's frame is on the link after joint k)."""
        self.T_joint_tcp = serial.offset(tool.frame) @ tool.T_frame_tcp
        """(4, 4) the TCP in the frame of joint :attr:`tcp_joint` [m]."""
        M = serial.frame_at_zero(tool.frame) @ tool.T_frame_tcp
        self.M0 = M
        """(4, 4) T_base_tcp at q = 0 [m]."""
        self.frame_id = len(serial.frame_names)
        """Index of the TCP frame in :attr:`model` (the frame the Pinocchio chain adds)."""
        self._pinocchio_model = pinocchio_model
        self._lock = threading.Lock()
        self._pin: Chain | None = None
        self._verifications = 0
        # exp(S_i q) = [I + s K + v K^2, -(s K + v K^2) p] with s = sin q, v = 1 - cos q, for
        # the unit axis k_i (K its cross-product matrix) through the point p_i, as flat lists
        consts = []
        for d, p in zip(serial.axes0.tolist(), serial.points0.tolist(), strict=True):
            K = np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
            K2 = K @ K
            consts.append(
                (
                    *K.ravel().tolist(),
                    *K2.ravel().tolist(),
                    *(-(K @ p)).tolist(),
                    *(-(K2 @ p)).tolist(),
                )
            )
        self._consts = consts
        self._tcp = M[:3, :].ravel().tolist()

    def reference(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, 4, 4) TCP poses and (N, 6, n) Jacobians at (N, n) joint values by the URDF's
        chain of transforms (:meth:`SerialModel.reference_fk`), independent of the product
        of exponentials: what a closed form is verified against."""
        return self.serial.reference_fk(Q, self.T_joint_tcp, self.tcp_joint)

    # ---------------------------------------------------------------- Pinocchio, on demand
    def pinocchio(self) -> Chain:
        """The Pinocchio chain of this TCP (made on the first call)."""
        chain = self._pin
        if chain is None:
            with self._lock:
                if self._pin is None:
                    from .chain import Chain

                    self._pin = Chain(self._pinocchio_model(), self.tool)
                chain = self._pin
        return chain

    @property
    def model(self):
        """The Pinocchio model of this TCP (built on first use)."""
        return self.pinocchio().model

    @property
    def data(self):
        """This thread's Pinocchio data (the model built on first use)."""
        return self.pinocchio().data

    # ---------------------------------------------------------------- product of exponentials
    def _product(self, q, k: int, axes: bool):
        """(R as 9 floats, p as 3 floats) of exp(S_1 q_1) ... exp(S_k q_k), and with `axes`
        the joint axes and points in the base frame."""
        r00 = r11 = r22 = 1.0
        r01 = r02 = r10 = r12 = r20 = r21 = 0.0
        px = py = pz = 0.0
        cos, sin = math.cos, math.sin
        zs, cs = [], []
        pts = self.serial.points0
        dirs = self.serial.axes0
        for i in range(k):
            qi = q[i]
            (k00, k01, k02, k10, k11, k12, k20, k21, k22,
             l00, l01, l02, l10, l11, l12, l20, l21, l22,
             a0, a1, a2, b0, b1, b2) = self._consts[i]  # fmt: skip
            if axes:
                d = dirs[i]
                c = pts[i]
                zs.append(
                    (
                        r00 * d[0] + r01 * d[1] + r02 * d[2],
                        r10 * d[0] + r11 * d[1] + r12 * d[2],
                        r20 * d[0] + r21 * d[1] + r22 * d[2],
                    )
                )
                cs.append(
                    (
                        r00 * c[0] + r01 * c[1] + r02 * c[2] + px,
                        r10 * c[0] + r11 * c[1] + r12 * c[2] + py,
                        r20 * c[0] + r21 * c[1] + r22 * c[2] + pz,
                    )
                )
            s = sin(qi)
            v = 1.0 - cos(qi)
            e00 = 1.0 + s * k00 + v * l00
            e01 = s * k01 + v * l01
            e02 = s * k02 + v * l02
            e10 = s * k10 + v * l10
            e11 = 1.0 + s * k11 + v * l11
            e12 = s * k12 + v * l12
            e20 = s * k20 + v * l20
            e21 = s * k21 + v * l21
            e22 = 1.0 + s * k22 + v * l22
            tx = s * a0 + v * b0
            ty = s * a1 + v * b1
            tz = s * a2 + v * b2
            px += r00 * tx + r01 * ty + r02 * tz
            py += r10 * tx + r11 * ty + r12 * tz
            pz += r20 * tx + r21 * ty + r22 * tz
            r00, r01, r02 = (
                r00 * e00 + r01 * e10 + r02 * e20,
                r00 * e01 + r01 * e11 + r02 * e21,
                r00 * e02 + r01 * e12 + r02 * e22,
            )
            r10, r11, r12 = (
                r10 * e00 + r11 * e10 + r12 * e20,
                r10 * e01 + r11 * e11 + r12 * e21,
                r10 * e02 + r11 * e12 + r12 * e22,
            )
            r20, r21, r22 = (
                r20 * e00 + r21 * e10 + r22 * e20,
                r20 * e01 + r21 * e11 + r22 * e21,
                r20 * e02 + r21 * e12 + r22 * e22,
            )
        return (r00, r01, r02, r10, r11, r12, r20, r21, r22), (px, py, pz), zs, cs

    @staticmethod
    def _apply(R, p, M) -> list[float]:
        """The 12 numbers (3 x 4, row-major) of [R p] @ M for M given as 12 numbers."""
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = R
        m = M
        out = []
        for a, b, c, t in ((r00, r01, r02, p[0]), (r10, r11, r12, p[1]), (r20, r21, r22, p[2])):
            out += (
                a * m[0] + b * m[4] + c * m[8],
                a * m[1] + b * m[5] + c * m[9],
                a * m[2] + b * m[6] + c * m[10],
                a * m[3] + b * m[7] + c * m[11] + t,
            )
        return out

    def _pose12(self, q) -> list[float]:
        R, p, _, _ = self._product(q, self.dof, False)
        return self._apply(R, p, self._tcp)

    # ---------------------------------------------------------------- one configuration
    def fk(self, q: np.ndarray) -> np.ndarray:
        """(4, 4) T_base_tcp [m] at `q` (a new array)."""
        T = np.empty((4, 4))
        T.flat[:12] = self._pose12(q.tolist() if isinstance(q, np.ndarray) else q)
        T[3] = (0.0, 0.0, 0.0, 1.0)
        return T

    def fk_rotation_translation(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(R (3, 3), p (3,) [m]) of the TCP at `q`."""
        T = self.fk(q)
        return T[:3, :3], T[:3, 3]

    def pose_list(self, q: np.ndarray) -> list[float]:
        """The 16 numbers of T_base_tcp at `q`, row-major: what a single-pose IK answer is
        verified with. Pinocchio's forward kinematics (0.7 us) once Pinocchio is in the
        process anyway (its model is then built in a few milliseconds), else the product of
        exponentials (8 us), equal to it to rounding, until that has cost about what
        importing Pinocchio does (:data:`_RENT` calls: a process that solves many poses
        then pays at most twice what knowing it in advance would have cost)."""
        chain = self._pin
        if chain is not None:
            return chain.pose_list(q)
        self._verifications += 1  # racy across threads: a count near enough
        if "pinocchio" in sys.modules or self._verifications > _RENT:
            return self.pinocchio().pose_list(q)
        return [*self._pose12(q.tolist()), 0.0, 0.0, 0.0, 1.0]

    def frame_pose_named(self, q: np.ndarray, frame: str) -> np.ndarray:
        """(4, 4) T_base_frame [m] of the frame named `frame` at `q`."""
        serial = self.serial
        R, p, _, _ = self._product(q.tolist(), serial.parent_joint(frame), False)
        T = np.empty((4, 4))
        T.flat[:12] = self._apply(R, p, serial.frame_at_zero(frame)[:3, :].ravel().tolist())
        T[3] = (0.0, 0.0, 0.0, 1.0)
        return T

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """(6, n) geometric Jacobian of the TCP point, rows (vx vy vz wx wy wz) in the base
        frame (Pinocchio's LOCAL_WORLD_ALIGNED)."""
        return self._jacobian_and_pose(q.tolist())[0]

    def _jacobian_and_pose(self, ql) -> tuple[np.ndarray, list[float]]:
        R, p, zs, cs = self._product(ql, self.dof, True)
        T12 = self._apply(R, p, self._tcp)
        x, y, z = T12[3], T12[7], T12[11]
        J = np.zeros((6, self.dof))
        for i in range(self.tcp_joint):
            a, b, c = zs[i]
            rx, ry, rz = x - cs[i][0], y - cs[i][1], z - cs[i][2]
            J[:, i] = (b * rz - c * ry, c * rx - a * rz, a * ry - b * rx, a, b, c)
        return J, T12

    def joint_axes(self, q: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Joint axis directions (unit, base frame) and joint origins [m] at `q`."""
        _, _, zs, cs = self._product(q.tolist(), self.dof, True)
        # the origins: the points at q = 0 moved by the joints before (each is on its axis)
        return [np.array(z) for z in zs], [np.array(c) for c in cs]

    # ---------------------------------------------------------------- many configurations
    def sample(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(tcp (N, 4, 4) [m], J (N, 6, n)) at (N, n) joint values."""
        n = len(Q)
        tcp = np.zeros((n, 4, 4))
        tcp[:, 3, 3] = 1.0
        J6 = np.empty((n, 6, self.dof))
        for k, q in enumerate(Q.tolist()):
            J6[k], T12 = self._jacobian_and_pose(q)
            tcp[k].flat[:12] = T12
        return tcp, J6

    def positions(self, Q: np.ndarray) -> np.ndarray:
        """(N, 3) TCP positions [m] at (N, n) joint values."""
        out = np.empty((len(Q), 3))
        for k, q in enumerate(np.asarray(Q, dtype=float).tolist()):
            T12 = self._pose12(q)
            out[k] = (T12[3], T12[7], T12[11])
        return out

    # ---------------------------------------------------------------- geometry
    def reach_bound(self) -> float:
        """As :meth:`Chain.reach_bound`: the joint placements after the first one and the
        TCP's placement on its joint, end to end [m]."""
        reach = sum(math.hypot(*P[:3, 3].tolist()) for P in self.serial.placements[1:])
        return reach + math.hypot(*self.T_joint_tcp[:3, 3].tolist())

    def distance_bound(self) -> float:
        """As :meth:`Chain.distance_bound`: every joint placement and the TCP's [m]."""
        return math.hypot(*self.serial.placements[0][:3, 3].tolist()) + self.reach_bound()
