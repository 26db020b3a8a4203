"""One interface for every inverse kinematics solver, and what solving a path returns.

A solver is bound to one TCP (a :class:`~pendant.kinematics.chain.Chain`) and the joint
limits; it is immutable and safe to call from several threads. :class:`IkSolver` names the
three questions a teach pendant asks: the solution nearest a seed (a target), every branch
(the arm configurations of a pose), and a continuous solution along a sampled path (LIN,
CIRC). The closed forms (UR, spherical wrist) and the numeric solver answer all three.

Every answer is verified before a solver returns it: the TCP at the returned joint values is
within :data:`POSITION_TOLERANCE` and :data:`ORIENTATION_TOLERANCE` of the target (Newton
stops only on such a residual; a closed-form answer is checked by forward kinematics). A
target farther from the base than the arm's :attr:`IkSolver.reach` has no solution, and no
solver computes with it: that keeps absurd positions (1e200 m) away from the arithmetic.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

__all__ = [
    "try_solve_head",
    "IkSolver",
    "IkPathResult",
    "IK_TOLERANCE",
    "POSITION_TOLERANCE",
    "ORIENTATION_TOLERANCE",
    "distance_from_base",
    "distinct_branches",
    "pose_residual",
]

IK_TOLERANCE = 1e-9
"""Newton iterations stop when the pose error (the norm of log6 of the error transform, m and
rad together; the position alone below six axes) is under this. Solutions are accepted within
1e-6 m and 1e-6 rad."""

POSITION_TOLERANCE = 1e-6
"""[m] Largest TCP position error of an accepted solution."""
ORIENTATION_TOLERANCE = 1e-6
"""[rad] Largest TCP orientation error of an accepted solution (full-pose arms)."""


def distance_from_base(T: np.ndarray) -> float:
    """|p| [m] of the translation of a 4x4 pose, without overflow (inf only when |p| itself
    exceeds the largest float)."""
    x, y, z = T[:3, 3].tolist()
    return math.hypot(x, y, z)


def pose_residual(R: np.ndarray, p: np.ndarray, T: np.ndarray, full_pose: bool):
    """(position [m], orientation [rad]) error of the TCP pose (R, p) from `T` when within
    the 1e-6 m / 1e-6 rad tolerance (the position alone unless `full_pose`), else None."""
    dp = math.hypot(*(p - T[:3, 3]).tolist())  # no overflow for a target at 1e200 m
    if not full_pose:
        return (dp, 0.0) if dp <= POSITION_TOLERANCE else None
    # |R_a - R_b|_F = 2 sqrt(2) sin(angle / 2) ~ sqrt(2) angle for small angles
    dR = R - T[:3, :3]
    dr = math.sqrt(float(np.einsum("ij,ij->", dR, dR)) / 2.0)
    return (dp, dr) if dp <= POSITION_TOLERANCE and dr <= ORIENTATION_TOLERANCE else None


def distinct_branches(found: list[np.ndarray], joints) -> list[np.ndarray]:
    """The solutions of `found` that differ by more than 1e-4 once revolute joints are
    wrapped (joint values differing by whole turns are one branch), sorted."""
    distinct: list[np.ndarray] = []
    for q in found:
        wrapped = joints.wrap(q)
        if all(np.max(np.abs(joints.wrap(wrapped - joints.wrap(d)))) > 1e-4 for d in distinct):
            distinct.append(q)
    distinct.sort(key=lambda q: tuple(np.round(q, 6)))
    return distinct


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
    """Position error of the best attempt at the failing sample [m] (beyond the reach: how
    far beyond it the sample is, a lower bound of any attempt's error)."""
    tcp: np.ndarray | None = None
    """(K, 4, 4) TCP poses at :attr:`q` when the solver computed them on the way (closed
    forms verify their answers by forward kinematics), else None."""
    jacobian: np.ndarray | None = None
    """(K, 6, n) Jacobians (base frame, at the TCP) at :attr:`q` with :attr:`tcp`, or None."""


class IkSolver(ABC):
    """Inverse kinematics of one TCP within the joint limits. Inputs are checked by the
    caller (:class:`~pendant.kinematics.model.Robot`): finite float arrays of the right
    shapes, poses ``T_base_tcp`` [m], joint values [rad or m]."""

    family: str
    """'ur', 'spherical-wrist', 'spherical-shoulder-7r' (closed forms) or 'numeric'."""
    reach: float
    """[m] An upper bound of the TCP's distance from the base origin at any joint values
    within the limits."""

    def beyond_reach(self, T: np.ndarray) -> bool:
        """True when the position of the pose `T` is farther from the base than
        :attr:`reach` plus :data:`POSITION_TOLERANCE`: no solution can be accepted there."""
        return distance_from_base(T) > self.reach + POSITION_TOLERANCE

    @abstractmethod
    def solve(
        self, T: np.ndarray, seed: np.ndarray, *, restarts: int, max_iterations: int
    ) -> np.ndarray | None:
        """The solution within limits nearest `seed` (joint distance weighted by 1/velocity
        limit), or None. `restarts` and `max_iterations` bound a numeric search."""

    def solve_floats(
        self,
        T: np.ndarray,
        floats: list[float],
        seed: np.ndarray,
        seed_floats: list[float] | None = None,
        *,
        restarts: int,
        max_iterations: int,
    ) -> np.ndarray | None:
        """:meth:`solve` given also the 16 entries of `T` row by row as floats and the seed
        as floats (which the caller's checks made: a closed form computes with them)."""
        return self.solve(T, seed, restarts=restarts, max_iterations=max_iterations)

    def try_solve(self, T, seed) -> np.ndarray | None:
        """:meth:`solve_floats`'s answer where it is quick to find, else None: the fast path
        of single-pose IK, called with the caller's unchecked arguments before anything else.

        An implementation checks `T` and `seed` as the caller would (a (4, 4) float64 pose, a
        (dof,) float64 seed; the same conditions) and returns a verified answer, or None for
        anything it does not decide: arguments of other types or invalid values, no solution,
        an answer that missed. The caller then takes the general path (checks with their
        error messages, :meth:`solve_floats`), so that None never changes an outcome.
        This default decides nothing."""
        return None

    @abstractmethod
    def solutions(self, T: np.ndarray, *, seeds: int) -> list[np.ndarray]:
        """Every distinct solution within limits (all branches of a closed form; those found
        from `seeds` random starts otherwise), each revolute joint nearest the home value."""

    @abstractmethod
    def solve_path(self, T_path: np.ndarray, seed: np.ndarray) -> IkPathResult:
        """Solutions at every sample of (N, 4, 4) poses, each continuing from the one before
        (one branch, revolute joints unwrapped), stopping at the first sample without one."""


TRY_SOLVE_NAMES = {"_ndarray": np.ndarray, "_F64": np.dtype(np.float64), "_hypot": math.hypot}
"""The names :func:`try_solve_head`'s source uses, for the namespace it is compiled in."""


def try_solve_head(dof: int, rotation: str, position: tuple[str, str, str], seed: str) -> str:
    """The head of a generated ``try_solve(T, seed_array)`` (the closed forms' fast path of
    Robot.ik): the conditions of :func:`~pendant.kinematics.checks.check_transform_floats`
    and :func:`~pendant.kinematics.checks.check_q_floats` on a float64 (4, 4) pose and a
    (`dof`,) seed in plain float arithmetic, every failure returning None (Robot.ik's general
    path then decides, with its error message; keep the two in step). It binds ``flat`` (the
    pose's 16 floats), the rotation entries ``<rotation>ij``, the position's three `position`
    names, and unpacks the seed's floats into the comma-separated names `seed`."""
    r = [[f"{rotation}{i}{j}" for j in range(3)] for i in range(3)]
    x, y, z = position
    pose = ", ".join([*r[0], x, *r[1], y, *r[2], z, "l0", "l1", "l2", "l3"])

    def dot(a: int, b: int) -> str:
        return " + ".join(f"{r[i][a]} * {r[i][b]}" for i in range(3))

    (a, b, c), (d, e, f), (g, h, i) = r
    return f"""\
def try_solve(T, seed_array):
    if type(T) is not _ndarray or T.dtype is not _F64 or T.shape != (4, 4):
        return None
    if type(seed_array) is not _ndarray or seed_array.dtype is not _F64:
        return None
    if seed_array.shape != ({dof},):
        return None
    flat = T.ravel().tolist()
    {pose} = flat
    if not ({x} - {x} == 0.0 and {y} - {y} == 0.0 and {z} - {z} == 0.0):
        return None
    if l0 != 0.0 or l1 != 0.0 or l2 != 0.0 or l3 != 1.0:
        return None
    if not (
        -1e-06 <= {dot(0, 0)} - 1.0 <= 1e-06
        and -1e-06 <= {dot(1, 1)} - 1.0 <= 1e-06
        and -1e-06 <= {dot(2, 2)} - 1.0 <= 1e-06
        and -1e-06 <= {dot(0, 1)} <= 1e-06
        and -1e-06 <= {dot(1, 2)} <= 1e-06
        and -1e-06 <= {dot(2, 0)} <= 1e-06
    ):
        return None
    if (
        {a} * ({e} * {i} - {f} * {h})
        - {b} * ({d} * {i} - {f} * {g})
        + {c} * ({d} * {h} - {e} * {g})
    ) < 0:
        return None
    seed = seed_array.tolist()
    if not _hypot(*seed) < 1e150:
        return None
    {seed} = seed
"""
