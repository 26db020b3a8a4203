"""Numeric inverse kinematics for any arm: Levenberg-Marquardt Newton on the pose error
(log6 in the TCP frame for six or more axes, the position alone below six), clamped into the
joint limits, from the seed first and then from random restarts.

Newton returns joint values only where forward kinematics puts the TCP within 1e-9 of the
target: its answers are verified by construction. Targets beyond :attr:`NumericSolver.reach`
are refused before the first iteration."""

from __future__ import annotations

import math

import eigenpy
import numpy as np
import pinocchio as pin

from ..chain import Chain
from ..differential import damped_solve
from ..joints import Joints
from .base import (
    IK_TOLERANCE,
    POSITION_TOLERANCE,
    IkPathResult,
    IkSolver,
    distance_from_base,
    distinct_branches,
    pose_residual,
)

__all__ = ["NumericSolver", "distinct_branches"]

_LWA = pin.LOCAL_WORLD_ALIGNED
_LOCAL = pin.LOCAL
_SUCCESS = eigenpy.ComputationInfo.Success
_EYE6 = np.eye(6)
_EYE6.setflags(write=False)


def _spd_solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with A x = b for a symmetric positive definite A (a damped J J^T): Eigen's Cholesky,
    a third of numpy.linalg.solve's cost on 6 x 6 (the hot path of Newton); LU when the
    Cholesky fails."""
    llt = eigenpy.LLT(A)
    x = llt.solve(b)
    if llt.info() == _SUCCESS:
        return x.reshape(b.shape)
    return np.linalg.solve(A, b)


class NumericSolver(IkSolver):
    """Damped Newton (Levenberg-Marquardt) within the joint limits.

    Args:
        chain: The TCP's kinematics.
        joints: Names and limits.
        task_rows: The rows of the twist the arm controls (all six, or the position rows it
            moves when it has fewer than six axes).
    """

    family = "numeric"

    def __init__(self, chain: Chain, joints: Joints, task_rows: tuple[int, ...]):
        self.chain = chain
        self.joints = joints
        self.task_rows = tuple(task_rows)
        self.full_pose = len(self.task_rows) == 6
        self._infinite = np.full(joints.dof, np.inf)
        largest = np.maximum(np.abs(joints.lower), np.abs(joints.upper))
        travel = np.where(joints.revolute, 0.0, largest)
        self.reach = chain.distance_bound() + float(np.sum(travel))
        """[m] The joint and TCP placements end to end plus the largest travel of every
        prismatic joint: no TCP position is farther from the base."""

    # ---------------------------------------------------------------- IkSolver
    def solve(self, T, seed, *, restarts: int = 50, max_iterations: int = 100):
        if self.beyond_reach(T):
            return None
        joints = self.joints
        q = self.newton(T, seed, max_iterations)
        if q is not None:
            q = joints.nearest_equivalent(q, seed) if np.any(joints.revolute) else q
            if q is not None:
                return q
        rng = np.random.default_rng(12345)
        candidates = []
        for _ in range(restarts):
            q = self.newton(T, joints.random(rng), max_iterations)
            if q is not None:
                q = joints.nearest_equivalent(q, seed)
                if q is not None:
                    candidates.append(q)
                    if len(candidates) >= 4:
                        break
        if candidates:
            w = 1.0 / joints.velocity
            return min(candidates, key=lambda c: float(np.sum(((c - seed) * w) ** 2)))
        return None

    def solutions(self, T, *, seeds: int = 200) -> list[np.ndarray]:
        if self.beyond_reach(T):
            return []
        rng = np.random.default_rng(7)
        found = []
        for _ in range(seeds):
            q = self.newton(T, self.joints.random(rng), 100)
            if q is not None:
                found.append(q)
        return distinct_branches(found, self.joints)

    def solve_path(self, T_path, seed) -> IkPathResult:
        out = np.empty((len(T_path), self.joints.dof))
        q = seed
        for k in range(len(T_path)):
            q_new = None if self.beyond_reach(T_path[k]) else self.newton(T_path[k], q, 30)
            if q_new is None:
                return self.diagnose(out[:k], T_path[k], q)
            out[k] = q_new
            q = q_new
        return IkPathResult(out)

    # ---------------------------------------------------------------- shared with closed forms
    def newton(self, T, q0, max_iterations: int, *, limits: bool = True) -> np.ndarray | None:
        """Damped Newton from `q0`: the converged q (within the limits unless `limits` is
        False), or None."""
        chain = self.chain
        model, data, fid = chain.model, chain.data, chain.frame_id
        if limits:
            lo, hi = self.joints.lower, self.joints.upper
        else:
            lo, hi = -self._infinite, self._infinite
        q = np.minimum(np.maximum(q0, lo), hi)
        dof = chain.dof
        jac, fk, place = pin.computeFrameJacobian, pin.forwardKinematics, pin.updateFramePlacement
        if self.full_pose:
            target = pin.SE3(T[:3, :3], T[:3, 3])
            tol2 = IK_TOLERANCE**2
            lam = 1e-8
            log6, jlog6 = pin.log6, pin.Jlog6
            # one pass computes the placements and every joint's Jacobian: the frame
            # Jacobian is then read off without a second forward kinematics
            joint_jacobians, frame_jacobian = pin.computeJointJacobians, pin.getFrameJacobian
            # ndarray.dot, not @: a third of the cost on these small matrices
            eye = _EYE6
            for _ in range(max_iterations):
                joint_jacobians(model, data, q)
                iMd = place(model, data, fid).actInv(target)
                err = log6(iMd).vector
                e2 = float(err.dot(err))
                if e2 < tol2:
                    return q
                J = jlog6(iMd).dot(frame_jacobian(model, data, fid, _LOCAL).reshape(6, dof))
                # Levenberg-Marquardt step on err(q + dq) ~ err - J dq
                JJt = J.dot(J.T)
                JJt += eye * (lam + 1e-3 * min(e2, 1.0))  # the diagonal
                dq = J.T.dot(_spd_solve(JJt, err))
                step = max(map(abs, dq.tolist()))
                if step > 0.5:  # a full Newton step far from the solution overshoots
                    dq *= 0.5 / step
                q = np.minimum(np.maximum(q + dq, lo), hi)
            return None
        rows = list(self.task_rows)
        diagonal = len(rows) + 1
        p_target = T[:3, 3]
        for _ in range(max_iterations):
            fk(model, data, q)
            err = p_target - place(model, data, fid).translation
            if float(err.dot(err)) < IK_TOLERANCE**2:
                return q
            J = jac(model, data, q, fid, _LWA).reshape(6, dof)[rows]
            e = err[rows]
            JJt = J.dot(J.T)
            JJt.flat[::diagonal] += 1e-8 + 1e-3 * min(float(e.dot(e)), 1.0)
            dq = J.T.dot(_spd_solve(JJt, e))
            step = max(map(abs, dq.tolist()))
            if step > 0.5:
                dq *= 0.5 / step
            q_new = np.minimum(np.maximum(q + dq, lo), hi)
            if np.max(np.abs(q_new - q)) < 1e-14:
                # stuck (e.g. a target off the plane of a planar arm)
                return None if float(err @ err) > 1e-12 else q_new
            q = q_new
        return None

    def residual(self, q, T) -> tuple[float, float] | None:
        """(position [m], orientation [rad]) error of the TCP at `q` from `T` when within the
        1e-6 m / 1e-6 rad tolerance, else None."""
        R, p = self.chain.fk_rotation_translation(q)
        return pose_residual(R, p, T, self.full_pose)

    def verified(self, q: np.ndarray, T: np.ndarray) -> bool:
        """True when the TCP at `q` is within the tolerance of :meth:`residual` of `T`: one
        Pinocchio forward kinematics and, on a full pose, one distance of 16 numbers
        (about 1 us together)."""
        if self.full_pose:
            chain = self.chain
            model = chain.model
            pin.forwardKinematics(model, chain.data, q)
            h = pin.updateFramePlacement(model, chain.data, chain.frame_id).homogeneous
            # sqrt(|dp|^2 + |dR|_F^2) bounds both |dp| and |dR|_F / sqrt(2): within 1e-6,
            # both errors are; otherwise the exact test decides
            if math.dist(h.ravel().tolist(), T.ravel().tolist()) <= POSITION_TOLERANCE:
                return True
        return self.residual(q, T) is not None

    def diagnose(self, done: np.ndarray, T, q_prev) -> IkPathResult:
        """Why a path has no solution at `T` after `done`: a joint limit (a solution exists
        without the limits) or the workspace (with the residual from the last sample, or how
        far beyond :attr:`reach` `T` is)."""
        if self.beyond_reach(T):
            return IkPathResult(
                done,
                failed_at=len(done),
                reason="unreachable",
                residual=distance_from_base(T) - self.reach,
            )
        q = self.newton(T, q_prev, 60, limits=False)
        if q is not None:
            over = np.maximum(self.joints.lower - q, q - self.joints.upper)
            return IkPathResult(
                done, failed_at=len(done), reason="joint-limit", joint=int(np.argmax(over))
            )
        _, p = self.chain.fk_rotation_translation(q_prev)
        return IkPathResult(
            done,
            failed_at=len(done),
            reason="unreachable",
            residual=float(np.linalg.norm(p - T[:3, 3])),
        )

    def best_attempt(self, T, seed) -> tuple[np.ndarray, float, float]:
        """(q, position error [m], orientation error [rad]) of the nearest the arm gets to
        `T` from `seed` within the limits (damped resolved-rate descent), for messages."""
        joints, rows = self.joints, list(self.task_rows)
        best = joints.clip(seed)
        for _ in range(200):
            R, p = self.chain.fk_rotation_translation(best)
            err = np.concatenate([T[:3, 3] - p, pin.log3(T[:3, :3] @ R.T)])
            J = self.chain.jacobian(best)[rows]
            dq = damped_solve(J, err[rows], 5e-2, 1.0)
            step = float(np.max(np.abs(dq))) if dq.size else 0.0
            if step > 0.2:
                dq *= 0.2 / step
            best = joints.clip(best + dq)
        R, p = self.chain.fk_rotation_translation(best)
        dp = float(np.linalg.norm(p - T[:3, 3]))
        dr = float(np.linalg.norm(pin.log3(R.T @ T[:3, :3]))) if self.full_pose else 0.0
        return best, dp, dr
