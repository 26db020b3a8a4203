"""One interface for every inverse kinematics solver, and what solving a path returns.

A solver is bound to one TCP (a :class:`~pendant.kinematics.chain.Chain`) and the joint
limits; it is immutable and safe to call from several threads. :class:`IkSolver` names the
three questions a teach pendant asks: the solution nearest a seed (a target), every branch
(the arm configurations of a pose), and a continuous solution along a sampled path (LIN,
CIRC). The closed forms (UR, spherical wrist) and the numeric solver answer all three.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

__all__ = ["IkSolver", "IkPathResult", "IK_TOLERANCE"]

IK_TOLERANCE = 1e-9
"""Newton iterations stop when the pose error (the norm of log6 of the error transform, m and
rad together; the position alone below six axes) is under this. Solutions are accepted within
1e-6 m and 1e-6 rad."""


@dataclass(frozen=True)
class IkPathResult:
    """Inverse kinematics along a sampled path (see :meth:`IkSolver.solve_path`)."""

    q: np.ndarray
    """(K, n) joint values of the samples solved, K = N when all were."""
    failed_at: int | None = None
    """Index of the first sample without a solution, or None."""
    reason: str = ""
    """'unreachable' or 'joint-limit' when failed_at is set."""
    joint: int | None = None
    """Index of the joint whose limit the path leaves ('joint-limit')."""
    residual: float = 0.0
    """Position error of the best attempt at the failing sample [m]."""


class IkSolver(ABC):
    """Inverse kinematics of one TCP within the joint limits. Inputs are checked by the
    caller (:class:`~pendant.kinematics.model.Robot`): finite float arrays of the right
    shapes, poses ``T_base_tcp`` [m], joint values [rad or m]."""

    family: str
    """'ur', 'spherical-wrist' (closed forms) or 'numeric'."""

    @abstractmethod
    def solve(
        self, T: np.ndarray, seed: np.ndarray, *, restarts: int, max_iterations: int
    ) -> np.ndarray | None:
        """The solution within limits nearest `seed` (joint distance weighted by 1/velocity
        limit), or None. `restarts` and `max_iterations` bound a numeric search."""

    @abstractmethod
    def solutions(self, T: np.ndarray, *, seeds: int) -> list[np.ndarray]:
        """Every distinct solution within limits (all branches of a closed form; those found
        from `seeds` random starts otherwise), each revolute joint nearest the home value."""

    @abstractmethod
    def solve_path(self, T_path: np.ndarray, seed: np.ndarray) -> IkPathResult:
        """Solutions at every sample of (N, 4, 4) poses, each continuing from the one before
        (one branch, revolute joints unwrapped), stopping at the first sample without one."""
