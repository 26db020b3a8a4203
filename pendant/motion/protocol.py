"""What motion planning needs from a robot model: a small Protocol, so that the motion layer
depends on these few properties and methods and not on how the model is built.
:class:`pendant.kinematics.Robot` is one; a test double or another backend may be another."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    from ..kinematics import IkPathResult, Singularity

__all__ = ["Kinematics"]


class Kinematics(Protocol):
    """A robot with a TCP, as PTP, LIN and CIRC planning use it (SI units throughout)."""

    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> tuple[str, ...]: ...
    @property
    def revolute(self) -> np.ndarray:
        """(n,) bool: revolute joints [rad], else prismatic [m]."""

    @property
    def lower_limits(self) -> np.ndarray: ...
    @property
    def upper_limits(self) -> np.ndarray: ...
    @property
    def velocity_limits(self) -> np.ndarray: ...
    @property
    def acceleration_limits(self) -> np.ndarray: ...
    @property
    def full_pose(self) -> bool:
        """True when the TCP pose (position and orientation) is controlled."""

    @property
    def task_rows(self) -> tuple[int, ...]:
        """Rows of the twist (vx vy vz wx wy wz) the robot controls."""

    @property
    def curvature_bound(self) -> float:
        """Upper bound of |d2 p / dq_i dq_j| of the TCP position [m]."""

    def check_q(self, q, argument: str = "q") -> np.ndarray:
        """`q` as a finite (n,) float array, or InvalidInputError."""

    def fk(self, q) -> np.ndarray:
        """(4, 4) T_base_tcp [m]."""

    def fk_positions(self, Q) -> np.ndarray:
        """(N, 3) TCP positions [m] at (N, n) joint values."""

    def sample(self, Q) -> tuple[np.ndarray, np.ndarray]:
        """(N, 4, 4) TCP poses and (N, m, n) task Jacobians at (N, n) joint values."""

    def ik_path(self, T_path, seed) -> IkPathResult:
        """IK along (N, 4, 4) poses from `seed`, on one branch."""

    def singularity(self, q) -> Singularity:
        """How near `q` is to a singular configuration, and which."""
