"""Closed-form (analytic) inverse kinematics for the two classic 6R arm geometries.

:func:`recognise` inspects a Pinocchio model and, when its six revolute joints form one of
the two families below, returns a :class:`ClosedFormIK` that gives all (up to 8) joint
solutions of a TCP pose in about 6 us (one pose, plain ``math``; the one nearest a seed
within joint limits in about 5 us, :meth:`ClosedFormIK.nearest`, or 3.7 us by the code
generated for the arm, :meth:`ClosedFormIK.compile_nearest`) or about 2 us per pose
(batches, numpy):

``"spherical-wrist"``
    The "OPW" geometry of KUKA, ABB, FANUC, ... arms: axis 1 perpendicular to axis 2, axes 2
    and 3 parallel, axis 4 perpendicular to axis 3, and axes 4, 5, 6 meeting in one point
    (the wrist centre) with 4 _|_ 5 _|_ 6.  Shoulder and forearm offsets are allowed.
``"ur"``
    The Universal Robots geometry: axis 1 perpendicular to axis 2, axes 2, 3, 4 parallel,
    5 _|_ 4, 6 _|_ 5 and axes 5 and 6 intersecting (the wrist is not spherical).

How it works
------------
Pinocchio's forward kinematics of a serial chain of revolute joints is a product of
exponentials, ``T(q) = exp(S1 q1) ... exp(S6 q6) M``, where ``S_i`` is the axis of joint
``i`` (direction and a point, in the base frame) at a reference configuration and ``M`` the
TCP placement there.  :func:`recognise` reads the axes from the model (world Jacobian and
joint placements), checks the family's conditions, and chooses a canonical *home*
configuration ``q_home`` (joint zero offsets) and a canonical base frame ``B`` (origin on
axis 1, z along axis 1, y along axis 2) in which the axes take the textbook directions:

* spherical wrist: axes 1..6 along z, y, +-y, x, y, x;
* UR: axes 1..6 along z, y, +-y, +-y, z, y.

In these coordinates the inverse kinematics reduces to the classical sub-problems, each
solved with ``atan2`` in a form that stays accurate at singularities:

* spherical wrist: joint 1 from the plane (normal to axis 2) that must contain the wrist
  centre, joints 2 and 3 from the planar two-link arm that reaches it, joints 4, 5, 6 from
  an X-Y-X Euler split of the remaining rotation;
* UR: joint 1 the same way, with the point where axes 5 and 6 meet; then a Y-Z-Y Euler
  split of ``Rz(-q1) R`` gives joint 5, joint 6 and the sum of joints 2 + 3 + 4, which
  places the axis-4 point; joints 2 and 3 from the two-link arm that reaches it.

Joint values are then
``q_i = q_home_i + sign_i * angle_i``, wrapped to ``(-pi, pi]``.  Any base placement, tool
placement, joint sign flips and zero offsets are therefore handled without DH tables and
without hard-coded robot names.  Finally :func:`recognise` verifies its result against
Pinocchio at random configurations and returns ``None`` on any disagreement.

Branches
--------
Row ``4 * shoulder + 2 * elbow + wrist`` of :meth:`ClosedFormIK.solutions` holds the branch
with the given sign choices (0: "+", 1: "-").  "shoulder" picks the solution of the shoulder
equation ``theta1 = beta +- acos(.)``, "elbow" the solution ``theta3 = phi0 +- acos(.)`` of
the two-link arm, and "wrist" the sign of the sine of the canonical joint-5 angle (the
angle from axis 4 to axis 6: 0 is ``>= 0``, 1 is ``<= 0``).  The same index means the same
sign choices for every pose, so a path that stays away from singularities keeps a
continuous solution on a fixed row.  Which row is "elbow up" or "front" on a given robot
depends on its conventions.

Singularities
-------------
Every returned row reproduces the pose, singular or not.  Where the IK has a continuum
(axes 4 and 6 aligned, e.g. q5 = 0), one member is returned: with a spherical wrist any
split of q4 / q6 (decided by rounding); on a UR, whose axes 2, 3, 4 and 6 are then all
parallel, the sum q2 + q3 + q4 is chosen to put the elbow mid-range (two choices, one per
wrist row).  At the shoulder and elbow singularities the two branches coincide.

Targets
-------
No target gets near the arithmetic with numbers that could overflow.  A TCP position
farther from the base origin than :attr:`ClosedFormIK.reach` (the joint origins and the TCP
laid end to end, about 1 m) plus 1e-6 m has no branch: :meth:`ClosedFormIK.solutions` gives
NaN rows and :meth:`ClosedFormIK.nearest` None, decided by comparing the squared distance
with the squared reach in floats (a coordinate of 1e200 m squares to inf, which compares as
far; nothing is raised).  Everything within the reach is of the size of the arm, so no
intermediate result overflows.  Tiny coordinates (1e-300 m, subnormals down to 5e-324 m)
are ordinary numbers: added to the arm's dimensions they vanish in rounding (a square of
one underflows to zero), so a position that close to the base origin is solved as the
origin itself, which it is within 1e-300 m.  Non-finite poses give NaN
(:class:`~pendant.kinematics.model.Robot` refuses them before).  The caller verifies every
answer by forward kinematics (:class:`~pendant.kinematics.ik.analytic.ClosedFormSolver`).
"""

from __future__ import annotations

import math
import string
import sys
from math import acos, atan2, cos, sin, sqrt

import numpy as np

from .base import POSITION_TOLERANCE

__all__ = [
    "ClosedFormIK",
    "is_revolute_chain",
    "joint_screws",
    "line_meet",
    "on_line",
    "recognise",
    "recognise_screws",
]

_PI = math.pi
_TAU = 2.0 * math.pi
_NAN = math.nan

_REVOLUTE = frozenset(
    {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
)
_TOL_GEOMETRY = 1e-8  # structural checks: parallel/perpendicular [-], intersections [m]
_TOL_VERIFY = 1e-9  # pose agreement with Pinocchio: rotation entries [-], position [m]
_TOL_Q_VERIFY = 1e-7  # round trip: one branch equals the sample q [rad]
_N_VERIFY = 50  # random configurations checked by recognise
_ACOS_SLACK = 1e-12  # |cos| up to 1 + this is clipped to 1 (a pose at the reach boundary)
_ONE_UP = 1.0 + _ACOS_SLACK
_ABOVE_MINUS_PI = math.nextafter(-_PI, 0.0)
_RHO_SINGULAR = 1e-12  # UR: |sin| of the angle between axes 4 and 6 treated as singular [-]


class _Reject(Exception):
    """Internal: the model is not of a recognised family."""


# ------------------------------------------------------------------------------------------
# The solver
# ------------------------------------------------------------------------------------------


class ClosedFormIK:
    """Closed-form IK of a recognised 6R arm; build it with :func:`recognise`.

    Attributes:
        family: ``"ur"`` or ``"spherical-wrist"``.
        frame_id: The TCP frame of the model that the poses refer to.
        q_home: The canonical home configuration (joint zero offsets) [rad], shape (6,).
        q_sign: +1 or -1 per joint: the direction of the joint relative to the canonical
            axis, shape (6,).  ``q = q_home + q_sign * canonical angle``.
        base_rotation: Rotation [-] (3, 3) from the canonical frame to the base frame.
        base_origin: Origin [m] (3,) of the canonical frame (on axis 1) in the base frame.
        reach: [m] The distance of the first joint origin from the base, of each joint
            origin from the next and of the last from the TCP, summed: the TCP is never
            farther from the base (each of these distances is fixed in one link).
    """

    family: str

    def __init__(self, family, frame_id, screw, q_home, q_sign, R_base, p_base, const):
        self.family = family
        self.frame_id = int(frame_id)
        self.q_home = np.array(q_home, dtype=float)
        self.q_sign = np.array(q_sign, dtype=float)
        self.base_rotation = np.array(R_base, dtype=float)
        self.base_origin = np.array(p_base, dtype=float)
        self._flip = bool((self.q_sign < 0).any())
        # q = q_home + sign * angle = pi - y with y = (pi - q_home + 6 pi) - sign * angle, and
        # y mod 2 pi by fmod (exact for y >= 0): y > 0 because |angle| <= 5 pi (see _finish)
        self._wrap_c = _PI - self.q_home + 3.0 * _TAU
        self._wrap48 = np.tile(self._wrap_c, 8)  # the same for a flat (8 * 6,) table
        self._sign48 = np.tile(self.q_sign, 8)
        # targets are first rotated into the canonical frame, unless it is the base frame
        if np.array_equal(self.base_rotation, np.eye(3)):
            self._rot = None
        else:
            self._rot = np.eye(4)
            self._rot[:3, :3] = self.base_rotation.T
        self._s = tuple(float(v) for v in const)
        dirs, pts, M0 = screw  # axes (6, 3), points on them (6, 3) [m], TCP (4, 4); q = 0
        links = np.diff(np.vstack([np.zeros(3), pts, M0[:3, 3]]), axis=0)
        self.reach = float(np.sum(np.linalg.norm(links, axis=1)))
        far = self.reach + POSITION_TOLERANCE
        self._far = far  # [m] a target farther from the base has no solution
        self._far2 = far * far
        # forward(): exp(S_i q_i) = [I + s K + (1 - c) K^2, -(s K + (1 - c) K^2) p] for the
        # unit axis k_i (K its cross-product matrix) through the point p_i
        K = np.zeros((6, 3, 3))
        K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -dirs[:, 2], dirs[:, 1], -dirs[:, 0]
        K -= K.transpose(0, 2, 1)
        K2 = K @ K
        self._fk_K, self._fk_K2 = K, K2  # (6, 3, 3)
        self._fk_Kp = np.einsum("kij,kj->ki", K, pts)  # (6, 3): K p [m]
        self._fk_K2p = np.einsum("kij,kj->ki", K2, pts)
        self._fk_tcp = np.array(M0[:3, :], dtype=float)  # (3, 4)
        self._fk_dirs = np.array(dirs, dtype=float)  # (6, 3) unit axes at q = 0
        self._fk_pts = np.array(pts, dtype=float)  # (6, 3) points on them [m]
        # _product's one (10, 3) left-hand side per joint: the transposes of [K p, K^2 p, K,
        # K^2, axis, point] (what R multiplies)
        self._fk_lhs = (
            np.concatenate(
                [self._fk_Kp[:, :, None], self._fk_K2p[:, :, None], K, K2]
                + [self._fk_dirs[:, :, None], self._fk_pts[:, :, None]],
                axis=2,
            )
            .transpose(0, 2, 1)
            .copy()
        )

    def __repr__(self) -> str:
        return f"ClosedFormIK(family={self.family!r}, frame_id={self.frame_id})"

    # --- public API -------------------------------------------------------------------------

    def solutions(self, T_base_tcp: np.ndarray) -> np.ndarray:
        """All IK branches of one TCP pose.

        Args:
            T_base_tcp: (4, 4) homogeneous pose of the TCP frame in the base (universe)
                frame, translation in [m].

        Returns:
            (8, 6) joint values [rad] in the model's q order, one row per branch (row
            ``4 * shoulder + 2 * elbow + wrist``), wrapped to (-pi, pi]; rows of NaN where that
            branch has no real solution.  No joint-limit filtering.

        Raises:
            ValueError: T_base_tcp is not (4, 4).  Values are not checked further (for speed):
                a non-finite pose gives NaN.
        """
        out = self._angles(T_base_tcp)
        if out is None:
            return np.full((8, 6), _NAN)
        a = np.array(out)
        if self._flip:
            a *= self._sign48
        return (_PI - np.fmod(self._wrap48 - a, _TAU)).reshape(8, 6)  # see _finish

    def limits(self, lower, upper, weights, *, slack: float = 1e-9) -> tuple:
        """The joint limits and distance weights as :meth:`nearest` takes them (made once
        by the caller: preparing them on every call cost 0.65 us).

        Args:
            lower, upper, weights: sequences of 6 floats [rad]; the distance to a seed is
                ``sum((w_i (q_i - seed_i))^2)``.
            slack: [rad] A joint value up to this beyond a limit counts as within it (and is
                returned clamped onto the limit).
        """
        home, sign = self.q_home.tolist(), self.q_sign.tolist()
        return tuple(
            (h, s, lo - slack, hi + slack, w, lo, hi)
            for h, s, lo, hi, w in zip(home, sign, lower, upper, weights, strict=True)
        )

    def nearest(self, T_base_tcp: np.ndarray, seed, limits: tuple) -> list[float] | None:
        """The solution nearest `seed` within the limits, each joint shifted by whole turns
        to be nearest its seed value; None when no branch fits the limits.

        The same answer as :meth:`nearest_enumerated`, bit for bit (ties go to the lower
        branch index), by a branch-and-bound search instead of all eight branches: the
        distance ``sum((w_i (q_i - seed_i))^2)`` is a sum of one term per joint, and each
        joint depends only on the first choices (spherical wrist: joint 1 on the shoulder,
        2 and 3 on the elbow, 4 to 6 on the wrist; UR: 1 on the shoulder, 5 and 6 on the
        wrist, 2 to 4 on the elbow), so the terms known after a choice bound every branch
        below it. The nearer option is tried first and a choice whose bound exceeds the
        best branch found is not computed: from a nearby seed, one branch and the cheap
        first joints of a few others (about a quarter of the arithmetic).

        Plain Python on floats (the fast path of single-pose IK: numpy's per-call cost on
        8 x 6 arrays is larger than the arithmetic).

        Args:
            T_base_tcp: (4, 4) pose [m], or its 16 entries row by row as floats.
            seed: 6 floats [rad].
            limits: From :meth:`limits`.
        """
        front = self._front(T_base_tcp)
        if front is None:
            return None
        return self._search(front, seed, limits)

    def nearest_enumerated(self, T_base_tcp: np.ndarray, seed, limits: tuple):
        """What :meth:`nearest` gives, from all eight branches of :meth:`solutions` (each
        computed, shifted and compared): the reference the search is tested against."""
        out = self._angles(T_base_tcp)
        if out is None:
            return None
        best, best_d = None, math.inf
        for b in range(0, 48, 6):
            row = out[b : b + 6]
            if row[0] != row[0]:  # NaN: no such branch
                continue
            d = 0.0
            q = []
            for angle, s0, (home, sign, lo, hi, w, _, _) in zip(row, seed, limits, strict=True):
                v = home + sign * angle
                v += _TAU * round((s0 - v) / _TAU)
                if v < lo:
                    v += _TAU
                    if v > hi:
                        break
                elif v > hi:
                    v -= _TAU
                    if v < lo:
                        break
                e = (v - s0) * w
                d += e * e
                if d >= best_d:
                    break
                q.append(v)
            else:
                best, best_d = q, d
        if best is None:
            return None
        return [min(max(v, lim[5]), lim[6]) for v, lim in zip(best, limits, strict=True)]

    def compile_nearest(self, limits: tuple):
        """:meth:`nearest` for these limits as a function generated for this arm:
        ``f(flat, seed) -> list[float] | None`` on the 16 entries of the pose row by row and
        6 seed floats [rad], the same floats as :meth:`nearest` gives, bit for bit.

        The search's text with every constant of the arm and of the limits a literal, the
        fits of the joints inline and the innermost choice unrolled (the way IKFast writes
        an arm's IK as code), compiled once (2 to 3 ms): 1.5 us less a call than
        :meth:`nearest`. See :meth:`nearest_source`.
        """
        body, namespace = self.nearest_source(limits)
        source = (
            "def nearest(flat, seed):\n"
            "    q1s, q2s, q3s, q4s, q5s, q6s = seed\n"
            "    r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz, _, _, _, _ = flat\n"
            f"{body}"
            "    return best\n"
        )
        exec(compile(source, f"<closed-form nearest: {self.family}>", "exec"), namespace)
        return namespace["nearest"]

    def nearest_source(self, limits: tuple) -> tuple[str, dict]:
        """The body of :meth:`compile_nearest`'s function, for a caller that generates a
        function around it, and the names it uses (``_``-prefixed, and the math functions).

        The body (indented by 4) starts from the local variables ``px, py, pz`` [m] and
        ``r00 ... r22`` (the pose's entries), ``flat`` (its 16 entries row by row) and
        ``q1s ... q6s`` (the seed [rad]); it returns None where no branch fits the limits
        (or the pose is beyond the reach) and otherwise leaves :meth:`nearest`'s answer in
        ``best`` (None too when nothing fits) and falls through. It assigns no other name
        than the search's own (lower case, no ``_`` prefix).
        """
        if len(limits) != 6:
            raise ValueError(f"expected the limits of 6 joints, got {len(limits)}")
        s = self._s
        names = "PB0 PB1 PB2 K00 K01 K02 K10 K11 K12 K20 K21 K22 T0 T1 T2 KK".split()
        names += "P2X P2Z V0X V0Z M1 M2 PHI0 CC INV".split()
        if self.family == "ur":
            names += ["DLX", "DLZ"]
        values = {n: _literal(v) for n, v in zip(names, s, strict=True)}
        values |= {
            "FAR": _literal(self._far),
            "FAR2": _literal(self._far2),
            "CR_ON_AXIS": "0.0" if s[15] == 0.0 else "2.0",
            "ONE_UP": _literal(_ONE_UP),
            "RHO_SINGULAR": _literal(_RHO_SINGULAR),
            "PI": _literal(_PI),
            "BOUND_SLACK": _literal(_BOUND_SLACK),
        }
        # a canonical frame other than the base frame: the pose rotated into it as _front
        # does (after the reach test on the pose as given, which the rotation could overflow)
        rotate = (
            ""
            if self._rot is None
            else (
                "    if hypot(px, py, pz) > $FAR:\n"
                "        return None\n"
                "    r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz, _, _, _, _ = (\n"
                "        _ROT @ _np_array(flat).reshape(4, 4)\n"
                "    ).ravel().tolist()\n"
            )
        )
        if self.family == "ur":
            rest = _UR_REST
            inner = {
                "a": _UR_ELBOW.format(X="", PM="+", MP="-", EL=0),
                "b": _UR_ELBOW.format(X="b", PM="-", MP="+", EL=2),
            }
        else:
            rest = _SPHERICAL_REST
            inner = {
                "a": _SPHERICAL_WRIST.format(X="", A4="a", A6="c", WR=0),
                "b": _SPHERICAL_WRIST.format(X="b", A4="a + $PI", A6="c + $PI", WR=1),
            }
        body = string.Template(_expand(rotate + _COMMON + rest, limits, inner)).substitute(values)
        namespace = {
            "sqrt": sqrt,
            "atan2": atan2,
            "cos": cos,
            "sin": sin,
            "hypot": math.hypot,
            "_INF": _INF,
            "_NAN": _NAN,
            "_BIG": _BIG,
            "_fit_outside": _fit_outside,
            "_ur_singular_wrists": _ur_singular_wrists,
            "_ROT": self._rot,
            "_np_array": np.array,
            "_FIRST_SECOND": (False, True),
        }
        for j, lim in enumerate(limits, start=1):
            namespace[f"_L{j}"] = tuple(float(x) for x in lim)
        return body, namespace

    def solutions_batch(self, T_base_tcp: np.ndarray) -> np.ndarray:
        """All IK branches of N TCP poses, vectorised (no Python loop over N).

        Args:
            T_base_tcp: (N, 4, 4) homogeneous poses of the TCP frame in the base frame [m].

        Returns:
            (N, 8, 6) joint values [rad], same row convention as :meth:`solutions` (row ``b``
            has the same sign choices for every sample), NaN rows where there is no solution.
        """
        out, _ = self._batch(T_base_tcp, _BOTH, _PM, _BOTH)
        return out.reshape(len(out), 8, 6)

    def branch_batch(self, T_base_tcp: np.ndarray, branch: int) -> tuple[np.ndarray, np.ndarray]:
        """One branch of N TCP poses (row `branch` of :meth:`solutions_batch`, the same
        numbers), and how far every other branch is from it.

        Args:
            T_base_tcp: (N, 4, 4) poses [m].
            branch: 0..7, ``4 * shoulder + 2 * elbow + wrist``.

        Returns:
            (q (N, 6) [rad], NaN where the branch has no solution; sep (N,) [rad]: a lower
            bound of the distance, sqrt of the sum of squared joint differences each modulo
            2 pi, from q to every other branch of the same pose). The bound is one joint's
            difference from the nearest sibling of each kind: joint 1 from the other shoulder
            (joint 1 depends only on that choice), joint 5 from the other UR wrist (its angle
            is +-b whatever the elbow), joint 3 from the other elbow on the same shoulder
            (+-ge on the same two-link arm), and pi sqrt(2) from a spherical wrist's flip
            (joints 4 and 6 half a turn away).
        """
        sh, el, wr = (branch >> 2) & 1, (branch >> 1) & 1, branch & 1
        out, sep = self._batch(T_base_tcp, (sh,), _PM[el : el + 1], (wr,), separation=True)
        return out.reshape(len(out), 6), sep

    def _batch(self, T_base_tcp, shoulders, elbow_signs, wrists, *, separation=False):
        """The branches of N poses with the given shoulder rows (indices into +-), elbow
        signs and wrist rows: (N, shoulder, elbow, wrist, 6) joint values and, with
        `separation`, the (N,) lower bound of :meth:`branch_batch` (one branch only)."""
        T = np.asarray(T_base_tcp, dtype=float)
        if T.ndim != 3 or T.shape[1:] != (4, 4):
            raise ValueError(f"T_base_tcp must have shape (N, 4, 4), got {T.shape}")
        s = self._s
        # targets beyond the reach (or NaN) are replaced by the base frame, and their rows
        # set to NaN at the end; clipping to twice the reach keeps the squares finite
        P = np.clip(T[:, :3, 3], -2.0 * self._far, 2.0 * self._far)
        within = np.einsum("ki,ki->k", P, P) <= self._far2
        if not within.all():
            T = np.where(within[:, None, None], T, np.eye(4))
        if self._rot is not None:
            T = self._rot @ T
        n = len(T)
        R = T[:, :3, :3].reshape(3 * n, 3)  # stacked rows: R @ M is one (3n, 3) product
        A = (R @ np.array(s[3:12]).reshape(3, 3)).reshape(n, 3, 3)  # rotation to decompose
        w = (R @ np.array(s[12:15])).reshape(n, 3) + T[:, :3, 3] - np.array(s[0:3])  # [m]
        wx, wy, wz = w[:, 0], w[:, 1], w[:, 2]
        # shoulder: rotate w back about z until its y coordinate is kk
        rw = np.hypot(wx, wy)
        pos = rw > 0.0
        rs = np.where(pos, rw, 1.0)
        cb = np.where(pos, wy / rs, 1.0)
        sb = np.where(pos, -wx / rs, 0.0)
        cr, sr = _cos_sin_batch(np.where(pos, s[15] / rs, 0.0 if s[15] == 0.0 else 2.0))
        sr = sr[:, None] * _PM
        c1 = (cb * cr)[:, None] - sb[:, None] * sr  # (N, shoulder)
        s1 = (sb * cr)[:, None] + cb[:, None] * sr
        phi1 = np.arctan2(s1, c1)
        sep = _wrapped_abs(phi1[:, 0] - phi1[:, 1]) if separation else None
        if shoulders is not _BOTH:
            pick = list(shoulders)
            c1, s1, phi1 = c1[:, pick], s1[:, pick], phi1[:, pick]
        c1, s1 = c1[..., None], s1[..., None]
        A0, A1, A2 = A[:, None, 0, :], A[:, None, 1, :], A[:, None, 2, :]
        X0 = c1 * A0 + s1 * A1  # rows of Rz(-phi1) A, (N, shoulder, 3)
        X1 = c1 * A1 - s1 * A0
        X2 = np.broadcast_to(A2, X0.shape)
        xw = c1[..., 0] * wx[:, None] + s1[..., 0] * wy[:, None]  # (N, shoulder)
        # (N, shoulder, elbow, wrist, 6)
        out, sep_rest = self._batch_rest(phi1, X0, X1, X2, xw, wz, elbow_signs, wrists)
        out = self._finish(out)
        out[~within] = _NAN
        if separation:
            sep = np.minimum(sep, sep_rest.reshape(n))
        return out, sep

    def forward(self, q: np.ndarray) -> np.ndarray:
        """Forward kinematics (product of exponentials, numpy), for checks and batches.

        Args:
            q: (..., 6) joint values [rad] in the model's q order.

        Returns:
            (..., 4, 4) homogeneous TCP poses in the base frame [m]; equal to Pinocchio's
            within 1e-9 (checked by :func:`recognise`).
        """
        q = np.asarray(q, dtype=float)
        lead = q.shape[:-1]
        T, _, _ = self._product(q.reshape(-1, 6), axes=False)
        return T.reshape(*lead, 4, 4)

    def _product(self, q: np.ndarray, *, axes: bool):
        """The product of exponentials of (n, 6) joint values: ``(T (n, 4, 4), Z, C)``, with
        `axes` every joint's axis in the base frame and a point on it, stacked per sample
        ((6, 3 n) each; else None)."""
        n = len(q)
        # the rotations as stacked rows, transposed: Rt (3, 3 n) with Rt[c, 3 k + r] the
        # element (r, c) of sample k's rotation, so that R exp(S q) = R + s (R K) +
        # (1 - c) (R K^2) and its shift R (-(s K + (1 - c) K^2) p), the axis R k and the
        # point R p are one (10, 3) x (3, 3 n) product per joint with contiguous rows
        # (about 0.3 us per pose for a path of 1000)
        s = np.repeat(np.sin(q.T), 3, axis=1)  # (6, 3 n): joint i's sine on every row
        v = np.repeat(1.0 - np.cos(q.T), 3, axis=1)
        Rt = np.tile(np.eye(3), (1, n))
        p = np.zeros(3 * n)
        Z = np.empty((6, 3 * n)) if axes else None  # joint axes in the base frame
        C = np.empty((6, 3 * n)) if axes else None  # a point on each [m]
        lhs = self._fk_lhs if axes else self._fk_lhs[:, :8]
        for i in range(6):
            X = lhs[i] @ Rt  # rows: R K p, R K^2 p, (R K)^T, (R K^2)^T, R k, R p
            if axes:
                Z[i] = X[8]
                np.add(X[9], p, out=C[i])
            si, vi = s[i], v[i]
            p -= si * X[0]
            p -= vi * X[1]
            X[2:5] *= si
            Rt += X[2:5]
            X[5:8] *= vi
            Rt += X[5:8]
        tcp = (self._fk_tcp.T @ Rt).T  # (3 n, 4): R M0 and the TCP's position R p_M0
        T = np.zeros((n, 4, 4))
        T[:, :3, :] = tcp.reshape(n, 3, 4)
        T[:, :3, 3] += p.reshape(n, 3)
        T[:, 3, 3] = 1.0
        return T, Z, C

    def forward_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forward kinematics and the geometric Jacobian together, vectorised over samples.

        The same product of exponentials as :meth:`forward`; on the way, joint i's axis in
        the base frame is the rotation of the joints before it applied to its axis at q = 0,
        and a point on it the transform before it applied to its point, so that column i is
        (z_i x (p - c_i), z_i) (a revolute joint; v of the TCP point p, the base frame's
        axes: Pinocchio's LOCAL_WORLD_ALIGNED).

        Args:
            q: (N, 6) joint values [rad] in the model's q order.

        Returns:
            (T (N, 4, 4) [m], J (N, 6, 6) rows vx vy vz [m/s] wx wy wz [rad/s] per unit rate).
        """
        q = np.asarray(q, dtype=float).reshape(-1, 6)
        n = len(q)
        T, Z, C = self._product(q, axes=True)
        z = Z.reshape(6, n, 3)
        r = T[None, :, :3, 3] - C.reshape(6, n, 3)  # (6, n, 3): joint point -> TCP
        J = np.empty((n, 6, 6))
        Jt = J.transpose(2, 0, 1)  # (joint, n, row) view
        Jt[..., 0] = z[..., 1] * r[..., 2] - z[..., 2] * r[..., 1]
        Jt[..., 1] = z[..., 2] * r[..., 0] - z[..., 0] * r[..., 2]
        Jt[..., 2] = z[..., 0] * r[..., 1] - z[..., 1] * r[..., 0]
        Jt[..., 3:] = z
        return T, J

    # --- shared internals ---------------------------------------------------------------------

    def _front(self, T_base_tcp) -> tuple | None:
        """What every branch of one pose shares (the start of :meth:`_angles`, the same
        arithmetic): (wx, wy, wz, cb, sb, cr, sr, a00, ..., a22), or None when the target is
        beyond the reach, not finite, or the shoulder equation has no solution. The pose is
        a (4, 4) array or its 16 entries row by row as floats."""
        (pb0, pb1, pb2, k00, k01, k02, k10, k11, k12, k20, k21, k22, t0, t1, t2, kk) = self._s[:16]
        if type(T_base_tcp) is list:
            flat = T_base_tcp
        else:
            T_base_tcp = np.asarray(T_base_tcp, dtype=float)
            flat = None
        if self._rot is not None:
            if flat is not None:
                T_base_tcp = np.array(flat).reshape(4, 4)
            if self._beyond_reach(T_base_tcp):  # before the rotation, which could overflow
                return None
            flat = (self._rot @ T_base_tcp).ravel().tolist()
        elif flat is None:
            flat = T_base_tcp.ravel().tolist()
        r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz = flat[:12]
        if px * px + py * py + pz * pz > self._far2:  # inf when it overflows: far too
            return None
        wx = r00 * t0 + r01 * t1 + r02 * t2 + px - pb0
        wy = r10 * t0 + r11 * t1 + r12 * t2 + py - pb1
        wz = r20 * t0 + r21 * t1 + r22 * t2 + pz - pb2
        rw = sqrt(wx * wx + wy * wy)
        if rw > 0.0:
            cb = wy / rw
            sb = -wx / rw
            cr = kk / rw
        elif rw == 0.0:
            cb, sb, cr = 1.0, 0.0, (0.0 if kk == 0.0 else 2.0)
        else:
            return None
        if cr > 1.0 or cr < -1.0:
            if not -_ONE_UP <= cr <= _ONE_UP:
                return None
            cr = 1.0 if cr > 0.0 else -1.0
        return (
            wx, wy, wz, cb, sb, cr, sqrt((1.0 - cr) * (1.0 + cr)),
            r00 * k00 + r01 * k10 + r02 * k20,
            r00 * k01 + r01 * k11 + r02 * k21,
            r00 * k02 + r01 * k12 + r02 * k22,
            r10 * k00 + r11 * k10 + r12 * k20,
            r10 * k01 + r11 * k11 + r12 * k21,
            r10 * k02 + r11 * k12 + r12 * k22,
            r20 * k00 + r21 * k10 + r22 * k20,
            r20 * k01 + r21 * k11 + r22 * k21,
            r20 * k02 + r21 * k12 + r22 * k22,
        )  # fmt: skip

    def _search(self, front: tuple, seed, limits: tuple) -> list[float] | None:  # pragma: no cover
        raise NotImplementedError  # overridden

    def _beyond_reach(self, T: np.ndarray) -> bool:
        x, y, z = T[:3, 3].tolist()
        return math.hypot(x, y, z) > self._far

    def _finish(self, a: np.ndarray) -> np.ndarray:
        """Canonical angles -> joint values: q_home + sign * angle, wrapped to (-pi, pi].

        The canonical angles are sums of at most three atan2 terms, |angle| <= 5 pi [rad],
        so ``y = wrap_c - sign * angle`` is positive and ``q = pi - (y mod 2 pi)``.  The
        scalar path takes ``fmod`` (exact, [0, 2 pi)); here, for large arrays, the much faster
        ``y - 2 pi floor(y / 2 pi)``, whose last-bit rounding is clipped into (-pi, pi].
        NaN stays NaN.
        """
        if self._flip:
            a *= self.q_sign
        y = self._wrap_c - a
        y -= _TAU * np.floor(y * (1.0 / _TAU))
        np.subtract(_PI, y, out=y)
        return np.clip(y, _ABOVE_MINUS_PI, _PI, out=y)

    def _planar_batch(self, xx, xz, elbow_signs):
        """Two-link arm (axes 2, 3) reaching (xx, xz) [m]: (phi2, phi3) [rad], elbow last
        (one per sign of `elbow_signs`), and ge [rad], the elbow's angle from its
        stretched value (phi3 = phi0 +- ge: the two elbows are 2 ge apart)."""
        p2x, p2z, v0x, v0z, m1, m2, phi0, cc, inv = self._s[16:25]
        dx = xx - p2x
        dz = xz - p2z
        r, se = _cos_sin_batch((dx * dx + dz * dz - cc) * inv)
        ge = np.arctan2(se, r)
        phi3 = phi0 + ge[..., None] * elbow_signs
        ex = (se * m2)[..., None] * elbow_signs
        ez = (se * m1)[..., None] * elbow_signs
        yx = (v0x + r * m1)[..., None] + ex
        yz = (v0z + r * m2)[..., None] - ez
        dx, dz = dx[..., None], dz[..., None]
        phi2 = np.arctan2(yz * dx - yx * dz, yx * dx + yz * dz)
        return phi2, phi3, ge

    def _batch_rest(self, phi1, X0, X1, X2, xw, wz, elbow_signs, wrists):  # pragma: no cover
        raise NotImplementedError  # overridden


_PM = np.array([1.0, -1.0])  # the two signs of a branch choice
_BOTH = (0, 1)  # both rows of a branch choice
_WRIST_TURN = np.array([0.0, _PI])  # UR: a of the two wrist rows, apart by half a turn
_SQRT2_PI = math.sqrt(2.0) * _PI * (1.0 - 1e-12)


def _wrapped_abs(x: np.ndarray) -> np.ndarray:
    """|x| modulo 2 pi, in [0, pi] [rad]."""
    return np.abs((x + _PI) % _TAU - _PI)


def _cos_sin_batch(x: np.ndarray):
    """(c, sqrt(1 - c^2)) for a cosine x [-]; |x| <= 1 + _ACOS_SLACK is clipped, else NaN."""
    c = np.clip(x, -1.0, 1.0)
    c[~(np.abs(x) <= _ONE_UP)] = np.nan
    return c, np.sqrt((1.0 - c) * (1.0 + c))


_INF = math.inf
_BIG = sys.float_info.max  # the bound before any branch is found: inf is above it
_BOUND_SLACK = 1.0 + 1e-12  # a partial sum in another order may round above the full sum


def _fit(angle: float, s0: float, lim: tuple) -> tuple[float, float]:
    """The joint value of a canonical `angle` [rad] shifted by whole turns to be nearest the
    seed value `s0` within the limits, clamped onto them, and its distance term
    ``(w (v - s0))^2`` before the clamp; (NaN, inf) when no turn is within them. The
    arithmetic of :meth:`ClosedFormIK.nearest_enumerated`, with its final clamp."""
    home, sign, lo, hi, w, lo_x, hi_x = lim
    v = home + sign * angle
    k = (s0 - v) / _TAU
    if not -0.5 < k < 0.5:  # round(k) is 0 otherwise
        v += _TAU * round(k)
    if lo_x <= v <= hi_x:  # within the limits: the common case
        e = (v - s0) * w
        return v, e * e
    if v < lo:
        v += _TAU
        if v > hi:
            return _NAN, _INF
    elif v > hi:
        v -= _TAU
        if v < lo:
            return _NAN, _INF
    e = (v - s0) * w
    return min(max(v, lo_x), hi_x), e * e


class _SphericalWristIK(ClosedFormIK):
    """OPW geometry.  Canonical axes z, y, +-y, x, y, x; w is the wrist centre."""

    def _angles(self, T_base_tcp: np.ndarray) -> list[float] | None:
        (pb0, pb1, pb2, k00, k01, k02, k10, k11, k12, k20, k21, k22, t0, t1, t2,
         kk, p2x, p2z, v0x, v0z, m1, m2, phi0, cc, inv) = self._s  # fmt: skip
        if type(T_base_tcp) is not np.ndarray:
            T_base_tcp = np.asarray(T_base_tcp, dtype=float)
        if self._rot is not None:
            if self._beyond_reach(T_base_tcp):  # before the rotation, which could overflow
                return None
            T_base_tcp = self._rot @ T_base_tcp
        (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), _ = T_base_tcp.tolist()
        if px * px + py * py + pz * pz > self._far2:  # inf when it overflows: far too
            return None
        out = [_NAN] * 48
        # wrist centre w [m] and A = R K, both in the canonical frame
        wx = r00 * t0 + r01 * t1 + r02 * t2 + px - pb0
        wy = r10 * t0 + r11 * t1 + r12 * t2 + py - pb1
        wz = r20 * t0 + r21 * t1 + r22 * t2 + pz - pb2
        # shoulder: -sin(phi1) wx + cos(phi1) wy = kk, phi1 = beta +- g
        rw = sqrt(wx * wx + wy * wy)
        if rw > 0.0:
            cb = wy / rw
            sb = -wx / rw
            cr = kk / rw
        elif rw == 0.0:  # on axis 1: any phi1 if kk == 0, none otherwise
            cb, sb, cr = 1.0, 0.0, (0.0 if kk == 0.0 else 2.0)
        else:  # NaN in the target
            return None
        if cr > 1.0 or cr < -1.0:
            if not -_ONE_UP <= cr <= _ONE_UP:
                return None
            cr = 1.0 if cr > 0.0 else -1.0
        sr = sqrt((1.0 - cr) * (1.0 + cr))
        a00 = r00 * k00 + r01 * k10 + r02 * k20
        a01 = r00 * k01 + r01 * k11 + r02 * k21
        a02 = r00 * k02 + r01 * k12 + r02 * k22
        a10 = r10 * k00 + r11 * k10 + r12 * k20
        a11 = r10 * k01 + r11 * k11 + r12 * k21
        a12 = r10 * k02 + r11 * k12 + r12 * k22
        a20 = r20 * k00 + r21 * k10 + r22 * k20
        a21 = r20 * k01 + r21 * k11 + r22 * k21
        a22 = r20 * k02 + r21 * k12 + r22 * k22
        k = 0
        for srs in (sr, -sr):
            c1 = cb * cr - sb * srs
            s1 = sb * cr + cb * srs
            phi1 = atan2(s1, c1)
            # two-link arm: axes 2, 3 bring the wrist centre to (xw, wz) in the xz plane
            dx = c1 * wx + s1 * wy - p2x
            dz = wz - p2z
            r = (dx * dx + dz * dz - cc) * inv
            if r > 1.0 or r < -1.0:
                if not -_ONE_UP <= r <= _ONE_UP:
                    k += 24
                    continue
                r = 1.0 if r > 0.0 else -1.0
            se = sqrt((1.0 - r) * (1.0 + r))
            ge = atan2(se, r)
            bx = v0x + r * m1
            bz = v0z + r * m2
            ex = se * m2
            ez = se * m1
            x00 = c1 * a00 + s1 * a10
            x01 = c1 * a01 + s1 * a11
            x02 = c1 * a02 + s1 * a12
            x10 = c1 * a10 - s1 * a00
            x11 = c1 * a11 - s1 * a01
            x12 = c1 * a12 - s1 * a02
            for yx, yz, phi3 in ((bx + ex, bz - ez, phi0 + ge), (bx - ex, bz + ez, phi0 - ge)):
                phi2 = atan2(yz * dx - yx * dz, yx * dx + yz * dz)
                phi23 = phi2 + phi3
                c23 = cos(phi23)
                s23 = sin(phi23)
                # N = Ry(-phi23) Rz(-phi1) A = Rx(a) Ry(b) Rx(c)
                n20 = s23 * x00 + c23 * a20
                a = atan2(x10, -n20)
                ca = cos(a)
                sa = sin(a)
                b = atan2(sqrt(x10 * x10 + n20 * n20), c23 * x00 - s23 * a20)
                c = atan2(
                    -(ca * x12 + sa * (s23 * x02 + c23 * a22)),
                    ca * x11 + sa * (s23 * x01 + c23 * a21),
                )
                out[k : k + 12] = (
                    phi1, phi2, phi3, a, b, c,
                    phi1, phi2, phi3, a + _PI, -b, c + _PI,
                )  # fmt: skip
                k += 12
        return out

    def _search(self, front, seed, limits):
        (wx, wy, wz, cb, sb, cr, sr, a00, a01, a02, a10, a11, a12, a20, a21, a22) = front
        p2x, p2z, v0x, v0z, m1, m2, phi0, cc, inv = self._s[16:25]
        q1s, q2s, q3s, q4s, q5s, q6s = seed
        L1, L2, L3, L4, L5, L6 = limits
        best, best_d, best_i, bound = None, _INF, 8, _BIG
        shoulders = []
        for sh, srs in ((0, sr), (1, -sr)):
            c1 = cb * cr - sb * srs
            s1 = sb * cr + cb * srs
            v1, t1 = _fit(atan2(s1, c1), q1s, L1)
            shoulders.append((t1, sh, c1, s1, v1))
        if shoulders[1][0] < shoulders[0][0]:
            shoulders.reverse()
        for t1, sh, c1, s1, v1 in shoulders:
            if t1 > bound:
                break
            # joints 2, 3: the two-link arm to the wrist centre (as in _angles)
            dx = c1 * wx + s1 * wy - p2x
            dz = wz - p2z
            r = (dx * dx + dz * dz - cc) * inv
            if r > 1.0 or r < -1.0:
                if not -_ONE_UP <= r <= _ONE_UP:
                    continue
                r = 1.0 if r > 0.0 else -1.0
            se = sqrt((1.0 - r) * (1.0 + r))
            ge = atan2(se, r)
            bx = v0x + r * m1
            bz = v0z + r * m2
            ex = se * m2
            ez = se * m1
            elbows = []
            for el, yx, yz, phi3 in (
                (0, bx + ex, bz - ez, phi0 + ge),
                (1, bx - ex, bz + ez, phi0 - ge),
            ):
                v3, t3 = _fit(phi3, q3s, L3)
                elbows.append((t1 + t3, el, yx, yz, phi3, v3, t3))
            if elbows[1][0] < elbows[0][0]:
                elbows.reverse()
            x00 = c1 * a00 + s1 * a10
            x01 = c1 * a01 + s1 * a11
            x02 = c1 * a02 + s1 * a12
            x10 = c1 * a10 - s1 * a00
            x11 = c1 * a11 - s1 * a01
            x12 = c1 * a12 - s1 * a02
            for p13, el, yx, yz, phi3, v3, t3 in elbows:
                if p13 > bound:
                    break
                phi2 = atan2(yz * dx - yx * dz, yx * dx + yz * dz)
                v2, t2 = _fit(phi2, q2s, L2)
                p = p13 + t2
                if p > bound:
                    continue
                # joints 4, 5, 6: the X-Y-X split (as in _angles), then the flipped wrist
                phi23 = phi2 + phi3
                c23 = cos(phi23)
                s23 = sin(phi23)
                n20 = s23 * x00 + c23 * a20
                a = atan2(x10, -n20)
                ca = cos(a)
                sa = sin(a)
                b = atan2(sqrt(x10 * x10 + n20 * n20), c23 * x00 - s23 * a20)
                c = atan2(
                    -(ca * x12 + sa * (s23 * x02 + c23 * a22)),
                    ca * x11 + sa * (s23 * x01 + c23 * a21),
                )
                v5, t5 = _fit(b, q5s, L5)
                v5f, t5f = _fit(-b, q5s, L5)
                wrists = ((t5, 0, a, v5, c), (t5f, 1, a + _PI, v5f, c + _PI))
                if t5f < t5:
                    wrists = wrists[::-1]
                for t5, wr, a4, v5, a6 in wrists:
                    if p + t5 > bound:
                        break
                    v4, t4 = _fit(a4, q4s, L4)
                    v6, t6 = _fit(a6, q6s, L6)
                    d = t1 + t2 + t3 + t4 + t5 + t6  # joint order, as nearest_enumerated
                    i = 4 * sh + 2 * el + wr
                    if d <= bound and (d < best_d or (d == best_d and i < best_i)):
                        best, best_d, best_i = [v1, v2, v3, v4, v5, v6], d, i
                        bound = d * _BOUND_SLACK
        return best

    def _batch_rest(self, phi1, X0, X1, X2, xw, wz, elbow_signs, wrists):
        # (N, shoulder, elbow)
        phi2, phi3, ge = self._planar_batch(xw, wz[:, None], elbow_signs)
        phi23 = phi2 + phi3
        c23, s23 = np.cos(phi23), np.sin(phi23)
        x00, x01, x02 = (X0[:, :, None, j] for j in range(3))
        x10, x11, x12 = (X1[:, :, None, j] for j in range(3))
        a20, a21, a22 = (X2[:, :, None, j] for j in range(3))
        n20 = s23 * x00 + c23 * a20
        a = np.arctan2(np.broadcast_to(x10, n20.shape), -n20)
        ca, sa = np.cos(a), np.sin(a)
        b = np.arctan2(np.hypot(x10, n20), c23 * x00 - s23 * a20)
        c = np.arctan2(
            -(ca * x12 + sa * (s23 * x02 + c23 * a22)), ca * x11 + sa * (s23 * x01 + c23 * a21)
        )
        out = np.empty(phi2.shape + (len(wrists), 6))  # (N, shoulder, elbow, wrist, joint)
        out[..., 0] = phi1[:, :, None, None]
        out[..., 1] = phi2[..., None]
        out[..., 2] = phi3[..., None]
        for j, wrist in enumerate(wrists):
            out[..., j, 3] = a + _PI if wrist else a
            out[..., j, 4] = -b if wrist else b
            out[..., j, 5] = c + _PI if wrist else c
        out += (phi2 * 0.0)[..., None, None]  # NaN rows where the arm does not reach
        # the other elbow: joint 3 2 ge away; the flipped wrist: joints 4 and 6 by pi each
        sep = np.minimum(_wrapped_abs(2.0 * ge), _SQRT2_PI) if len(wrists) == 1 else None
        return out, sep


class _URIK(ClosedFormIK):
    """UR geometry.  Canonical axes z, y, +-y, +-y, z, y; w is where axes 5 and 6 meet."""

    def _angles(self, T_base_tcp: np.ndarray) -> list[float] | None:
        (pb0, pb1, pb2, k00, k01, k02, k10, k11, k12, k20, k21, k22, t0, t1, t2,
         kk, p2x, p2z, v0x, v0z, m1, m2, phi0, cc, inv, dlx, dlz) = self._s  # fmt: skip
        if type(T_base_tcp) is not np.ndarray:
            T_base_tcp = np.asarray(T_base_tcp, dtype=float)
        if self._rot is not None:
            if self._beyond_reach(T_base_tcp):  # before the rotation, which could overflow
                return None
            T_base_tcp = self._rot @ T_base_tcp
        (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), _ = T_base_tcp.tolist()
        if px * px + py * py + pz * pz > self._far2:  # inf when it overflows: far too
            return None
        out = [_NAN] * 48
        # w [m]: where axes 5 and 6 meet; A = R K: the rotation to decompose
        wx = r00 * t0 + r01 * t1 + r02 * t2 + px - pb0
        wy = r10 * t0 + r11 * t1 + r12 * t2 + py - pb1
        wz = r20 * t0 + r21 * t1 + r22 * t2 + pz - pb2
        # shoulder: -sin(phi1) wx + cos(phi1) wy = kk, phi1 = beta +- g
        rw = sqrt(wx * wx + wy * wy)
        if rw > 0.0:
            cb = wy / rw
            sb = -wx / rw
            cr = kk / rw
        elif rw == 0.0:  # on axis 1: any phi1 if kk == 0, none otherwise
            cb, sb, cr = 1.0, 0.0, (0.0 if kk == 0.0 else 2.0)
        else:  # NaN in the target
            return None
        if cr > 1.0 or cr < -1.0:
            if not -_ONE_UP <= cr <= _ONE_UP:
                return None
            cr = 1.0 if cr > 0.0 else -1.0
        sr = sqrt((1.0 - cr) * (1.0 + cr))
        a00 = r00 * k00 + r01 * k10 + r02 * k20
        a01 = r00 * k01 + r01 * k11 + r02 * k21
        a02 = r00 * k02 + r01 * k12 + r02 * k22
        a10 = r10 * k00 + r11 * k10 + r12 * k20
        a11 = r10 * k01 + r11 * k11 + r12 * k21
        a12 = r10 * k02 + r11 * k12 + r12 * k22
        a20 = r20 * k00 + r21 * k10 + r22 * k20
        a21 = r20 * k01 + r21 * k11 + r22 * k21
        a22 = r20 * k02 + r21 * k12 + r22 * k22
        k = 0
        for srs in (sr, -sr):
            c1 = cb * cr - sb * srs
            s1 = sb * cr + cb * srs
            phi1 = atan2(s1, c1)
            x00 = c1 * a00 + s1 * a10
            x01 = c1 * a01 + s1 * a11
            x02 = c1 * a02 + s1 * a12
            # Rz(-phi1) A = Ry(a) Rz(b) Ry(c), a = angle 2 + angle 3 + angle 4
            rho = sqrt(x01 * x01 + a21 * a21)  # |sin(b)|, b: the angle of axis 6 to axis 4
            b = atan2(rho, c1 * a11 - s1 * a01)
            xw = c1 * wx + s1 * wy - p2x
            if rho > _RHO_SINGULAR:
                a = atan2(a21, -x01)
                ca = cos(a)
                sa = sin(a)
                c = atan2(-(sa * x00 + ca * a20), sa * x02 + ca * a22)
                wrists = ((a, b, c, ca, sa), (a + _PI, -b, c + _PI, -ca, -sa))
            else:
                wrists = _ur_singular_wrists(xw, wz - p2z, b, x00, x02, a20, a22, dlx, dlz, cc)
            for wrist, (a, b, c, ca, sa) in enumerate(wrists):
                # two-link arm: axes 2, 3 bring the axis-4 point w + Ry(a) (p4 - w) to (dx, dz)
                dx = xw + ca * dlx + sa * dlz
                dz = wz - p2z - sa * dlx + ca * dlz
                r = (dx * dx + dz * dz - cc) * inv
                if r > 1.0 or r < -1.0:
                    if not -_ONE_UP <= r <= _ONE_UP:
                        continue
                    r = 1.0 if r > 0.0 else -1.0
                se = sqrt((1.0 - r) * (1.0 + r))
                ge = atan2(se, r)
                bx = v0x + r * m1
                bz = v0z + r * m2
                ex = se * m2
                ez = se * m1
                yx = bx + ex
                yz = bz - ez
                phi2 = atan2(yz * dx - yx * dz, yx * dx + yz * dz)
                phi3 = phi0 + ge
                i = k + 6 * wrist
                out[i : i + 6] = (phi1, phi2, phi3, a - phi2 - phi3, b, c)
                yx = bx - ex
                yz = bz + ez
                phi2 = atan2(yz * dx - yx * dz, yx * dx + yz * dz)
                phi3 = phi0 - ge
                i += 12
                out[i : i + 6] = (phi1, phi2, phi3, a - phi2 - phi3, b, c)
            k += 24
        return out

    def _search(self, front, seed, limits):
        (wx, wy, wz, cb, sb, cr, sr, a00, a01, a02, a10, a11, a12, a20, a21, a22) = front
        p2x, p2z, v0x, v0z, m1, m2, phi0, cc, inv, dlx, dlz = self._s[16:27]
        q1s, q2s, q3s, q4s, q5s, q6s = seed
        L1, L2, L3, L4, L5, L6 = limits
        best, best_d, best_i, bound = None, _INF, 8, _BIG
        shoulders = []
        for sh, srs in ((0, sr), (1, -sr)):
            c1 = cb * cr - sb * srs
            s1 = sb * cr + cb * srs
            v1, t1 = _fit(atan2(s1, c1), q1s, L1)
            shoulders.append((t1, sh, c1, s1, v1))
        if shoulders[1][0] < shoulders[0][0]:
            shoulders.reverse()
        for t1, sh, c1, s1, v1 in shoulders:
            if t1 > bound:
                break
            # joints 5, 6 and a = angle 2 + 3 + 4: the Y-Z-Y split (as in _angles)
            x00 = c1 * a00 + s1 * a10
            x01 = c1 * a01 + s1 * a11
            x02 = c1 * a02 + s1 * a12
            rho = sqrt(x01 * x01 + a21 * a21)
            b = atan2(rho, c1 * a11 - s1 * a01)
            xw = c1 * wx + s1 * wy - p2x
            if rho > _RHO_SINGULAR:
                a = atan2(a21, -x01)
                ca = cos(a)
                sa = sin(a)
                c = atan2(-(sa * x00 + ca * a20), sa * x02 + ca * a22)
                wrists = ((a, b, c, ca, sa), (a + _PI, -b, c + _PI, -ca, -sa))
            else:
                wrists = _ur_singular_wrists(xw, wz - p2z, b, x00, x02, a20, a22, dlx, dlz, cc)
            options = []
            for wr, (a, b, c, ca, sa) in enumerate(wrists):
                v5, t5 = _fit(b, q5s, L5)
                options.append((t1 + t5, wr, a, c, ca, sa, v5, t5))
            if options[1][0] < options[0][0]:
                options.reverse()
            for p15, wr, a, c, ca, sa, v5, t5 in options:
                if p15 > bound:
                    break
                v6, t6 = _fit(c, q6s, L6)
                p = p15 + t6
                if p > bound:
                    continue
                # joints 2, 3, 4: the two-link arm to the axis-4 point (as in _angles)
                dx = xw + ca * dlx + sa * dlz
                dz = wz - p2z - sa * dlx + ca * dlz
                r = (dx * dx + dz * dz - cc) * inv
                if r > 1.0 or r < -1.0:
                    if not -_ONE_UP <= r <= _ONE_UP:
                        continue
                    r = 1.0 if r > 0.0 else -1.0
                se = sqrt((1.0 - r) * (1.0 + r))
                ge = atan2(se, r)
                bx = v0x + r * m1
                bz = v0z + r * m2
                ex = se * m2
                ez = se * m1
                elbows = []
                for el, yx, yz, phi3 in (
                    (0, bx + ex, bz - ez, phi0 + ge),
                    (1, bx - ex, bz + ez, phi0 - ge),
                ):
                    v3, t3 = _fit(phi3, q3s, L3)
                    elbows.append((t3, el, yx, yz, phi3, v3))
                if elbows[1][0] < elbows[0][0]:
                    elbows.reverse()
                for t3, el, yx, yz, phi3, v3 in elbows:
                    if p + t3 > bound:
                        break
                    phi2 = atan2(yz * dx - yx * dz, yx * dx + yz * dz)
                    v2, t2 = _fit(phi2, q2s, L2)
                    v4, t4 = _fit(a - phi2 - phi3, q4s, L4)
                    d = t1 + t2 + t3 + t4 + t5 + t6  # joint order, as nearest_enumerated
                    i = 4 * sh + 2 * el + wr
                    if d <= bound and (d < best_d or (d == best_d and i < best_i)):
                        best, best_d, best_i = [v1, v2, v3, v4, v5, v6], d, i
                        bound = d * _BOUND_SLACK
        return best

    def _batch_rest(self, phi1, X0, X1, X2, xw, wz, elbow_signs, wrists):
        dlx, dlz = self._s[25], self._s[26]
        pick = list(wrists)
        x00, x01, x02 = X0[..., 0], X0[..., 1], X0[..., 2]
        x11 = X1[..., 1]
        a20, a21, a22 = X2[..., 0], X2[..., 1], X2[..., 2]
        rho = np.hypot(x01, a21)
        b = np.arctan2(rho, x11)  # (N, shoulder)
        # (N, shoulder, wrist)
        a = np.arctan2(a21, -x01)[..., None] + (
            _WRIST_TURN if wrists is _BOTH else _WRIST_TURN[pick]
        )
        singular = rho <= _RHO_SINGULAR
        if singular.any():
            a_s = _ur_singular_a(xw - self._s[16], wz[:, None] - self._s[17], dlx, dlz, self._s[23])
            a = np.where(singular[..., None], a_s if wrists is _BOTH else a_s[..., pick], a)
        ca, sa = np.cos(a), np.sin(a)
        x00, x02, a20, a22 = (v[..., None] for v in (x00, x02, a20, a22))
        c = np.arctan2(-(sa * x00 + ca * a20), sa * x02 + ca * a22)
        # the other wrist: joint 5 2 b away, whatever the elbow
        sep_wrist = _wrapped_abs(2.0 * b) if len(wrists) == 1 else None
        b = b[..., None] * (_PM if wrists is _BOTH else _PM[pick])
        px = xw[..., None] + ca * dlx + sa * dlz
        pz = wz[:, None, None] - sa * dlx + ca * dlz
        phi2, phi3, ge = self._planar_batch(px, pz, elbow_signs)  # (N, shoulder, wrist, elbow)
        out = np.empty(phi2.shape + (6,))  # (N, shoulder, wrist, elbow, joint)
        out[..., 0] = phi1[:, :, None, None]
        out[..., 1] = phi2
        out[..., 2] = phi3
        out[..., 3] = a[..., None] - phi2 - phi3
        out[..., 4] = b[..., None]
        out[..., 5] = c[..., None]
        out += (phi2 * 0.0)[..., None]  # NaN rows where the arm does not reach
        sep = None
        if sep_wrist is not None:
            sep = np.minimum(sep_wrist.reshape(-1), _wrapped_abs(2.0 * ge).reshape(-1))
        return out.swapaxes(2, 3), sep  # (N, shoulder, elbow, wrist, joint)


def _ur_singular_a(dx0, dz0, dlx, dlz, cc):
    """UR wrist singularity (axes 4 and 6 aligned): choose a = angle 2 + 3 + 4 [rad].

    Only a +- c is fixed by the orientation there; a also moves the axis-4 point
    (dx0, dz0) + Ry(a) (dlx, dlz) [m] (relative to axis 2), so take the two a that put it at
    the distance sqrt(cc) from axis 2 (the elbow mid-range), or as close as possible.
    Arrays (...) -> (..., 2): one a per wrist branch.
    """
    A = dx0 * dlx + dz0 * dlz
    B = dx0 * dlz - dz0 * dlx
    C = 0.5 * (cc - dx0 * dx0 - dz0 * dz0 - dlx * dlx - dlz * dlz)
    h = np.hypot(A, B)
    g = np.arccos(np.clip(C / np.where(h > 0.0, h, np.inf), -1.0, 1.0))
    base = np.arctan2(B, A)
    return np.stack([base + g, base - g], axis=-1)


def _ur_singular_wrists(dx0, dz0, b, x00, x02, a20, a22, dlx, dlz, cc):
    """Scalar twin of _ur_singular_a: the two wrist branches (a, b, c, cos a, sin a)."""
    A = dx0 * dlx + dz0 * dlz
    B = dx0 * dlz - dz0 * dlx
    C = 0.5 * (cc - dx0 * dx0 - dz0 * dz0 - dlx * dlx - dlz * dlz)
    h = sqrt(A * A + B * B)
    g = acos(max(-1.0, min(1.0, C / h))) if h > 0.0 else _PI / 2
    base = atan2(B, A)
    out = []
    for a, bb in ((base + g, b), (base - g, -b)):
        ca = cos(a)
        sa = sin(a)
        out.append((a, bb, atan2(-(sa * x00 + ca * a20), sa * x02 + ca * a22), ca, sa))
    return out


# ------------------------------------------------------------------------------------------
# The search as generated straight-line code
# ------------------------------------------------------------------------------------------
#
# ClosedFormIK.compile_nearest writes the search of one arm with given limits as Python source,
# the way IKFast writes C++: every constant of the arm and of the limits a literal, every fit
# of a joint inline (no calls, no tuples), the innermost branch choice unrolled. The source is
# the search's own text with the constants substituted (the same operations in the same order
# on the same values): the answers are the same floats as nearest's, bit for bit.

_COMMON = """\
    if px * px + py * py + pz * pz > $FAR2:
        return None
    wx = r00 * $T0 + r01 * $T1 + r02 * $T2 + px - $PB0
    wy = r10 * $T0 + r11 * $T1 + r12 * $T2 + py - $PB1
    wz = r20 * $T0 + r21 * $T1 + r22 * $T2 + pz - $PB2
    rw = sqrt(wx * wx + wy * wy)
    if rw > 0.0:
        cb = wy / rw
        sb = -wx / rw
        cr = $KK / rw
    elif rw == 0.0:
        cb = 1.0
        sb = 0.0
        cr = $CR_ON_AXIS
    else:
        return None
    if cr > 1.0 or cr < -1.0:
        if not -$ONE_UP <= cr <= $ONE_UP:
            return None
        cr = 1.0 if cr > 0.0 else -1.0
    sr = sqrt((1.0 - cr) * (1.0 + cr))
    a00 = r00 * $K00 + r01 * $K10 + r02 * $K20
    a01 = r00 * $K01 + r01 * $K11 + r02 * $K21
    a02 = r00 * $K02 + r01 * $K12 + r02 * $K22
    a10 = r10 * $K00 + r11 * $K10 + r12 * $K20
    a11 = r10 * $K01 + r11 * $K11 + r12 * $K21
    a12 = r10 * $K02 + r11 * $K12 + r12 * $K22
    a20 = r20 * $K00 + r21 * $K10 + r22 * $K20
    a21 = r20 * $K01 + r21 * $K11 + r22 * $K21
    a22 = r20 * $K02 + r21 * $K12 + r22 * $K22
    c1 = cb * cr - sb * sr
    s1 = sb * cr + cb * sr
    @FIT 1; atan2(s1, c1); v1; t1
    c1b = cb * cr - sb * -sr
    s1b = sb * cr + cb * -sr
    @FIT 1; atan2(s1b, c1b); v1b; t1b
    best = None
    best_d = _INF
    best_i = 8
    bound = _BIG
    if t1b < t1:
        t1, t1b = t1b, t1
        c1, c1b = c1b, c1
        s1, s1b = s1b, s1
        v1, v1b = v1b, v1
        i1 = 4
        i1b = 0
    else:
        i1 = 0
        i1b = 4
    for second in _FIRST_SECOND:
        if second:
            t1 = t1b
            c1 = c1b
            s1 = s1b
            v1 = v1b
            i1 = i1b
        if t1 > bound:
            break
"""

_UR_REST = """\
        x00 = c1 * a00 + s1 * a10
        x01 = c1 * a01 + s1 * a11
        x02 = c1 * a02 + s1 * a12
        rho = sqrt(x01 * x01 + a21 * a21)
        b = atan2(rho, c1 * a11 - s1 * a01)
        xw = c1 * wx + s1 * wy - $P2X
        if rho > $RHO_SINGULAR:
            a = atan2(a21, -x01)
            ca = cos(a)
            sa = sin(a)
            c = atan2(-(sa * x00 + ca * a20), sa * x02 + ca * a22)
            ab = a + $PI
            bb = -b
            cbb = c + $PI
            cab = -ca
            sab = -sa
        else:
            (a, b, c, ca, sa), (ab, bb, cbb, cab, sab) = _ur_singular_wrists(
                xw, wz - $P2Z, b, x00, x02, a20, a22, $DLX, $DLZ, $CC
            )
        @FIT 5; b; v5; t5
        @FIT 5; bb; v5b; t5b
        p15 = t1 + t5
        p15b = t1 + t5b
        if p15b < p15:
            p15, p15b = p15b, p15
            a, ab = ab, a
            c, cbb = cbb, c
            ca, cab = cab, ca
            sa, sab = sab, sa
            v5, v5b = v5b, v5
            t5, t5b = t5b, t5
            wr = 1
            wrb = 0
        else:
            wr = 0
            wrb = 1
        for second_wrist in _FIRST_SECOND:
            if second_wrist:
                p15 = p15b
                a = ab
                c = cbb
                ca = cab
                sa = sab
                v5 = v5b
                t5 = t5b
                wr = wrb
            if p15 > bound:
                break
            @FIT 6; c; v6; t6
            p = p15 + t6
            if p > bound:
                continue
            dx = xw + ca * $DLX + sa * $DLZ
            dz = wz - $P2Z - sa * $DLX + ca * $DLZ
            r = (dx * dx + dz * dz - $CC) * $INV
            if r > 1.0 or r < -1.0:
                if not -$ONE_UP <= r <= $ONE_UP:
                    continue
                r = 1.0 if r > 0.0 else -1.0
            se = sqrt((1.0 - r) * (1.0 + r))
            ge = atan2(se, r)
            bx = $V0X + r * $M1
            bz = $V0Z + r * $M2
            ex = se * $M2
            ez = se * $M1
            phi3 = $PHI0 + ge
            phi3b = $PHI0 - ge
            @FIT 3; phi3; v3; t3
            @FIT 3; phi3b; v3b; t3b
            i = i1 + wr
            if t3b < t3:
                @ELBOWS b a
            else:
                @ELBOWS a b
"""

# one elbow of a UR (innermost): {X} "" or "b" (elbow 0 or 1), {PM}/{MP} its signs, {EL} 2 el
_UR_ELBOW = """\
if not p + t3{X} > bound:
    yx = bx {PM} ex
    yz = bz {MP} ez
    phi2 = atan2(yz * dx - yx * dz, yx * dx + yz * dz)
    @FIT 2; phi2; v2; t2
    @FIT 4; a - phi2 - phi3{X}; v4; t4
    d = t1 + t2 + t3{X} + t4 + t5 + t6
    if d <= bound and (d < best_d or (d == best_d and i + {EL} < best_i)):
        best = [v1, v2, v3{X}, v4, v5, v6]
        best_d = d
        best_i = i + {EL}
        bound = d * $BOUND_SLACK
"""

_SPHERICAL_REST = """\
        dx = c1 * wx + s1 * wy - $P2X
        dz = wz - $P2Z
        r = (dx * dx + dz * dz - $CC) * $INV
        if r > 1.0 or r < -1.0:
            if not -$ONE_UP <= r <= $ONE_UP:
                continue
            r = 1.0 if r > 0.0 else -1.0
        se = sqrt((1.0 - r) * (1.0 + r))
        ge = atan2(se, r)
        bx = $V0X + r * $M1
        bz = $V0Z + r * $M2
        ex = se * $M2
        ez = se * $M1
        phi3 = $PHI0 + ge
        @FIT 3; phi3; v3; t3
        phi3b = $PHI0 - ge
        @FIT 3; phi3b; v3b; t3b
        p13 = t1 + t3
        p13b = t1 + t3b
        yx = bx + ex
        yz = bz - ez
        yxb = bx - ex
        yzb = bz + ez
        if p13b < p13:
            p13, p13b = p13b, p13
            yx, yxb = yxb, yx
            yz, yzb = yzb, yz
            phi3, phi3b = phi3b, phi3
            v3, v3b = v3b, v3
            t3, t3b = t3b, t3
            i = i1 + 2
            ib = i1
        else:
            i = i1
            ib = i1 + 2
        x00 = c1 * a00 + s1 * a10
        x01 = c1 * a01 + s1 * a11
        x02 = c1 * a02 + s1 * a12
        x10 = c1 * a10 - s1 * a00
        x11 = c1 * a11 - s1 * a01
        x12 = c1 * a12 - s1 * a02
        for second_elbow in _FIRST_SECOND:
            if second_elbow:
                p13 = p13b
                yx = yxb
                yz = yzb
                phi3 = phi3b
                v3 = v3b
                t3 = t3b
                i = ib
            if p13 > bound:
                break
            phi2 = atan2(yz * dx - yx * dz, yx * dx + yz * dz)
            @FIT 2; phi2; v2; t2
            p = p13 + t2
            if p > bound:
                continue
            phi23 = phi2 + phi3
            c23 = cos(phi23)
            s23 = sin(phi23)
            n20 = s23 * x00 + c23 * a20
            a = atan2(x10, -n20)
            ca = cos(a)
            sa = sin(a)
            b = atan2(sqrt(x10 * x10 + n20 * n20), c23 * x00 - s23 * a20)
            c = atan2(
                -(ca * x12 + sa * (s23 * x02 + c23 * a22)),
                ca * x11 + sa * (s23 * x01 + c23 * a21),
            )
            @FIT 5; b; v5; t5
            @FIT 5; -b; v5b; t5b
            if t5b < t5:
                @WRISTS b a
            else:
                @WRISTS a b
"""

# one wrist of a spherical wrist (innermost): {X} "" or "b" (wrist 0 or 1), {A4}/{A6} the
# canonical angles of joints 4 and 6 there, {WR} the wrist index
_SPHERICAL_WRIST = """\
if not p + t5{X} > bound:
    @FIT 4; {A4}; v4; t4
    @FIT 6; {A6}; v6; t6
    d = t1 + t2 + t3 + t4 + t5{X} + t6
    if d <= bound and (d < best_d or (d == best_d and i + {WR} < best_i)):
        best = [v1, v2, v3, v4, v5{X}, v6]
        best_d = d
        best_i = i + {WR}
        bound = d * $BOUND_SLACK
"""

_TAU_LITERAL = repr(_TAU)


def _literal(x: float) -> str:
    """Python source of the float `x`: repr (which reads back as the same float), in
    parentheses when negative; inf and NaN by name."""
    x = float(x)
    if x != x:
        return "_NAN"
    if x in (_INF, -_INF):
        return "_INF" if x > 0 else "(-_INF)"
    return f"({x!r})" if math.copysign(1.0, x) < 0 else repr(x)


def _fit_source(j: int, angle: str, v: str, t: str, lim: tuple) -> list[str]:
    """_fit of joint `j` (1..6) inline: the value `v` and the distance term `t`."""
    home, sign, _, _, w, lo_x, hi_x = lim
    if sign == 1.0:
        first = f"{v} = {_literal(home)} + ({angle})"
    elif sign == -1.0:
        first = f"{v} = {_literal(home)} - ({angle})"  # h + (-1.0 * x) is h - x exactly
    else:
        first = f"{v} = {_literal(home)} + {_literal(sign)} * ({angle})"
    s = f"q{j}s"
    # _fit's k = (s0 - v) / 2 pi only where |s0 - v| >= 3.14159 (below that |k| < 0.49999:
    # round(k) is 0 and _fit adds nothing); e = (v - s0) w as (s0 - v) w, the same square
    return [
        first,
        f"dv = {s} - {v}",
        "if not -3.14159 < dv < 3.14159:",
        f"    k = dv / {_TAU_LITERAL}",
        "    if not -0.5 < k < 0.5:",
        f"        {v} += {_TAU_LITERAL} * round(k)",
        f"        dv = {s} - {v}",
        f"if {_literal(lo_x)} <= {v} <= {_literal(hi_x)}:",
        f"    e = dv * {_literal(w)}",
        f"    {t} = e * e",
        "else:",
        f"    {v}, {t} = _fit_outside({v}, {s}, _L{j})",
    ]


def _unrolled(first: str, second: str) -> list[str]:
    """Two innermost choices in order, the second only if the first was not pruned (the
    loop's break), as source lines."""
    inner = first.splitlines()
    head = inner[0]
    body = inner[1:] + ["    " + line for line in second.splitlines()]
    return [head, *body]


def _expand(template: str, limits: tuple, inner: dict[str, str]) -> str:
    """Expand the @FIT and @ELBOWS / @WRISTS lines of `template` (indentation kept)."""
    out = []
    for line in template.splitlines():
        stripped = line.lstrip()
        pad = line[: len(line) - len(stripped)]
        if stripped.startswith("@FIT "):
            j, angle, v, t = (x.strip() for x in stripped[5:].split(";"))
            out += [pad + x for x in _fit_source(int(j), angle, v, t, limits[int(j) - 1])]
        elif stripped.startswith(("@ELBOWS ", "@WRISTS ")):
            first, second = stripped.split()[1:]
            block = _expand("\n".join(_unrolled(inner[first], inner[second])), limits, inner)
            out += [pad + x for x in block.splitlines()]
        else:
            out.append(line)
    return "\n".join(out) + "\n"


def _fit_outside(v: float, s0: float, lim: tuple) -> tuple[float, float]:
    """The end of _fit for a value outside [lo_x, hi_x] (or NaN): the generated code's."""
    _, _, lo, hi, w, lo_x, hi_x = lim
    if v < lo:
        v += _TAU
        if v > hi:
            return _NAN, _INF
    elif v > hi:
        v -= _TAU
        if v < lo:
            return _NAN, _INF
    e = (v - s0) * w
    return min(max(v, lo_x), hi_x), e * e


# ------------------------------------------------------------------------------------------
# Recognition
# ------------------------------------------------------------------------------------------


def recognise(model, frame_id: int) -> ClosedFormIK | None:
    """Return a closed-form solver for the TCP frame ``frame_id`` of ``model``, or None.

    The model must be a serial chain of exactly 6 revolute joints (nq == nv == 1 each) and
    the frame must be attached to the last one (any fixed placement: a tool offset is fine).
    The geometry is read from the model at q = 0, classified (``"spherical-wrist"`` first,
    then ``"ur"``), canonicalised, and the solver is then verified at random configurations
    against Pinocchio (forward kinematics and IK round trip within 1e-9); any failure gives
    None.  Never raises for an unknown geometry.

    Args:
        model: A Pinocchio model (not modified; a private Data is used).
        frame_id: Index of the TCP frame in ``model.frames``.

    Returns:
        A :class:`ClosedFormIK`, or None when the arm is not of a recognised family.
    """
    try:
        if not is_revolute_chain(model, frame_id, 6):
            return None
        data = model.createData()
        return _recognised(
            lambda q: _axes(model, data, frame_id, q),
            frame_id,
            lambda ik: _verify(model, data, frame_id, ik),
        )
    except (ArithmeticError, ValueError, IndexError, RuntimeError, np.linalg.LinAlgError):
        return None


def recognise_screws(dirs, points, M0, reference, frame_id: int) -> ClosedFormIK | None:
    """:func:`recognise` without Pinocchio: from the screws of six revolute joints at q = 0
    (`dirs` (6, 3) unit axes, `points` (6, 3) a point on each [m], in the base frame, joint 1
    first) and the TCP pose `M0` (4, 4) there, verified against `reference`, an independent
    forward kinematics: (N, 6) joint values -> ((N, 4, 4) T_base_tcp, (N, 6, 6) Jacobians,
    the base frame at the TCP point), as :func:`recognise` verifies against Pinocchio.

    Args:
        frame_id: What :attr:`ClosedFormIK.frame_id` says (the TCP frame's index in the
            Pinocchio model of the same TCP).

    Returns:
        A :class:`ClosedFormIK`, or None when the arm is not of a recognised family.
    """
    try:
        axes = _screw_axes(np.asarray(dirs, float), np.asarray(points, float), np.asarray(M0))
        return _recognised(
            axes, frame_id, lambda ik: _verify_against(ik, reference, _sample_configurations())
        )
    except (ArithmeticError, ValueError, IndexError, RuntimeError, np.linalg.LinAlgError):
        return None


def _recognised(axes, frame_id: int, verify) -> ClosedFormIK | None:
    """The solver of the first family whose geometry `axes` (q -> directions, points, TCP
    pose) has (``"spherical-wrist"``, then ``"ur"``) if `verify` accepts it, else None."""
    for build in (_build_spherical, _build_ur):
        try:
            ik = build(axes, frame_id)
        except _Reject:
            continue
        return ik if verify(ik) else None
    return None


def _screw_axes(dirs0, pts0, M0):
    """The joint axes at q from the screws at q = 0, as :func:`_axes` reads them from
    Pinocchio: q -> (unit directions (6, 3), points (6, 3) [m], T_base_tcp (4, 4))."""
    if dirs0.shape != (6, 3) or pts0.shape != (6, 3) or M0.shape != (4, 4):
        raise _Reject
    if np.abs(np.linalg.norm(dirs0, axis=1) - 1.0).max() > 1e-12:
        raise _Reject

    def axes(q):
        R, p = np.eye(3), np.zeros(3)
        dirs, pts = np.empty((6, 3)), np.empty((6, 3))
        for i in range(6):
            d, c = dirs0[i], pts0[i]
            dirs[i] = R @ d
            pts[i] = R @ c + p
            K = np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
            E = np.eye(3) + math.sin(q[i]) * K + (1.0 - math.cos(q[i])) * (K @ K)
            p = R @ (c - E @ c) + p  # about the axis through c: x -> E (x - c) + c
            R = R @ E
        M = np.eye(4)
        M[:3, :3], M[:3, 3] = R, p
        return dirs, pts, M @ M0

    return axes


def _sample_configurations() -> np.ndarray:
    """(_N_VERIFY, 6) joint values spread over (-pi, pi) [rad], the same every time (a
    Kronecker sequence: numpy.random costs 10 ms of import at start-up)."""
    alpha = np.sqrt([2.0, 3.0, 5.0, 7.0, 11.0, 13.0]) % 1.0
    k = np.arange(1, _N_VERIFY + 1)[:, None]
    return (0.5 + k * alpha) % 1.0 * _TAU - _PI


def is_revolute_chain(model, frame_id, n: int) -> bool:
    """The Pinocchio `model` is a serial chain of `n` revolute joints, one coordinate each in
    order, and frame `frame_id` is on its last joint (what the closed forms are made for)."""
    if model.njoints != n + 1 or model.nq != n or model.nv != n:
        return False
    for j in range(1, n + 1):
        joint = model.joints[j]
        if joint.nq != 1 or joint.nv != 1 or joint.shortname() not in _REVOLUTE:
            return False
        if model.parents[j] != j - 1 or joint.idx_q != j - 1 or joint.idx_v != j - 1:
            return False
    if not 0 <= int(frame_id) < model.nframes:
        return False
    return model.frames[int(frame_id)].parentJoint == n


def joint_screws(model, data, frame_id, q):
    """The joint axes of the revolute chain `model` at `q` (n,) in the base frame, as
    Pinocchio has them: unit directions (n, 3), their joint origins (n, 3) [m] and the TCP
    frame `frame_id` (4, 4); None when a joint is not a pure rotation about an axis through
    its origin (the recognisers of the 6R and the 7R closed forms read their geometry here)."""
    import pinocchio as pin

    q = np.asarray(q, dtype=float)
    n = len(q)
    pin.computeJointJacobians(model, data, q)
    M = pin.updateFramePlacement(model, data, frame_id).homogeneous.copy()
    dirs = np.empty((n, 3))
    pts = np.empty((n, 3))
    for j in range(1, n + 1):
        col = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)[:, j - 1]
        lin, ang = col[:3], col[3:]
        p = data.oMi[j].translation.copy()
        if abs(np.linalg.norm(ang) - 1.0) > 1e-12:
            return None
        if np.linalg.norm(lin - np.cross(p, ang)) > _TOL_GEOMETRY:
            return None
        dirs[j - 1] = ang / np.linalg.norm(ang)
        pts[j - 1] = p
    return dirs, pts, M


def _axes(model, data, frame_id, q):
    """:func:`joint_screws` of the six joints, raising _Reject for a joint that is not a
    pure rotation."""
    axes = joint_screws(model, data, frame_id, q)
    if axes is None:
        raise _Reject
    return axes


def _parallel(a, b) -> bool:
    return np.linalg.norm(np.cross(a, b)) < _TOL_GEOMETRY


def _perpendicular(a, b) -> bool:
    return abs(float(np.dot(a, b))) < _TOL_GEOMETRY


def _line_distance_parallel(p1, d, p2) -> float:
    """Distance [m] between the parallel lines (p1, d) and (p2, d)."""
    v = p2 - p1
    return float(np.linalg.norm(v - np.dot(v, d) * d))


def line_meet(p1, d1, p2, d2) -> np.ndarray | None:
    """The point [m] where the lines (p1, d1) and (p2, d2) meet (unit directions), or None
    when they are parallel or miss each other by more than the geometry tolerance."""
    n = np.cross(d1, d2)
    nn = float(np.dot(n, n))
    if nn < _TOL_GEOMETRY**2:
        return None
    v = p2 - p1
    t1 = np.dot(np.cross(v, d2), n) / nn
    t2 = np.dot(np.cross(v, d1), n) / nn
    x1 = p1 + t1 * d1
    x2 = p2 + t2 * d2
    if np.linalg.norm(x1 - x2) > _TOL_GEOMETRY:
        return None
    return 0.5 * (x1 + x2)


def _intersection(p1, d1, p2, d2):
    """Common point [m] of two non-parallel lines; raises _Reject if they do not meet."""
    x = line_meet(p1, d1, p2, d2)
    if x is None:
        raise _Reject
    return x


def on_line(x, p, d) -> bool:
    """The point `x` is on the line (p, d) (unit `d`) within the geometry tolerance [m]."""
    v = x - p
    return bool(np.linalg.norm(v - np.dot(v, d) * d) < _TOL_GEOMETRY)


def _base_frame(dirs, pts):
    """Canonical frame B: origin on axis 1, z along axis 1, y along axis 2 (q = 0)."""
    if not _perpendicular(dirs[0], dirs[1]):
        raise _Reject
    z = dirs[0]
    y = dirs[1] - np.dot(dirs[1], z) * z
    y /= np.linalg.norm(y)
    R = np.column_stack([np.cross(y, z), y, z])
    return R, pts[0].copy()


def _planar_constants(P2, P3, C):
    """Two-link arm constants from the (x, z) points of axis 2, axis 3 and the reached point."""
    ux, uz = C[0] - P3[0], C[1] - P3[1]
    v0x, v0z = P3[0] - P2[0], P3[1] - P2[1]
    lu = math.hypot(ux, uz)
    lv = math.hypot(v0x, v0z)
    if lu < _TOL_GEOMETRY or lv < _TOL_GEOMETRY:
        raise _Reject  # a degenerate link: the arm has fewer than 2 planar links
    phi0 = math.atan2(v0x * uz - v0z * ux, v0x * ux + v0z * uz)
    c0, s0 = math.cos(phi0), math.sin(phi0)
    m1, m2 = c0 * ux + s0 * uz, c0 * uz - s0 * ux
    return [P2[0], P2[1], v0x, v0z, m1, m2, phi0, lu * lu + lv * lv, 1.0 / (2.0 * lu * lv)]


def _front_constants(RB, pB, M_home, point):
    """Target constants: R_B^T p_B [m], K = R_M^T R_B [-], the point in the TCP frame [m]."""
    K = M_home[:3, :3].T @ RB
    t = M_home[:3, :3].T @ (point - M_home[:3, 3])
    return [*(RB.T @ pB), *K.ravel(), *t]


def _build_spherical(axes, frame_id) -> ClosedFormIK:
    dirs, pts, M0 = axes(np.zeros(6))
    RB, pB = _base_frame(dirs, pts)
    d = dirs
    if not (_parallel(d[1], d[2]) and _perpendicular(d[2], d[3])):
        raise _Reject
    if not (_perpendicular(d[3], d[4]) and _perpendicular(d[4], d[5])):
        raise _Reject
    if _line_distance_parallel(pts[1], d[1], pts[2]) < _TOL_GEOMETRY:
        raise _Reject
    c = _intersection(pts[3], d[3], pts[4], d[4])
    if not on_line(c, pts[5], d[5]):
        raise _Reject
    sign3 = 1.0 if np.dot(d[2], RB[:, 1]) > 0 else -1.0
    # home: axis 4 along +x (joint 3), axis 5 along +y (joint 4), axis 6 along +x (joint 5)
    d4 = RB.T @ d[3]
    o3 = sign3 * math.atan2(d4[2], d4[0])
    q = np.zeros(6)
    q[2] = o3
    d5 = RB.T @ axes(q)[0][4]
    q[3] = math.atan2(-d5[2], d5[1])
    d6 = RB.T @ axes(q)[0][5]
    q[4] = math.atan2(d6[2], d6[0])
    dirs_h, pts_h, M_h = axes(q)
    expect = np.array([[0, 0, 1], [0, 1, 0], [0, sign3, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0]])
    if np.abs(dirs_h @ RB - expect).max() > 1e-7:
        raise _Reject
    c = _intersection(pts_h[3], dirs_h[3], pts_h[4], dirs_h[4])
    cB = RB.T @ (c - pB)
    p2 = RB.T @ (pts_h[1] - pB)
    p3 = RB.T @ (pts_h[2] - pB)
    planar = _planar_constants(p2[[0, 2]], p3[[0, 2]], cB[[0, 2]])
    const = [*_front_constants(RB, pB, M_h, c), cB[1], *planar]
    sign = [1.0, 1.0, sign3, 1.0, 1.0, 1.0]
    screw = (dirs, pts, M0)
    return _SphericalWristIK("spherical-wrist", frame_id, screw, q, sign, RB, pB, const)


def _build_ur(axes, frame_id) -> ClosedFormIK:
    dirs, pts, M0 = axes(np.zeros(6))
    RB, pB = _base_frame(dirs, pts)
    d = dirs
    if not (_parallel(d[1], d[2]) and _parallel(d[1], d[3])):
        raise _Reject
    if not (_perpendicular(d[3], d[4]) and _perpendicular(d[4], d[5])):
        raise _Reject
    if _line_distance_parallel(pts[1], d[1], pts[2]) < _TOL_GEOMETRY:
        raise _Reject
    if _line_distance_parallel(pts[2], d[1], pts[3]) < _TOL_GEOMETRY:
        raise _Reject
    _intersection(pts[4], d[4], pts[5], d[5])  # axes 5 and 6 must meet
    sign3 = 1.0 if np.dot(d[2], RB[:, 1]) > 0 else -1.0
    sign4 = 1.0 if np.dot(d[3], RB[:, 1]) > 0 else -1.0
    # home: axis 5 along +z (joint 4), axis 6 along +y (joint 5)
    d5 = RB.T @ d[4]
    q = np.zeros(6)
    q[3] = sign4 * math.atan2(-d5[0], d5[2])
    d6 = RB.T @ axes(q)[0][5]
    q[4] = math.atan2(d6[0], d6[1])
    dirs_h, pts_h, M_h = axes(q)
    expect = np.array([[0, 0, 1], [0, 1, 0], [0, sign3, 0], [0, sign4, 0], [0, 0, 1], [0, 1, 0]])
    if np.abs(dirs_h @ RB - expect).max() > 1e-7:
        raise _Reject
    w = _intersection(pts_h[4], dirs_h[4], pts_h[5], dirs_h[5])
    wB = RB.T @ (w - pB)
    p2 = RB.T @ (pts_h[1] - pB)
    p3 = RB.T @ (pts_h[2] - pB)
    p4 = RB.T @ (pts_h[3] - pB)
    planar = _planar_constants(p2[[0, 2]], p3[[0, 2]], p4[[0, 2]])
    const = [*_front_constants(RB, pB, M_h, w), wB[1], *planar, p4[0] - wB[0], p4[2] - wB[2]]
    sign = [1.0, 1.0, sign3, sign4, 1.0, 1.0]
    return _URIK("ur", frame_id, (dirs, pts, M0), q, sign, RB, pB, const)


def _angle_diff(a, b):
    """|a - b| modulo 2 pi, in [0, pi] [rad]."""
    return np.abs(np.remainder(a - b + _PI, _TAU) - _PI)


def _verify(model, data, frame_id, ik: ClosedFormIK) -> bool:
    """Check ``ik`` against Pinocchio at _N_VERIFY random configurations (fixed seed)."""
    import pinocchio as pin

    rng = np.random.default_rng(20240611)
    Q = rng.uniform(-_PI, _PI, size=(_N_VERIFY, 6))

    def reference(Q):
        T, J = np.empty((len(Q), 4, 4)), np.empty((len(Q), 6, 6))
        for n, q in enumerate(Q):
            J[n] = pin.computeFrameJacobian(
                model, data, q, frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            )
            T[n] = data.oMf[frame_id].homogeneous
        return T, J

    return _verify_against(ik, reference, Q)


def _verify_against(ik: ClosedFormIK, reference, Q: np.ndarray) -> bool:
    """Check ``ik`` against the forward kinematics `reference` ((N, 6) -> (N, 4, 4) poses,
    (N, 6, 6) Jacobians) at the configurations `Q`: its own forward kinematics, the batch
    against the single-pose branches, every branch's pose, and (away from singularities)
    one branch being the sample itself."""
    T, J = reference(Q)
    if not np.abs(ik.forward(Q) - T).max() <= _TOL_VERIFY:
        return False
    batch = ik.solutions_batch(T)
    rows = [ik.solutions(T[n]) for n in range(len(Q))]
    if any(r.shape != (8, 6) for r in rows):
        return False
    rows = np.array(rows)  # (N, 8, 6)
    if not np.array_equal(np.isnan(rows), np.isnan(batch)):
        return False
    ok = ~np.isnan(rows[:, :, 0])  # (N, 8)
    if not ok.any(axis=1).all():
        return False
    if not _angle_diff(rows[ok], batch[ok]).max() <= 1e-9:
        return False
    # one branch must be the sample itself, unless the sample is (nearly) singular
    regular = np.linalg.svd(J, compute_uv=False)[:, -1] > 1e-3
    off = np.where(
        ok, _angle_diff(np.where(ok[..., None], rows, 0.0), Q[:, None, :]).max(axis=2), np.inf
    )
    if not (off.min(axis=1)[regular] <= _TOL_Q_VERIFY).all():
        return False
    T_rows, _ = reference(rows[ok])
    owner = np.nonzero(ok)[0]
    return bool(np.abs(T_rows - T[owner]).max() <= _TOL_VERIFY)
