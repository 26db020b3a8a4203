"""The :class:`~pendant.kinematics.ik.base.IkSolver` interface over a recognised closed
form (:mod:`pendant.kinematics.ik.closed_form`): joint limits, the branch nearest a seed,
and branch following along a path."""

from __future__ import annotations

import math

import numpy as np

from ..joints import Joints
from .base import IkPathResult, IkSolver
from .closed_form import ClosedFormIK
from .numeric import NumericSolver, distinct_branches

__all__ = ["ClosedFormSolver"]

_TWO_PI = 2.0 * math.pi


class ClosedFormSolver(IkSolver):
    """Closed-form IK (every branch in about 10 us) within the joint limits.

    Args:
        closed_form: The recognised closed form of the TCP.
        joints: Names and limits.
        numeric: The numeric solver of the same TCP, which says why a path stops (a joint
            limit or the workspace) and checks residuals.
    """

    def __init__(self, closed_form: ClosedFormIK, joints: Joints, numeric: NumericSolver):
        self.closed_form = closed_form
        self.family = closed_form.family
        self.joints = joints
        self.numeric = numeric

    def solve(self, T, seed, *, restarts: int = 0, max_iterations: int = 0):
        # the closed form is exact (checked against Pinocchio when it was recognised): no
        # residual check here
        j = self.joints
        q = self.closed_form.nearest(T, seed.tolist(), j.lower_list, j.upper_list, j.seed_weights)
        if q is None:
            return None
        # the limits were widened by 1e-9 for the search: clamp back onto them
        return np.array(
            [
                lo if v < lo else hi if v > hi else v
                for v, lo, hi in zip(q, j.lower_exact, j.upper_exact, strict=True)
            ]
        )

    def solutions(self, T, *, seeds: int = 0) -> list[np.ndarray]:
        found = []
        for row in self.closed_form.solutions(T):
            if np.all(np.isfinite(row)):
                q = self.joints.nearest_equivalent(row, self.joints.home)
                if q is not None and self.numeric.residual(q, T) is not None:
                    found.append(q)
        return distinct_branches(found, self.joints)

    def solve_path(self, T_path, seed) -> IkPathResult:
        if len(T_path) <= 1:
            return self.numeric.solve_path(T_path, seed)
        Q = self.closed_form.solutions_batch(T_path)  # (N, B, n), NaN: no such branch
        N, B, n = Q.shape
        two_pi = _TWO_PI
        # first sample: the branch nearest the seed
        d0 = (Q[0] - seed + math.pi) % two_pi - math.pi
        d0 = np.sum(d0 * d0, axis=1)
        d0[np.isnan(d0)] = np.inf
        b = int(np.argmin(d0))
        if not np.isfinite(d0[b]):
            return self.numeric.diagnose(np.empty((0, n)), T_path[0], seed)
        # follow branch b while it stays the nearest to itself from sample to sample; where
        # another branch is nearer (branches meet at singularities), switch to it
        chain = np.empty(N, dtype=int)
        chain[0] = b
        failed, start = None, 1
        while start < N:
            prev = Q[start - 1 : N - 1, b]
            # angles are in (-pi, pi]: the wrapped difference is min(|d|, 2 pi - |d|)
            step = np.abs(Q[start:N] - prev[:, None, :])
            np.minimum(step, two_pi - step, out=step)
            dist = np.einsum("kbi,kbi->kb", step, step)
            dist[np.isnan(dist)] = np.inf
            best = np.argmin(dist, axis=1)
            # leave b where another branch is nearer, or where b itself ends (NaN: when no
            # branch is left there, argmin of all-inf rows may well be b)
            off = np.flatnonzero((best != b) | ~np.isfinite(dist[:, b]))
            if off.size == 0 and np.isfinite(dist[-1, b]):
                chain[start:] = b
                break
            j = int(off[0]) if off.size else len(best) - 1
            chain[start : start + j] = b
            k = start + j
            if not np.isfinite(dist[j, best[j]]):
                failed = k
                break
            b = int(best[j])
            chain[k] = b
            start = k + 1
        K = N if failed is None else failed
        Qc = Q[np.arange(K), chain[:K]]
        steps = np.diff(Qc, axis=0)
        steps = (steps + math.pi) % two_pi - math.pi
        q0 = seed + ((Qc[0] - seed + math.pi) % two_pi - math.pi)
        q = np.concatenate([q0[None], q0 + np.cumsum(steps, axis=0)]) if K > 1 else q0[None]
        lower, upper = self.joints.lower, self.joints.upper
        outside = (q < lower - 1e-9) | (q > upper + 1e-9)
        if outside.any():
            k = int(np.flatnonzero(outside.any(axis=1))[0])
            joint = int(np.flatnonzero(outside[k])[0])
            return IkPathResult(q[:k], failed_at=k, reason="joint-limit", joint=joint)
        if failed is not None:
            return self.numeric.diagnose(q, T_path[K], q[-1])
        return IkPathResult(q)
