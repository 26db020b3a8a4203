"""The Pinocchio side of one TCP: a private copy of the loaded model with the TCP added as a
frame, and scratch data per thread. Pinocchio is used only inside ``pendant.kinematics``; every
result leaves it as a numpy array.

A :class:`Chain` is immutable once built: the loaded model is copied, never changed, so any
number of chains (one per tool) share nothing that changes. Each thread gets its own
``pinocchio.Data`` (the scratch space of every algorithm), so concurrent calls need no lock.
"""

from __future__ import annotations

import threading

import numpy as np
import pinocchio as pin

from .tool import Tool

__all__ = ["Chain", "TCP_FRAME", "frame_id"]

TCP_FRAME = "pendant_tcp"
"""Name of the frame added to a chain's model for the TCP."""

_LWA = pin.LOCAL_WORLD_ALIGNED
_LOCAL = pin.LOCAL


_FRAME_PREFERENCE = (
    pin.FrameType.OP_FRAME,
    pin.FrameType.BODY,
    pin.FrameType.FIXED_JOINT,
    pin.FrameType.JOINT,
    pin.FrameType.SENSOR,
)


def frame_id(model: pin.Model, name: str) -> int:
    """Index of the frame `name` of `model`. A link and a joint may share a name (URDFs do
    that): the link's frame is taken then (an added frame first, then a link, a fixed joint,
    a moving joint). Raises KeyError when there is none."""
    for kind in _FRAME_PREFERENCE:
        if model.existFrame(name, kind):
            return model.getFrameId(name, kind)
    raise KeyError(name)


class _Scratch(threading.local):
    """One ``pinocchio.Data`` per thread (created on a thread's first call)."""

    def __init__(self, model: pin.Model):
        self.data = model.createData()


class Chain:
    """The kinematics of the TCP of `tool` on `model` (which is copied, not changed).

    Args:
        model: The loaded Pinocchio model.
        tool: The TCP: a frame of `model` and an offset from it (the caller has checked
            that the frame exists).
    """

    def __init__(self, model: pin.Model, tool: Tool):
        model = pin.Model(model)
        parent_id = frame_id(model, tool.frame)
        parent = model.frames[parent_id]
        T = tool.T_frame_tcp
        placement = parent.placement * pin.SE3(np.array(T[:3, :3]), np.array(T[:3, 3]))
        model.addFrame(
            pin.Frame(TCP_FRAME, parent.parentJoint, parent_id, placement, pin.FrameType.OP_FRAME)
        )
        self.model = model
        """The chain's own Pinocchio model (never modified after this constructor)."""
        self.frame_id = frame_id(model, TCP_FRAME)
        """Index of the TCP frame in :attr:`model`."""
        self.dof = model.nq
        self._scratch = _Scratch(model)

    @property
    def data(self) -> pin.Data:
        """This thread's scratch data."""
        return self._scratch.data

    # ---------------------------------------------------------------- one configuration
    def fk(self, q: np.ndarray) -> np.ndarray:
        """(4, 4) T_base_tcp [m] at `q` (a new array)."""
        model, data = self.model, self._scratch.data
        pin.forwardKinematics(model, data, q)
        return pin.updateFramePlacement(model, data, self.frame_id).homogeneous

    def fk_rotation_translation(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(R (3, 3), p (3,) [m]) of the TCP at `q`."""
        model, data = self.model, self._scratch.data
        pin.forwardKinematics(model, data, q)
        M = pin.updateFramePlacement(model, data, self.frame_id)
        return M.rotation, M.translation

    def pose_list(self, q: np.ndarray) -> list[float]:
        """The 16 numbers of T_base_tcp at `q`, row-major (what an IK answer is verified
        with: one forward kinematics, about 1 us)."""
        model, data = self.model, self._scratch.data
        pin.forwardKinematics(model, data, q)
        return pin.updateFramePlacement(model, data, self.frame_id).homogeneous.ravel().tolist()

    def frame_pose_named(self, q: np.ndarray, frame: str) -> np.ndarray:
        """(4, 4) T_base_frame [m] of the frame named `frame` at `q` (see :func:`frame_id`)."""
        return self.frame_pose(q, frame_id(self.model, frame))

    def frame_pose(self, q: np.ndarray, frame_id: int) -> np.ndarray:
        """(4, 4) T_base_frame [m] of frame `frame_id` at `q`."""
        model, data = self.model, self._scratch.data
        pin.forwardKinematics(model, data, q)
        return pin.updateFramePlacement(model, data, frame_id).homogeneous

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """(6, n) geometric Jacobian of the TCP point, rows (vx vy vz wx wy wz) in the base
        frame (Pinocchio's LOCAL_WORLD_ALIGNED)."""
        # eigenpy hands a one-column matrix back as a vector: keep it 6 x n
        return pin.computeFrameJacobian(
            self.model, self._scratch.data, q, self.frame_id, _LWA
        ).reshape(6, self.dof)

    def local_jacobian(self, q: np.ndarray) -> np.ndarray:
        """(6, n) Jacobian of the TCP frame in its own axes (Pinocchio's LOCAL), for Newton
        steps on log6 of the pose error."""
        return pin.computeFrameJacobian(
            self.model, self._scratch.data, q, self.frame_id, _LOCAL
        ).reshape(6, self.dof)

    def joint_axes(self, q: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Joint axis directions (unit, base frame) and joint origins [m] at `q`."""
        data = self._scratch.data
        J = pin.computeJointJacobians(self.model, data, q).reshape(6, self.dof)
        axes = [J[3:, i].copy() for i in range(self.dof)]
        points = [data.oMi[i + 1].translation.copy() for i in range(self.dof)]
        return axes, points

    # ---------------------------------------------------------------- many configurations
    def sample(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(tcp (N, 4, 4) [m], J (N, 6, n)) at (N, n) joint values."""
        model, data, fid, nv = self.model, self._scratch.data, self.frame_id, self.dof
        n = len(Q)
        tcp = np.empty((n, 4, 4))
        J6 = np.empty((n, 6, nv))
        jac, oMf = pin.computeFrameJacobian, data.oMf
        if nv == 1:  # eigenpy returns a one-column matrix as a vector
            for k in range(n):
                J6[k] = jac(model, data, Q[k], fid, _LWA).reshape(6, 1)
                tcp[k] = oMf[fid].homogeneous
        else:
            for k in range(n):
                J6[k] = jac(model, data, Q[k], fid, _LWA)
                tcp[k] = oMf[fid].homogeneous
        return tcp, J6

    def positions(self, Q: np.ndarray) -> np.ndarray:
        """(N, 3) TCP positions [m] at (N, n) joint values."""
        model, data, fid = self.model, self._scratch.data, self.frame_id
        out = np.empty((len(Q), 3))
        for k in range(len(Q)):
            pin.forwardKinematics(model, data, Q[k])
            out[k] = pin.updateFramePlacement(model, data, fid).translation
        return out

    # ---------------------------------------------------------------- geometry
    def reach_bound(self) -> float:
        """Sum of the lengths of the joint placements after the first joint and of the TCP's
        placement on its joint [m]: no joint origin is farther than this from the TCP."""
        model = self.model
        reach = sum(
            float(np.linalg.norm(model.jointPlacements[j].translation))
            for j in range(2, model.njoints)
        )
        return reach + float(np.linalg.norm(model.frames[self.frame_id].placement.translation))

    def distance_bound(self) -> float:
        """An upper bound of the TCP's distance from the base origin [m] at any joint values,
        the travel of prismatic joints not counted: every joint placement (the first one
        too) and the TCP's placement laid end to end."""
        first = float(np.linalg.norm(self.model.jointPlacements[1].translation))
        return first + self.reach_bound()
