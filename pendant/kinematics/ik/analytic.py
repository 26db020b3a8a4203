"""The :class:`~pendant.kinematics.ik.base.IkSolver` interface over a recognised closed
form (:mod:`pendant.kinematics.ik.closed_form`): joint limits, the branch nearest a seed,
and branch following along a path.

The branch nearest a seed is found by a branch-and-bound search over the closed form's sign
choices (:meth:`ClosedFormIK.nearest`: from a nearby seed one branch and the first joints of
the others; the same answer as enumerating all eight), as code generated for the arm and its
limits (:meth:`ClosedFormIK.compile_nearest`, 3.7 us), on the floats that the pose's check
made (:meth:`solve_floats`). :meth:`ClosedFormSolver.try_solve`, Robot.ik's fast path, is
one generated function of the checks, that search and the verification (7 us in all).

Every answer is verified by forward kinematics before it is returned: one FK of the chain
for a single pose (``pose_list``: Pinocchio's, about 1 us; an arm loaded without Pinocchio,
until Pinocchio is in the process, the product of exponentials in plain Python, about 8 us),
the closed form's vectorised product of exponentials for a path
(with the Jacobians, which the path result hands on: about 0.6 us a sample). Where the
closed form's answer misses the target by more than 1e-6 m or 1e-6 rad (it never has within
the reach; it is the guard against numerical trouble), Newton from that answer decides."""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from ..joints import Joints
from .base import (
    ORIENTATION_TOLERANCE,
    POSITION_TOLERANCE,
    TRY_SOLVE_NAMES,
    IkPathResult,
    IkSolver,
    distinct_branches,
    try_solve_head,
)
from .closed_form import ClosedFormIK

if TYPE_CHECKING:
    from .numeric import NumericSolver

__all__ = ["ClosedFormSolver"]

_TWO_PI = 2.0 * math.pi
_dist = math.dist

# The head of ClosedFormSolver.try_solve: the checks of the pose and the seed (base.py)
_TRY_SOLVE_HEAD = try_solve_head(6, "r", ("px", "py", "pz"), "q1s, q2s, q3s, q4s, q5s, q6s")

# its tail: the answer verified by one FK of the chain (Chain.pose_list or
# SerialChain.pose_list), sqrt(|dp|^2 + |dR|_F^2) within 1e-6 (which bounds both errors);
# a miss is left to the general path (Newton from the answer)
_TRY_SOLVE_TAIL = """\
    if best is None:
        return None
    q = _np_array(best)
    if _dist(_POSE_LIST(q), flat) <= _POSITION_TOLERANCE:
        return q
    return None
"""


class ClosedFormSolver(IkSolver):
    """Closed-form IK (the nearest branch in about 5 us, every branch in about 6 us) within
    the joint limits.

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
        self.reach = numeric.reach
        self._chain = numeric.chain
        self._limits = closed_form.limits(
            joints.lower_exact, joints.upper_exact, joints.seed_weights, slack=1e-9
        )

    def solve(self, T, seed, *, restarts: int = 0, max_iterations: int = 0):
        return self.solve_floats(T, T.ravel().tolist(), seed)

    def solve_floats(
        self, T, floats, seed, seed_floats=None, *, restarts: int = 0, max_iterations: int = 0
    ):
        q = self._nearest(floats, seed.tolist() if seed_floats is None else seed_floats)
        if q is None:
            return None
        q = np.array(q)
        # verified by one FK (NumericSolver.verified, inlined: this is the hot path):
        # sqrt(|dp|^2 + |dR|_F^2) within 1e-6 bounds both errors
        if _dist(self._chain.pose_list(q), floats) <= POSITION_TOLERANCE:
            return q
        if self.numeric.residual(q, T) is not None:
            return q
        return self._newton_from(q, T, seed)

    def try_solve(self, T, seed):
        """:meth:`IkSolver.try_solve` by a function generated for this arm and these limits:
        the checks of the pose and the seed, the search of
        :meth:`ClosedFormIK.compile_nearest` (its source, :meth:`ClosedFormIK.nearest_source`)
        and the verification by one FK of the chain, in one Python function (no calls but the
        FK's). Compiled on the first call (2 to 3 ms, which a program without single-pose IK
        does not spend): it replaces this method."""
        body, namespace = self.closed_form.nearest_source(self._limits)
        extra = {
            **TRY_SOLVE_NAMES,
            "_dist": _dist,
            "_POSE_LIST": self._chain.pose_list,
            "_POSITION_TOLERANCE": POSITION_TOLERANCE,
        }
        assert not extra.keys() & namespace.keys()
        namespace |= extra
        source = _TRY_SOLVE_HEAD + body + _TRY_SOLVE_TAIL
        exec(compile(source, f"<closed-form try_solve: {self.family}>", "exec"), namespace)
        self.try_solve = namespace["try_solve"]
        self.try_solve_source = source
        return self.try_solve(T, seed)

    def _nearest(self, floats: list[float], seed: list[float]) -> list[float] | None:
        """ClosedFormIK.nearest within the limits, by the code generated for this arm and
        these limits (ClosedFormIK.compile_nearest), compiled on the first call (2 to 3 ms
        that a program without single-pose IK does not spend): it replaces this method."""
        nearest = self.closed_form.compile_nearest(self._limits)
        self._nearest = nearest
        return nearest(floats, seed)

    def solutions(self, T, *, seeds: int = 0) -> list[np.ndarray]:
        found = []
        for row in self.closed_form.solutions(T):
            if np.all(np.isfinite(row)):
                q = self.joints.nearest_equivalent(row, self.joints.home)
                if q is not None and self.numeric.verified(q, T):
                    found.append(q)
        return distinct_branches(found, self.joints)

    def solve_path(self, T_path, seed) -> IkPathResult:
        if len(T_path) <= 1:
            return self.numeric.solve_path(T_path, seed)
        res = self._follow_branches(T_path, seed)
        if not len(res.q):
            return res
        # one pass of forward kinematics verifies the samples and gives the caller the
        # poses and Jacobians there (what a planner computes next)
        tcp, J = self.closed_form.forward_jacobian(res.q)
        k = self._first_missed(tcp, T_path)
        if k is None:
            return dataclasses.replace(res, tcp=tcp, jacobian=J)
        # the closed form missed sample k: Newton takes the path on from the sample before
        rest = self.numeric.solve_path(T_path[k:], res.q[k - 1] if k else seed)
        return IkPathResult(
            np.concatenate([res.q[:k], rest.q]),
            failed_at=None if rest.failed_at is None else k + rest.failed_at,
            reason=rest.reason,
            joint=rest.joint,
            residual=rest.residual,
        )

    def _newton_from(self, q, T, seed) -> np.ndarray | None:
        """Newton from the closed form's answer `q`, which missed `T`: its converged answer
        within the limits nearest `seed`, or None."""
        q = self.numeric.newton(T, q, 30)
        return None if q is None else self.joints.nearest_equivalent(q, seed)

    def _first_missed(self, tcp: np.ndarray, T_path: np.ndarray) -> int | None:
        """Index of the first of the TCP poses `tcp` (K, 4, 4) that is not within the
        tolerance of its target pose in `T_path`, or None."""
        D = tcp - T_path[: len(tcp)]
        # |dp|^2 + |dR|_F^2 within 1e-12 bounds both errors; the others are decided exactly,
        # |dR|_F / sqrt(2) being the angle for small angles (as in NumericSolver.residual)
        doubt = np.flatnonzero(np.einsum("kij,kij->k", D, D) > POSITION_TOLERANCE**2)
        if not doubt.size:
            return None
        dp, dR = D[doubt, :3, 3], D[doubt, :3, :3]
        missed = (np.einsum("ki,ki->k", dp, dp) > POSITION_TOLERANCE**2) | (
            np.einsum("kij,kij->k", dR, dR) > 2.0 * ORIENTATION_TOLERANCE**2
        )
        return int(doubt[np.argmax(missed)]) if missed.any() else None

    def _follow_branches(self, T_path, seed) -> IkPathResult:
        """The closed form's solutions along the path, on one branch where it can."""
        fast = self._follow_one_branch(T_path, seed)
        if fast is not None:
            return fast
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
        return self._unwrapped(Q[np.arange(K), chain[:K]], failed, T_path, seed)

    def _follow_one_branch(self, T_path, seed) -> IkPathResult | None:
        """What :meth:`_follow_branches` gives, computing one branch instead of eight when
        the path provably stays on it; None otherwise (a branch ends, or another comes
        near: a singularity).

        The branch nearest the seed at the first sample is chosen as there (when it is
        nearest by a margin); it stays the nearest to itself at sample k when every other
        branch is more than twice the step from sample k - 1 to k away from it (then, by
        the triangle inequality, farther from sample k - 1 than the step), which
        :meth:`ClosedFormIK.branch_batch`'s bound decides. The joint values are the same
        numbers as the eight-branch solution's row."""
        N = len(T_path)
        if N < 3:
            return None
        two_pi = _TWO_PI
        # the single-pose closed form (the batch's overhead on one pose is 100 us); it only
        # picks the branch, by a margin, and branch_batch's own first row must agree
        Q0 = self.closed_form.solutions(T_path[0])  # (8, n)
        d0 = (Q0 - seed + math.pi) % two_pi - math.pi
        d0 = np.sum(d0 * d0, axis=1)
        d0[np.isnan(d0)] = np.inf
        order = np.argsort(d0)
        b = int(order[0])
        if not np.isfinite(d0[b]) or not d0[order[1]] > d0[b] + 1e-9:
            return None
        Q, sep = self.closed_form.branch_batch(T_path, b)
        step = np.abs(np.diff(Q, axis=0))
        np.minimum(step, two_pi - step, out=step)
        step = np.sqrt(np.einsum("ki,ki->k", step, step))
        # NaN (no solution on the branch, or no bound) compares False: the slow path decides
        if not np.all(sep[1:] > 2.0 * step + 1e-9) or not np.isfinite(Q[0]).all():
            return None
        return self._unwrapped(Q, None, T_path, seed)

    def _unwrapped(self, Qc, failed, T_path, seed) -> IkPathResult:
        """The joint values `Qc` (K, n) along the path, revolute joints unwrapped from the
        seed on (no 2 pi jumps), up to the first sample outside the limits; `failed`: the
        sample after the last of `Qc` has no solution (None: every sample has one)."""
        two_pi = _TWO_PI
        K = len(Qc)
        # q = Qc + 2 pi m, m whole turns: from the seed at the first sample, then one turn
        # more or less where a step crosses the cut. Exact (no sum of steps to drift), and
        # the same numbers whichever sample the path is taken up from with that sample's q
        # as the seed (what a path solved in chunks does)
        m = -np.floor((Qc[0] - seed + math.pi) * (1.0 / two_pi))
        steps = np.diff(Qc, axis=0)
        cross = np.abs(steps) >= math.pi  # np.remainder over every step was 130 us a path
        if cross.any():
            turns = np.zeros((K, Qc.shape[1]))
            turns[1:][cross] = -np.floor((steps[cross] + math.pi) * (1.0 / two_pi))
            m = m + np.cumsum(turns, axis=0)
        q = Qc + two_pi * m
        lower, upper = self.joints.lower, self.joints.upper
        outside = (q < lower - 1e-9) | (q > upper + 1e-9)
        if outside.any():
            k = int(np.flatnonzero(outside.any(axis=1))[0])
            joint = int(np.flatnonzero(outside[k])[0])
            return IkPathResult(q[:k], failed_at=k, reason="joint-limit", joint=joint)
        if failed is not None:
            return self.numeric.diagnose(q, T_path[K], q[-1])
        return IkPathResult(q)
