"""The numeric solver of an arm loaded without Pinocchio
(:class:`~pendant.kinematics.serial.SerialChain`): what a closed form asks of it before
Newton is needed (the reach, the residual of an answer, its verification) answered by the
chain's own forward kinematics; Newton itself, on the Pinocchio chain built on first use."""

from __future__ import annotations

import math
import threading
from typing import TYPE_CHECKING

import numpy as np

from ..joints import Joints
from .base import POSITION_TOLERANCE, IkPathResult, IkSolver, pose_residual

if TYPE_CHECKING:
    from ..serial import SerialChain
    from .numeric import NumericSolver

__all__ = ["DeferredNumericSolver"]


class DeferredNumericSolver(IkSolver):
    """:class:`~pendant.kinematics.ik.numeric.NumericSolver` of a
    :class:`~pendant.kinematics.serial.SerialChain`, made (with Pinocchio) on the first call
    that needs Newton. Same arguments, same answers."""

    family = "numeric"

    def __init__(self, chain: SerialChain, joints: Joints, task_rows: tuple[int, ...]):
        self.chain = chain
        self.joints = joints
        self.task_rows = tuple(task_rows)
        self.full_pose = len(self.task_rows) == 6
        largest = np.maximum(np.abs(joints.lower), np.abs(joints.upper))
        travel = np.where(joints.revolute, 0.0, largest)
        self.reach = chain.distance_bound() + float(np.sum(travel))
        self._lock = threading.Lock()
        self._solver: NumericSolver | None = None

    def numeric(self) -> NumericSolver:
        """The numeric solver on the Pinocchio chain (made on the first call)."""
        solver = self._solver
        if solver is None:
            with self._lock:
                if self._solver is None:
                    from .numeric import NumericSolver

                    self._solver = NumericSolver(
                        self.chain.pinocchio(), self.joints, self.task_rows
                    )
                solver = self._solver
        return solver

    # ---------------------------------------------------------------- without Newton
    def residual(self, q, T) -> tuple[float, float] | None:
        """As :meth:`NumericSolver.residual`, by the chain's forward kinematics."""
        R, p = self.chain.fk_rotation_translation(q)
        return pose_residual(R, p, T, self.full_pose)

    def verified(self, q: np.ndarray, T: np.ndarray) -> bool:
        """As :meth:`NumericSolver.verified`, by the chain's forward kinematics."""
        if self.full_pose:
            if math.dist(self.chain.pose_list(q), T.ravel().tolist()) <= POSITION_TOLERANCE:
                return True
        return self.residual(q, T) is not None

    # ---------------------------------------------------------------- Newton
    def solve(self, T, seed, *, restarts: int = 50, max_iterations: int = 100):
        if self.beyond_reach(T):
            return None
        return self.numeric().solve(T, seed, restarts=restarts, max_iterations=max_iterations)

    def solutions(self, T, *, seeds: int = 200) -> list[np.ndarray]:
        if self.beyond_reach(T):
            return []
        return self.numeric().solutions(T, seeds=seeds)

    def solve_path(self, T_path, seed) -> IkPathResult:
        return self.numeric().solve_path(T_path, seed)

    def newton(self, T, q0, max_iterations: int, *, limits: bool = True):
        return self.numeric().newton(T, q0, max_iterations, limits=limits)

    def diagnose(self, done: np.ndarray, T, q_prev) -> IkPathResult:
        return self.numeric().diagnose(done, T, q_prev)

    def best_attempt(self, T, seed) -> tuple[np.ndarray, float, float]:
        return self.numeric().best_attempt(T, seed)
