"""Closed-form inverse kinematics of a redundant 7R arm whose first three axes meet in one
point (the shoulder S) and whose fifth and sixth axes meet in another (the wrist point W),
the seventh joint's value given: the geometry of the Franka Emika Panda (He and Liu 2021,
"Analytical inverse kinematics for Franka Emika Panda", where the 7th joint is the free
parameter), recognised here from any model's axes, not from a robot's name.

In product-of-exponentials form, T(q) = E1(q1) ... E7(q7) M with Ei a rotation about axis i
(at q = 0). With q7 fixed, G = T M^-1 E7(-q7) = E1 ... E6 is known, and

- E1..E3 keep S and E5, E6 keep W, so |G W - S| = |E4(q4) W - S|: q4 from one distance
  (Paden-Kahan subproblem 3, two roots);
- E5(q5) E6(q6) (G^-1 S - W) = E4(-q4) S - W: two rotations about axes meeting in W
  (subproblem 2, two roots);
- E1 E2 E3 = G E6^-1 E5^-1 E4^-1 is a rotation about S: subproblem 2 on the direction of
  axis 3 gives q1, q2 (two roots), subproblem 1 gives q3.

That is eight branches for each q7, in plain float arithmetic (a single pose is a few tens of
microseconds in Python; numpy's per-call overhead would dominate 3-vectors). What a branch
returns is exact up to rounding; the solver verifies every answer by forward kinematics.

Robot.ik's fast path (:meth:`RedundantSolver.try_solve`) is the common case of
:meth:`RedundantSolver.solve` as Python source generated for the arm and its limits, every
constant a literal (the way IKFast writes an arm's IK as code): checks, one branch, limits
and the verifying FK in about 8 us.
"""

from __future__ import annotations

import math
import string

import numpy as np
import pinocchio as pin

from ..joints import Joints
from .base import POSITION_TOLERANCE, TRY_SOLVE_NAMES, IkPathResult, IkSolver, try_solve_head
from .closed_form import is_revolute_chain, joint_screws, line_meet, on_line
from .numeric import NumericSolver

__all__ = ["RedundantSolver", "ShoulderWristIK", "recognise_redundant"]

_forward_kinematics = pin.forwardKinematics
_frame_placement = pin.updateFramePlacement
_dist = math.dist

_TOL_VERIFY = 1e-9  # pose agreement with Pinocchio [m, -]
_N_VERIFY = 40  # random configurations checked by recognise_redundant
_SLACK = 1e-12  # |cos| up to 1 + this is clipped (a pose on a branch boundary)
_TWO_PI = 2.0 * math.pi
_PI = math.pi
_atan2, _acos, _sqrt = math.atan2, math.acos, math.sqrt
_hypot = math.hypot


def _mat(m, v):
    """The row-major 3x3 matrix `m` (9 floats) times the vector `v`."""
    v0, v1, v2 = v
    return (
        m[0] * v0 + m[1] * v1 + m[2] * v2,
        m[3] * v0 + m[4] * v1 + m[5] * v2,
        m[6] * v0 + m[7] * v1 + m[8] * v2,
    )


def _rot(w, c, s, v):
    """v rotated about the unit axis w by the angle of cosine c and sine s (Rodrigues)."""
    w0, w1, w2 = w
    v0, v1, v2 = v
    k = (w0 * v0 + w1 * v1 + w2 * v2) * (1.0 - c)
    return (
        v0 * c + (w1 * v2 - w2 * v1) * s + w0 * k,
        v1 * c + (w2 * v0 - w0 * v2) * s + w1 * k,
        v2 * c + (w0 * v1 - w1 * v0) * s + w2 * k,
    )


def _rotator(w):
    """A function (c, s, v) -> v rotated about the unit axis `w` (as :func:`_rot`): a
    quarter of the arithmetic for an axis along +-x, +-y or +-z (the usual URDF axes at
    q = 0)."""
    k = [i for i in range(3) if abs(w[i]) == 1.0]
    if not k:
        return lambda c, s, v: _rot(w, c, s, v)
    sign = w[k[0]]
    if k[0] == 0:

        def rotate(c, s, v):
            s *= sign
            return (v[0], v[1] * c - v[2] * s, v[2] * c + v[1] * s)

    elif k[0] == 1:

        def rotate(c, s, v):
            s *= sign
            return (v[0] * c + v[2] * s, v[1], v[2] * c - v[0] * s)

    else:

        def rotate(c, s, v):
            s *= sign
            return (v[0] * c - v[1] * s, v[1] * c + v[0] * s, v[2])

    return rotate


def _angler(w):
    """A function (u, v) -> :func:`_angle` about the unit axis `w`, cheaper for an axis
    along +-x, +-y or +-z."""
    k = [i for i in range(3) if abs(w[i]) == 1.0]
    if not k:
        return lambda u, v: _angle(w, u, v)
    i = k[0]
    sign = w[i]
    j, l = (i + 1) % 3, (i + 2) % 3

    def angle(u, v):
        uj, ul, vj, vl = u[j], u[l], v[j], v[l]
        return _atan2(sign * (uj * vl - ul * vj), uj * vj + ul * vl)

    return angle


def _angle(w, u, v):
    """The angle rotating u onto v about the unit axis w (subproblem 1; u and v at the same
    height along w and the same distance from it)."""
    w0, w1, w2 = w
    u0, u1, u2 = u
    v0, v1, v2 = v
    det = w0 * (u1 * v2 - u2 * v1) + w1 * (u2 * v0 - u0 * v2) + w2 * (u0 * v1 - u1 * v0)
    dot = (
        u0 * v0 + u1 * v1 + u2 * v2 - (w0 * u0 + w1 * u1 + w2 * u2) * (w0 * v0 + w1 * v1 + w2 * v2)
    )
    return _atan2(det, dot)


class _TwoAxes:
    """Subproblem 2 for two fixed unit axes a, b through one point: the pairs (ta, tb) with
    Ra(ta) Rb(tb) x = y for vectors x, y from that point (|x| = |y|)."""

    __slots__ = ("a", "b", "c", "n", "inv", "inv_n2", "angle_a", "angle_b")

    def __init__(self, a, b):
        a, b = np.asarray(a, float), np.asarray(b, float)
        self.a, self.b = tuple(a.tolist()), tuple(b.tolist())
        self.c = float(a @ b)
        n = np.cross(a, b)
        self.n = tuple(n.tolist())
        self.inv = 1.0 / (1.0 - self.c**2)
        self.inv_n2 = 1.0 / float(n @ n)
        self.angle_a, self.angle_b = _angler(self.a), _angler(self.b)

    def solve(self, x, y):
        """[(ta, tb), ...]: two pairs, one when the two coincide, none when no rotation pair
        takes x to y."""
        a, b, c, n = self.a, self.b, self.c, self.n
        ay = a[0] * y[0] + a[1] * y[1] + a[2] * y[2]
        bx = b[0] * x[0] + b[1] * x[1] + b[2] * x[2]
        alpha = (ay - c * bx) * self.inv
        beta = (bx - c * ay) * self.inv
        g2 = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) - alpha * alpha - beta * beta
        g2 = (g2 - 2.0 * alpha * beta * c) * self.inv_n2
        if g2 < 0.0:
            if g2 < -_SLACK * (1.0 + abs(alpha) + abs(beta)):
                return []
            g2 = 0.0
        gammas = (0.0,) if g2 == 0.0 else (_sqrt(g2), -_sqrt(g2))
        out = []
        for g in gammas:
            z = (
                alpha * a[0] + beta * b[0] + g * n[0],
                alpha * a[1] + beta * b[1] + g * n[1],
                alpha * a[2] + beta * b[2] + g * n[2],
            )
            out.append((self.angle_a(z, y), self.angle_b(x, z)))
        return out

    def toward(self, x, y, sb: float):
        """(ta, tb) of the pair whose intermediate vector z = Rb(tb) x lies on the side of
        the plane of a and b where Rb(sb) x does (the pair nearer a seed angle sb of b), or
        None when no pair takes x to y."""
        a, b, c, n = self.a, self.b, self.c, self.n
        y0, y1, y2 = y
        x0, x1, x2 = x
        ay = a[0] * y0 + a[1] * y1 + a[2] * y2
        bx = b[0] * x0 + b[1] * x1 + b[2] * x2
        alpha = (ay - c * bx) * self.inv
        beta = (bx - c * ay) * self.inv
        xx = x0 * x0 + x1 * x1 + x2 * x2
        g2 = (xx - alpha * alpha - beta * beta - 2.0 * alpha * beta * c) * self.inv_n2
        if g2 < 0.0:
            if g2 < -_SLACK * (1.0 + abs(alpha) + abs(beta)):
                return None
            g2 = 0.0
        g = _sqrt(g2)
        # the side of Rb(sb) x: n . Rb(sb) x = cos(sb) n.x + sin(sb) n.(b x x), as n.b = 0
        n0, n1, n2 = n
        side = math.cos(sb) * (n0 * x0 + n1 * x1 + n2 * x2) + math.sin(sb) * (
            n0 * (b[1] * x2 - b[2] * x1)
            + n1 * (b[2] * x0 - b[0] * x2)
            + n2 * (b[0] * x1 - b[1] * x0)
        )
        if side < 0.0:
            g = -g
        z = (
            alpha * a[0] + beta * b[0] + g * n0,
            alpha * a[1] + beta * b[1] + g * n1,
            alpha * a[2] + beta * b[2] + g * n2,
        )
        return self.angle_a(z, y), self.angle_b(x, z)


class ShoulderWristIK:
    """The eight branches of a 7R arm with a spherical shoulder (axes 1-3 meet in S) and
    axes 5, 6 meeting in W, for a given value of joint 7 (see the module docstring).

    Built by :func:`recognise_redundant` from a Pinocchio model; immutable."""

    family = "spherical-shoulder-7r"

    def __init__(self, w, r, M, S, W):
        self.w = [tuple(x.tolist()) for x in w]
        """The unit axis directions (7, 3) in the base frame at q = 0."""
        self.r = [tuple(x.tolist()) for x in r]
        """A point of each axis [m]."""
        self.M = np.array(M, dtype=float)
        """T_base_tcp at q = 0."""
        self.S = tuple(S.tolist())
        self.W = tuple(W.tolist())
        Minv = np.linalg.inv(self.M)
        self._RMinv = Minv[:3, :3].ravel().tolist()
        self._pMinv = Minv[:3, 3].tolist()
        self._RM = self.M[:3, :3].ravel().tolist()
        self._pM = self.M[:3, 3].tolist()
        # q4: |R4(t) u + r4 - S| = d  <=>  rho cos(t - phi) = C0 - d^2 / 2
        w4 = w[3]
        u = W - r[3]
        v = S - r[3]
        h = float(w4 @ u - w4 @ v)
        up = u - (w4 @ u) * w4
        vp = v - (w4 @ v) * w4
        A = float(up @ vp)
        B = float(np.cross(w4, up) @ vp)
        self._rho = math.hypot(A, B)
        self._phi = math.atan2(B, A)
        self._C0 = 0.5 * (h * h + float(up @ up) + float(vp @ vp))
        self._v4 = tuple(v.tolist())  # S - r4
        self._wrist = _TwoAxes(w[4], w[5])
        self._shoulder = _TwoAxes(w[0], w[1])
        # a direction across axis 3 (for q3 by subproblem 1)
        across = np.cross(w[2], w[1])
        self._across = tuple((across / np.linalg.norm(across)).tolist())
        self._axis3 = self.w[2]
        self._pair = (self._axis3, self._across)
        self._rots = tuple(_rotator(a) for a in self.w)
        self._angle3 = _angler(self._axis3)
        self._y_offset = tuple((r[3] - W).tolist())
        # W about axis 7: W - r7 = u_par + u_perp
        u = W - r[6]
        u_par = float(w[6] @ u) * w[6]
        up = u - u_par
        self._up7_2 = float(up @ up)
        self._b7 = tuple((Minv[:3, :3] @ (r[6] + u_par) + Minv[:3, 3]).tolist())
        self._u1 = tuple((Minv[:3, :3] @ up).tolist())
        self._u2 = tuple((Minv[:3, :3] @ np.cross(w[6], up)).tolist())
        self._x_offset = tuple((r[6] - W).tolist())

    def branches(self, T: np.ndarray, q7: float) -> list[list[float]]:
        """Up to eight joint vectors (angles in (-pi, pi], the seventh `q7`) putting the TCP
        at `T` (4x4); fewer where a branch does not exist (beyond the arm's reach)."""
        out: list[list[float]] = []
        stage = self.wrist_stage(self.pose(T), q7)
        if stage is None:
            return out
        x, rotate, roots = stage
        for q4 in roots:
            for q5, q6 in self._wrist.solve(x, self.wrist_target(q4)):
                y3, ya = rotate(q4, q5, q6)
                for q1, q2 in self._shoulder.solve(self._axis3, y3):
                    out.append([q1, q2, self.q3(q1, q2, ya), q4, q5, q6, q7])
        return out

    def near(self, pose: tuple, q7: float, seed) -> list[float] | None:
        """One branch at `q7` for :meth:`pose`'s `pose`, chosen stage by stage towards the
        seed (the root of q4 nearest seed[3], then the wrist pair and the shoulder pair on
        the seed's side of their subproblems), or None when it does not exist. From a
        nearby seed it is the solution next to the seed (unless the rest of the arm is
        singular at this q7); a third of the work of :meth:`branches`, written out flat
        (the hot path of IK from a nearby seed: what :meth:`wrist_stage`, :meth:`rotate`
        and :meth:`q3` do, for one branch)."""
        P, Q, R, f, RG = pose
        c7, s7 = math.cos(q7), math.sin(q7)
        cos4 = (self._C0 - 0.5 * (P + Q * c7 + R * s7)) / self._rho
        if cos4 > 1.0 or cos4 < -1.0:
            if abs(cos4) > 1.0 + _SLACK:
                return None
            cos4 = 1.0 if cos4 > 0.0 else -1.0
        a4 = _acos(cos4)
        phi = self._phi
        # of phi +- a4 (a4 in [0, pi]) the root nearer the seed is on its side of phi
        q4 = phi + a4 if (seed[3] - phi + _PI) % _TWO_PI >= _PI else phi - a4
        q4 = (q4 + _PI) % _TWO_PI - _PI
        rot1, rot2, _, rot4, rot5, rot6, rot7 = self._rots
        e = rot7(c7, s7, f)
        xo = self._x_offset
        x = (e[0] + xo[0], e[1] + xo[1], e[2] + xo[2])
        c4, s4 = math.cos(q4), -math.sin(q4)
        yv = rot4(c4, s4, self._v4)
        yo = self._y_offset
        pair = self._wrist.toward(x, (yv[0] + yo[0], yv[1] + yo[1], yv[2] + yo[2]), seed[5])
        if pair is None:
            return None
        q5, q6 = pair
        c5, s5 = math.cos(q5), -math.sin(q5)
        c6, s6 = math.cos(q6), -math.sin(q6)
        axis3, across = self._pair
        v = rot7(c7, -s7, rot6(c6, s6, rot5(c5, s5, rot4(c4, s4, axis3))))
        y3 = _mat(RG, v)
        v = rot7(c7, -s7, rot6(c6, s6, rot5(c5, s5, rot4(c4, s4, across))))
        ya = _mat(RG, v)
        pair = self._shoulder.toward(axis3, y3, seed[1])
        if pair is None:
            return None
        q1, q2 = pair
        v = rot2(math.cos(q2), -math.sin(q2), rot1(math.cos(q1), -math.sin(q1), ya))
        return [q1, q2, self._angle3(across, v), q4, q5, q6, q7]

    def pose(self, T: np.ndarray) -> tuple:
        """What every joint-7 value shares for the target `T` (4x4): (P, Q, R) of
        :meth:`distance2`, f = M T^-1 S - r7 and the rotation R_T R_Minv (row-major)."""
        (R00, R01, R02, p0), (R10, R11, R12, p1), (R20, R21, R22, p2), _ = T.tolist()
        S, r7, m = self.S, self.r[6], self._RMinv
        # g = R_T^T (S - p_T)
        e0, e1, e2 = S[0] - p0, S[1] - p1, S[2] - p2
        g0 = R00 * e0 + R10 * e1 + R20 * e2
        g1 = R01 * e0 + R11 * e1 + R21 * e2
        g2 = R02 * e0 + R12 * e1 + R22 * e2
        # |G W - S|^2 with G W = T Minv (r7 + u_par + cos t u_perp - sin t (w7 x u_perp)):
        # R_T^T (T Minv X - S) = Minv X - g, so with b = Minv (r7 + u_par) and the constant
        # directions u1 = R_Minv u_perp, u2 = R_Minv (w7 x u_perp), |u1| = |u2| = |u_perp|:
        b, u1, u2 = self._b7, self._u1, self._u2
        a0, a1, a2 = b[0] - g0, b[1] - g1, b[2] - g2
        P = a0 * a0 + a1 * a1 + a2 * a2 + self._up7_2
        Q = 2.0 * (a0 * u1[0] + a1 * u1[1] + a2 * u1[2])
        R = -2.0 * (a0 * u2[0] + a1 * u2[1] + a2 * u2[2])
        # f = M T^-1 S - r7 = R_M g + p_M - r7
        M_, pM = self._RM, self._pM
        f = (
            M_[0] * g0 + M_[1] * g1 + M_[2] * g2 + pM[0] - r7[0],
            M_[3] * g0 + M_[4] * g1 + M_[5] * g2 + pM[1] - r7[1],
            M_[6] * g0 + M_[7] * g1 + M_[8] * g2 + pM[2] - r7[2],
        )
        RG = (
            R00 * m[0] + R01 * m[3] + R02 * m[6],
            R00 * m[1] + R01 * m[4] + R02 * m[7],
            R00 * m[2] + R01 * m[5] + R02 * m[8],
            R10 * m[0] + R11 * m[3] + R12 * m[6],
            R10 * m[1] + R11 * m[4] + R12 * m[7],
            R10 * m[2] + R11 * m[5] + R12 * m[8],
            R20 * m[0] + R21 * m[3] + R22 * m[6],
            R20 * m[1] + R21 * m[4] + R22 * m[7],
            R20 * m[2] + R21 * m[5] + R22 * m[8],
        )
        return P, Q, R, f, RG

    def distance2(self, T: np.ndarray) -> tuple[float, float, float]:
        """(P, Q, R) with |G W - S|^2 = P + Q cos q7 + R sin q7 for the target `T`: the
        squared distance joint 4 must put W at from S, as a function of q7 [m^2]."""
        return self.pose(T)[:3]

    def distance2_range(self, lo4: float, hi4: float) -> tuple[float, float]:
        """The range of |E4(q4) W - S|^2 for q4 within [lo4, hi4] [m^2] (widened by 1e-9)."""
        rho, phi, C0 = self._rho, self._phi, self._C0
        ts = [lo4, hi4]
        for c in (phi, phi + _PI):
            t = c + _TWO_PI * math.ceil((lo4 - c) / _TWO_PI)
            if t <= hi4:
                ts.append(t)
        vals = [2.0 * (C0 - rho * math.cos(t - phi)) for t in ts]
        return min(vals) - 1e-9, max(vals) + 1e-9

    def wrist_target(self, q4):
        """E4(-q4) S - W: where the wrist rotations must take G^-1 S - W."""
        yo = self._y_offset
        yv = self._rots[3](math.cos(q4), -math.sin(q4), self._v4)
        return (yv[0] + yo[0], yv[1] + yo[1], yv[2] + yo[2])

    def q3(self, q1, q2, ya):
        """q3 from R3(q3) across = R2(-q2) R1(-q1) Rg across."""
        rot1, rot2 = self._rots[0], self._rots[1]
        v = rot2(math.cos(q2), -math.sin(q2), rot1(math.cos(q1), -math.sin(q1), ya))
        return self._angle3(self._across, v)

    def wrist_stage(self, pose: tuple, q7: float):
        """(x = G^-1 S - W, rotate, the roots of q4) for :meth:`pose`'s `pose` and `q7`, or
        None when no q4 puts W at its distance from S; rotate(q4, q5, q6) gives Rg applied
        to the direction of axis 3 and to the direction across it, Rg = R1 R2 R3."""
        P, Q, R, f, RG = pose
        c7, s7 = math.cos(q7), math.sin(q7)
        cos4 = (self._C0 - 0.5 * (P + Q * c7 + R * s7)) / self._rho
        if cos4 > 1.0 or cos4 < -1.0:
            if abs(cos4) > 1.0 + _SLACK:
                return None
            cos4 = 1.0 if cos4 > 0.0 else -1.0
        a4 = _acos(cos4)
        phi = self._phi
        if a4 > 0.0:
            roots = ((phi + a4 + _PI) % _TWO_PI - _PI, (phi - a4 + _PI) % _TWO_PI - _PI)
        else:
            roots = ((phi + _PI) % _TWO_PI - _PI,)
        _, _, _, rot4, rot5, rot6, rot7 = self._rots
        e = rot7(c7, s7, f)
        xo = self._x_offset
        x = (e[0] + xo[0], e[1] + xo[1], e[2] + xo[2])
        pair = self._pair

        def rotate(q4, q5, q6):
            """Rg v = R_T R_Minv R7(-q7) R6(-q6) R5(-q5) R4(-q4) v for the two directions."""
            c4, s4 = math.cos(q4), -math.sin(q4)
            c5, s5 = math.cos(q5), -math.sin(q5)
            c6, s6 = math.cos(q6), -math.sin(q6)
            out = []
            for v in pair:
                u = rot6(c6, s6, rot5(c5, s5, rot4(c4, s4, v)))
                out.append(_mat(RG, rot7(c7, -s7, u)))
            return out

        return x, rotate, roots

    def forward(self, q) -> np.ndarray:
        """T_base_tcp (4x4) at `q` by the product of exponentials (for the checks)."""
        T = np.eye(4)
        for i in range(7):
            E = np.eye(4)
            R = pin.exp3(np.asarray(self.w[i]) * q[i])
            E[:3, :3] = R
            E[:3, 3] = np.asarray(self.r[i]) - R @ np.asarray(self.r[i])
            T = T @ E
        return T @ self.M


def recognise_redundant(model: pin.Model, frame_id: int) -> ShoulderWristIK | None:
    """The closed form of a 7R serial arm with axes 1-3 meeting in one point and axes 5, 6 in
    another (the seventh joint given), read from `model` at q = 0 for the TCP frame
    `frame_id` and verified against Pinocchio's forward kinematics at random configurations
    (every branch reproduces the pose within 1e-9, one of them is the sampled q); None for
    any other geometry. Never raises for an unknown geometry."""
    try:
        if not is_revolute_chain(model, frame_id, 7):
            return None
        data = model.createData()
        axes = joint_screws(model, data, frame_id, np.zeros(7))
        if axes is None:
            return None
        w, r, M = axes
        # axes along a base axis to rounding are that axis (the fast rotations of
        # _rotator); the verification below holds the result to Pinocchio's FK
        for i in range(7):
            k = int(np.argmax(np.abs(w[i])))
            if abs(abs(w[i][k]) - 1.0) < 1e-12:
                w[i] = np.where(np.arange(3) == k, np.sign(w[i][k]), 0.0)
        S = line_meet(r[0], w[0], r[1], w[1])
        W = line_meet(r[4], w[4], r[5], w[5])
        if S is None or W is None or not on_line(S, r[2], w[2]):
            return None
        if np.linalg.norm(np.cross(w[1], w[2])) < 1e-6:
            return None
        # q4 is read from |W - S|: neither may lie on axis 4
        if on_line(S, r[3], w[3]) or on_line(W, r[3], w[3]):
            return None
        ik = ShoulderWristIK(w, r, M, S, W)
        return ik if _verify(model, data, frame_id, ik) else None
    except (ArithmeticError, ValueError, IndexError, RuntimeError, np.linalg.LinAlgError):
        return None


def _verify(model, data, frame_id, ik: ShoulderWristIK) -> bool:
    """Check ``ik`` against Pinocchio at _N_VERIFY random configurations (fixed seed)."""
    rng = np.random.default_rng(20261215)
    for q in rng.uniform(-3.0, 3.0, size=(_N_VERIFY, 7)):
        pin.forwardKinematics(model, data, q)
        T = pin.updateFramePlacement(model, data, frame_id).homogeneous.copy()
        if not np.abs(ik.forward(q) - T).max() <= _TOL_VERIFY:
            return False
        rows = ik.branches(T, float(q[6]))
        if not rows:
            return False
        best = math.inf
        for row in rows:
            pin.forwardKinematics(model, data, np.array(row))
            Tb = pin.updateFramePlacement(model, data, frame_id).homogeneous
            if not np.abs(Tb - T).max() <= 1e-8:
                return False
            diff = (np.array(row) - q + math.pi) % _TWO_PI - math.pi
            best = min(best, float(np.abs(diff).max()))
        # one branch is the sample itself, unless the sample is (nearly) singular
        J = pin.computeFrameJacobian(model, data, q, frame_id, pin.ReferenceFrame.LOCAL)
        if np.linalg.svd(J[:, :6], compute_uv=False)[-1] > 1e-3 and best > 1e-6:
            return False
    return True


_HALVING = tuple((2 * i + 1) / 2**k for k in range(1, 7) for i in range(2 ** (k - 1)))
"""1/2, 1/4, 3/4, 1/8, 3/8, ..., 63/64: each level halves the gaps the levels before left."""


def _max_step(q: list[float], seed: list[float]) -> float:
    """The largest |q_i - seed_i| [rad or m]."""
    return max(abs(a - b) for a, b in zip(q, seed))  # noqa: B905


class RedundantSolver(IkSolver):
    """:class:`ShoulderWristIK` within the joint limits, the numeric solver behind it.

    What :meth:`solve` returns (joint 7 is the free parameter of the redundant arm):

    - Joint 7 is held at the seed's value (clipped into its limits) and one branch is
      computed, chosen stage by stage towards the seed (:meth:`ShoulderWristIK.near`). Within
      the limits and within :attr:`STEP_SLACK` of the seed in every joint, it is the answer:
      the solution next to a nearby seed, with joint 7 exactly where the seed has it.
    - Otherwise the seed's TCP pose is compared with the target. A nearby seed (within
      :attr:`NEAR`) takes the branch nearest the seed among the eight at its joint-7 value;
      where that is farther from the seed than the seed's pose error suggests
      (:attr:`STEP_GAIN`: the rest of the arm is nearly singular at that q7) or missing,
      Newton from the seed (all seven joints move) is taken when it lands nearer. If neither
      has a solution, joint 7 is walked outward from the seed's value in steps of
      :attr:`SWEEP_STEP`.
    - From a far seed, the branch towards the seed at its joint-7 value is the answer when it
      is within the limits (any solution is as near); otherwise joint 7 is spread over the
      values where joint 4 can reach (:meth:`_spread`, the q7 intervals solved in closed
      form) until one has a branch within the limits.
    - Where all that finds nothing (a solution set narrower than the steps, a numerical
      corner), the numeric solver decides from the seed, with its restarts.

    Every answer is verified by one Pinocchio forward kinematics (Newton's by construction);
    a closed-form answer that misses the tolerance is polished by Newton from it.

    Paths (:meth:`solve_path`) and :meth:`solutions` are the numeric solver's: Newton from the
    previous sample moves joint 7 as the path needs, continuously.
    """

    SWEEP_STEP = 0.05
    """[rad] Step of the joint-7 sweep from a nearby seed whose joint-7 value has no
    solution."""
    NEAR = 0.3
    """A seed whose TCP pose is within this of the target (Euclidean distance of the 4x4
    matrices: metres and rotation entries) is nearby: Newton from it is the alternative
    where the closed form at its joint-7 value lands far from it."""
    STEP_SLACK = 0.005
    STEP_GAIN = 4.0
    """[rad] From a nearby seed at pose distance e, a closed-form answer farther than
    STEP_SLACK + STEP_GAIN e from the seed in any joint (the rest of the arm is nearly
    singular at the seed's joint-7 value) is compared with Newton's from the seed."""

    def __init__(self, shoulder_wrist: ShoulderWristIK, joints: Joints, numeric: NumericSolver):
        self.redundant = shoulder_wrist
        self.family = shoulder_wrist.family
        self.joints = joints
        self.numeric = numeric
        self.reach = numeric.reach
        self._chain = numeric.chain
        self._model = numeric.chain.model
        self._frame_id = numeric.chain.frame_id
        self._lower = joints.lower_exact
        self._upper = joints.upper_exact
        self._w = joints.seed_weights
        self._d2_range = shoulder_wrist.distance2_range(self._lower[3], self._upper[3])

    # ---------------------------------------------------------------- IkSolver
    def solve(self, T, seed, *, restarts: int = 50, max_iterations: int = 100):
        if self.beyond_reach(T):
            return None
        s = seed.tolist()
        lo7, hi7 = self._lower[6], self._upper[6]
        q7 = min(max(s[6], lo7), hi7)
        ik = self.redundant
        pose = ik.pose(T)
        q, step = self._in_limits(ik.near(pose, q7, s), s)
        q = self._decide(T, seed, s, pose, q7, q, step, None)
        if q is not None:
            return q
        return self.numeric.solve(T, seed, restarts=restarts, max_iterations=max_iterations)

    def _decide(self, T, seed, s, pose, q7, q, step, e) -> np.ndarray | None:
        """What :meth:`solve` answers after the branch at the seed's joint-7 value `q7`
        (`q` within the limits, `step` its largest joint distance from the seed `s`), or
        None where the numeric solver decides; `e` the seed's pose error when known (else
        None). The same from :meth:`try_solve`'s generated code, which hands its cases on
        here rather than to Robot.ik's general path (that would compute them again)."""
        if q is None or step > self.STEP_SLACK:
            if e is None:
                # how far the seed's pose is from T (position [m] and rotation entries
                # together): a nearby seed's solution is about as far in joint space
                model, data, fid = self._model, self._chain.data, self._frame_id
                _forward_kinematics(model, data, seed)
                h = _frame_placement(model, data, fid).homogeneous
                e = _dist(h.ravel().tolist(), T.ravel().tolist())
            if e < self.NEAR:
                bound = self.STEP_SLACK + self.STEP_GAIN * e
                if step > bound:  # none, or another branch: the nearest of all eight
                    q = self._nearest(pose, q7, s)
                    step = math.inf if q is None else _max_step(q, s)
                if step > bound:
                    # q7 held where the rest of the arm is (nearly) singular, or no branch
                    # there: Newton from the seed moves all seven joints and stays near it
                    qn = self.numeric.newton(T, seed, 30)
                    if qn is not None and _max_step(qn.tolist(), s) < step:
                        return qn
                if q is None:
                    q = self._sweep(pose, q7, s, self.SWEEP_STEP)
            elif q is None:
                q = self._spread(pose, q7, s)
        if q is not None:
            q = np.array(q)
            if self._verified(q, T):
                return q
            return self.numeric.newton(T, q, 30)
        return None

    def try_solve(self, T, seed):
        """:meth:`IkSolver.try_solve` by a function generated for this arm and these limits:
        the checks of the pose and the seed, what :meth:`solve` computes where joint 7 held
        at the seed's value gives the answer (:meth:`ShoulderWristIK.pose`,
        :meth:`ShoulderWristIK.near`, the limits, the seed's pose error beyond
        :attr:`STEP_SLACK`) and the verification by one Pinocchio FK, in one Python function
        with every constant a literal (the same floats as :meth:`solve`'s, bit for bit
        but for signed zeros: see the comment above :class:`_E`).
        Anything else (no branch at that joint-7 value, an answer farther than the seed's
        pose error allows, a miss) goes on to :meth:`_decide` with what is computed, and
        what that leaves (the numeric solver's restarts) is None: Robot.ik's general path
        decides. Compiled on the first
        call (a few ms): it replaces this method."""
        source = _try_solve_source(
            self.redundant, self._lower, self._upper, self.reach + POSITION_TOLERANCE
        )
        namespace = {
            **TRY_SOLVE_NAMES,
            "_dist": _dist,
            "_cos": math.cos,
            "_sin": math.sin,
            "_acos": _acos,
            "_atan2": _atan2,
            "_sqrt": _sqrt,
            "_np_array": np.array,
            "_forward_kinematics": _forward_kinematics,
            "_frame_placement": _frame_placement,
            "_CHAIN": self._chain,
            "_MODEL": self._model,
            "_FRAME_ID": self._frame_id,
            "_POSITION_TOLERANCE": POSITION_TOLERANCE,
            "_STEP_SLACK": self.STEP_SLACK,
            "_STEP_GAIN": self.STEP_GAIN,
            "_NEAR": self.NEAR,
            "_INF": math.inf,
            "_decide": self._decide,
        }
        exec(compile(source, f"<redundant try_solve: {self.family}>", "exec"), namespace)
        self.try_solve = namespace["try_solve"]
        self.try_solve_source = source
        return self.try_solve(T, seed)

    def _verified(self, q: np.ndarray, T: np.ndarray) -> bool:
        """True when the TCP at `q` is within 1e-6 m and 1e-6 rad of `T`: one Pinocchio FK
        (as ClosedFormSolver.solve: sqrt(|dp|^2 + |dR|_F^2) within 1e-6 bounds both
        errors; otherwise the exact test decides)."""
        model, data = self._model, self._chain.data
        _forward_kinematics(model, data, q)
        h = _frame_placement(model, data, self._frame_id).homogeneous
        if _dist(h.ravel().tolist(), T.ravel().tolist()) <= POSITION_TOLERANCE:
            return True
        return self.numeric.residual(q, T) is not None

    def solutions(self, T, *, seeds: int = 200) -> list[np.ndarray]:
        return self.numeric.solutions(T, seeds=seeds)

    def solve_path(self, T_path, seed) -> IkPathResult:
        return self.numeric.solve_path(T_path, seed)

    # ---------------------------------------------------------------- the branches
    def _q7_intervals(self, pose: tuple) -> list[tuple[float, float]]:
        """The intervals of joint-7 values within its limits where joint 4, within its
        limits, can put W at its distance from S (:meth:`ShoulderWristIK.distance2`): no
        other q7 has a solution."""
        lo7, hi7 = self._lower[6], self._upper[6]
        P, Q, R = pose[:3]
        A = math.hypot(Q, R)
        d2lo, d2hi = self._d2_range
        if A < 1e-12:  # W on axis 7: q7 does not change the distance
            return [(lo7, hi7)] if d2lo <= P <= d2hi else []
        cl, ch = (d2lo - P) / A, (d2hi - P) / A
        if cl > 1.0 or ch < -1.0:
            return []
        a_in, a_out = _acos(min(ch, 1.0)), _acos(max(cl, -1.0))
        psi = math.atan2(R, Q)
        intervals = []
        for start, end in ((psi + a_in, psi + a_out), (psi - a_out, psi - a_in)):
            # every whole-turn copy of [start, end] that meets [lo7, hi7], a hair inside
            k = math.floor((lo7 - end) / _TWO_PI)
            while start + k * _TWO_PI <= hi7:
                lo, hi = max(start + k * _TWO_PI, lo7), min(end + k * _TWO_PI, hi7)
                if lo <= hi:
                    margin = min(1e-6, 0.5 * (hi - lo))
                    intervals.append((lo + margin, hi - margin))
                k += 1
        return intervals

    def _sweep(self, pose: tuple, q7: float, seed: list[float], step: float) -> list[float] | None:
        """The nearest branch within the limits at the joint-7 value nearest `q7` that has
        one (`q7` itself first), in steps of `step` [rad] both ways through
        :meth:`_q7_intervals`, or None."""
        candidates = []
        for lo, hi in self._q7_intervals(pose):
            t0 = min(max(q7, lo), hi)
            candidates.append(t0)
            t = t0 + step
            while t <= hi:
                candidates.append(t)
                t += step
            t = t0 - step
            while t >= lo:
                candidates.append(t)
                t -= step
        candidates.sort(key=lambda t: abs(t - q7))
        for t in candidates:
            q = self._nearest(pose, t, seed)
            if q is not None:
                return q
        return None

    def _spread(self, pose: tuple, q7: float, seed: list[float]) -> list[float] | None:
        """A branch within the limits at some joint-7 value (`q7` first when it can have
        one), or None: the values of :meth:`_q7_intervals` in halving order (the middle of
        each interval, then its quarters, eighths, ... down to 1/64), which finds one in
        fewer tries than walking from the seed's value (median one; the seed is far: any
        solution is as near)."""
        intervals = self._q7_intervals(pose)
        if not intervals:
            return None
        if any(lo <= q7 <= hi for lo, hi in intervals):
            q = self._nearest(pose, q7, seed)
            if q is not None:
                return q
        intervals.sort(key=lambda iv: iv[0] - iv[1])  # the longest first
        for f in _HALVING:
            for lo, hi in intervals:
                q = self._nearest(pose, lo + f * (hi - lo), seed)
                if q is not None:
                    return q
        return None

    def _in_limits(self, row: list[float] | None, seed: list[float]):
        """(row, step): `row` with each revolute angle shifted by whole turns towards the
        seed and into the limits, and its largest |row_i - seed_i|; (None, inf) when it
        cannot be (or `row` is None)."""
        if row is None:
            return None, math.inf
        lower, upper = self._lower, self._upper
        step = abs(row[6] - seed[6])
        for i in range(6):
            v, lo, hi, si = row[i], lower[i], upper[i], seed[i]
            if v - si > _PI or si - v > _PI:
                v += _TWO_PI * round((si - v) / _TWO_PI)
            if v > hi:
                v -= _TWO_PI
            elif v < lo:
                v += _TWO_PI
            if v < lo - 1e-9 or v > hi + 1e-9:
                return None, math.inf
            v = lo if v < lo else hi if v > hi else v
            row[i] = v
            d = v - si if v > si else si - v
            if d > step:
                step = d
        return row, step

    def _nearest(self, pose: tuple, q7: float, seed: list[float]) -> list[float] | None:
        """The branch at joint-7 value `q7` within the limits nearest `seed` (each revolute
        angle shifted by whole turns towards the seed), or None. Branches are pruned stage by
        stage: a root of q4 outside its limits is not followed to the wrist, nor a wrist
        pair outside its limits to the shoulder."""
        ik = self.redundant
        stage = ik.wrist_stage(pose, q7)
        if stage is None:
            return None
        x, rotate, roots = stage
        shift = self._shift
        weights = self._w
        best, best_d = None, math.inf
        e = (q7 - seed[6]) * weights[6]
        d7 = e * e
        for root in roots:
            q4 = shift(3, root, seed[3])
            if q4 is None:
                continue
            e = (q4 - seed[3]) * weights[3]
            d4 = d7 + e * e
            for t5, t6 in ik._wrist.solve(x, ik.wrist_target(q4)):
                q5 = shift(4, t5, seed[4])
                q6 = shift(5, t6, seed[5])
                if q5 is None or q6 is None:
                    continue
                e5, e6 = (q5 - seed[4]) * weights[4], (q6 - seed[5]) * weights[5]
                d6 = d4 + e5 * e5 + e6 * e6
                if d6 >= best_d:
                    continue
                y3, ya = rotate(q4, q5, q6)
                for t1, t2 in ik._shoulder.solve(ik._axis3, y3):
                    q1 = shift(0, t1, seed[0])
                    q2 = shift(1, t2, seed[1])
                    if q1 is None or q2 is None:
                        continue
                    e1, e2 = (q1 - seed[0]) * weights[0], (q2 - seed[1]) * weights[1]
                    d2 = d6 + e1 * e1 + e2 * e2
                    if d2 >= best_d:
                        continue
                    q3 = shift(2, ik.q3(q1, q2, ya), seed[2])
                    if q3 is None:
                        continue
                    e3 = (q3 - seed[2]) * weights[2]
                    d = d2 + e3 * e3
                    if d < best_d:
                        best, best_d = [q1, q2, q3, q4, q5, q6, q7], d
        return best

    def _shift(self, i: int, v: float, s: float) -> float | None:
        """Angle `v` of joint `i` shifted by whole turns towards `s` and into the limits
        (clamped onto them within 1e-9), or None."""
        lo, hi = self._lower[i], self._upper[i]
        v += _TWO_PI * round((s - v) / _TWO_PI)
        if v > hi:
            v -= _TWO_PI
        elif v < lo:
            v += _TWO_PI
        if v < lo - 1e-9 or v > hi + 1e-9:
            return None
        return lo if v < lo else hi if v > hi else v


# ------------------------------------------------------------------------------------------
# Robot.ik's fast path as generated straight-line code
# ------------------------------------------------------------------------------------------
#
# RedundantSolver.try_solve is the text of what solve does in its common cases (pose, near,
# _in_limits, the seed's pose error, the verifying FK) for one arm and its limits, every
# constant a literal and every rotation and subproblem inline (_E, _Source): the same
# operations in the same order on the same values as the methods above, but for the
# products with the arm's structural zeros, which it leaves out. The answers are the same
# floats, bit for bit (tests compare them), except where an intermediate is exactly zero
# and the sign of that zero decides an atan2 on its branch cut (the angles then agree
# modulo 2 pi; the joint values after the limits' whole-turn shifts to rounding).

# the checks of the pose and the seed (base.try_solve_head), and the reach
_TRY_HEAD = (
    try_solve_head(7, "R", ("p0", "p1", "p2"), "s0, s1, s2, s3, s4, s5, s6")
    + "    if _hypot(p0, p1, p2) > $FAR:\n        return None\n"
)


def _lit(x: float) -> str:
    """Python source of the finite float `x` (repr reads back as the same float), in
    parentheses when negative."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"not a finite constant: {x}")
    return f"({x!r})" if math.copysign(1.0, x) < 0 else repr(x)


class _E:
    """An expression of the generated code, simplified where the value cannot change:
    constant operands folded (what the interpreter computes), x * 1.0 = x, x * -1.0 = -x,
    -(-x) = x, (-x) * y = -(x * y), x + (-y) = x - y, x - (-y) = x + y, all exact in IEEE
    arithmetic; and the products with a structural 0.0 of the arm left out of their sums
    (x * 0.0 is a zero for finite x, and a + (+-0.0) == a), which changes at most the sign
    of an intermediate that is exactly zero (a third of the arithmetic for the Panda's
    axis-aligned joints)."""

    __slots__ = ("text", "value", "neg")

    def __init__(self, text: str | None = None, value: float | None = None, neg=None):
        self.text, self.value, self.neg = text, value, neg

    def __str__(self) -> str:
        if self.value is not None:
            return _lit(self.value)
        if self.neg is not None:
            return f"(-{self.neg})"
        return self.text

    @staticmethod
    def of(x) -> _E:
        if isinstance(x, _E):
            return x
        if isinstance(x, str):
            return _E(text=x)
        return _E(value=float(x))

    def _is(self, v: float) -> bool:
        return (
            self.value is not None
            and self.value == v
            and math.copysign(1.0, self.value) == math.copysign(1.0, v)
        )

    def _zero(self):
        return self.value is not None and self.value == 0.0

    def __neg__(self) -> _E:
        if self.value is not None:
            return _E(value=-self.value)
        if self.neg is not None:
            return self.neg
        return _E(neg=self)

    def __add__(self, other) -> _E:
        a, b = self, _E.of(other)
        if a.value is not None and b.value is not None:
            return _E(value=a.value + b.value)
        if b._zero():
            return a
        if a._zero():
            return b
        if b.neg is not None:
            return a - b.neg
        return _E(text=f"({a} + {b})")

    def __radd__(self, other) -> _E:
        return _E.of(other) + self

    def __sub__(self, other) -> _E:
        a, b = self, _E.of(other)
        if a.value is not None and b.value is not None:
            return _E(value=a.value - b.value)
        if b._zero():
            return a
        if a._zero():
            return -b
        if b.neg is not None:
            return a + b.neg
        return _E(text=f"({a} - {b})")

    def __rsub__(self, other) -> _E:
        return _E.of(other) - self

    def __mul__(self, other) -> _E:
        a, b = self, _E.of(other)
        if a.value is not None and b.value is not None:
            return _E(value=a.value * b.value)
        if a._zero() or b._zero():
            return _E(value=0.0)
        if a.neg is not None:
            return -(a.neg * b)
        if b.neg is not None:
            return -(a * b.neg)
        for x, y in ((a, b), (b, a)):
            if x._is(1.0):
                return y
            if x._is(-1.0):
                return -y
        return _E(text=f"({a} * {b})")

    def __rmul__(self, other) -> _E:
        return _E.of(other) * self

    def __truediv__(self, other) -> _E:
        a, b = self, _E.of(other)
        if a.value is not None and b.value is not None:
            return _E(value=a.value / b.value)
        return _E(text=f"({a} / {b})")


def _consts(v) -> tuple[_E, _E, _E]:
    return tuple(_E(value=float(x)) for x in v)


class _Source:
    """Lines of generated code and fresh local names."""

    def __init__(self, indent: str = "    "):
        self.lines: list[str] = []
        self.indent = indent
        self._n = 0
        self.fail = "return None"
        """The statement where the branch does not exist."""

    def add(self, line) -> None:
        self.lines.append(self.indent + str(line))

    def let(self, expr, stem: str = "t") -> _E:
        """`expr` as a local (a constant or a name stays as it is)."""
        expr = _E.of(expr)
        if expr.value is not None or (expr.neg is None and expr.text.isidentifier()):
            return expr
        if expr.neg is not None and expr.neg.text is not None and expr.neg.text.isidentifier():
            return expr
        self._n += 1
        name = f"{stem}_{self._n}"
        self.add(f"{name} = {expr}")
        return _E(text=name)

    def vec(self, exprs, stem: str = "v") -> tuple[_E, _E, _E]:
        return tuple(self.let(e, stem) for e in exprs)

    def rot(self, w, c, s, v) -> tuple[_E, _E, _E]:
        """_rotator(w)(c, s, v) (or _rot) for the constant axis `w`."""
        k = [i for i in range(3) if abs(w[i]) == 1.0]
        v0, v1, v2 = v
        c, s = _E.of(c), _E.of(s)
        if k:
            s = s * w[k[0]]
            if k[0] == 0:
                out = (v0, v1 * c - v2 * s, v2 * c + v1 * s)
            elif k[0] == 1:
                out = (v0 * c + v2 * s, v1, v2 * c - v0 * s)
            else:
                out = (v0 * c - v1 * s, v1 * c + v0 * s, v2)
            return self.vec(out)
        w0, w1, w2 = _consts(w)
        kk = self.let((w0 * v0 + w1 * v1 + w2 * v2) * (1.0 - c), "k")
        return self.vec(
            (
                v0 * c + (w1 * v2 - w2 * v1) * s + w0 * kk,
                v1 * c + (w2 * v0 - w0 * v2) * s + w1 * kk,
                v2 * c + (w0 * v1 - w1 * v0) * s + w2 * kk,
            )
        )

    @staticmethod
    def angle(w, u, v) -> _E:
        """_angler(w)(u, v) (or _angle)."""
        k = [i for i in range(3) if abs(w[i]) == 1.0]
        if k:
            i = k[0]
            j, l = (i + 1) % 3, (i + 2) % 3
            det = w[i] * (u[j] * v[l] - u[l] * v[j])
            return _E(text=f"_atan2({det}, {u[j] * v[j] + u[l] * v[l]})")
        w0, w1, w2 = _consts(w)
        u0, u1, u2 = u
        v0, v1, v2 = v
        det = w0 * (u1 * v2 - u2 * v1) + w1 * (u2 * v0 - u0 * v2) + w2 * (u0 * v1 - u1 * v0)
        dot = (
            u0 * v0
            + u1 * v1
            + u2 * v2
            - (w0 * u0 + w1 * u1 + w2 * u2) * (w0 * v0 + w1 * v1 + w2 * v2)
        )
        return _E(text=f"_atan2({det}, {dot})")

    def mat(self, m, v) -> tuple[_E, _E, _E]:
        """_mat(m, v) for nine expressions `m`."""
        v0, v1, v2 = v
        return self.vec(
            tuple(m[3 * i] * v0 + m[3 * i + 1] * v1 + m[3 * i + 2] * v2 for i in range(3))
        )

    def toward(self, two: _TwoAxes, x, y, sb: str) -> tuple[_E, _E]:
        """_TwoAxes.toward inline, returning None where no pair exists: (ta, tb)."""
        a, b, n = _consts(two.a), _consts(two.b), _consts(two.n)
        c = _E(value=two.c)
        x0, x1, x2 = x
        y0, y1, y2 = y
        ay = self.let(a[0] * y0 + a[1] * y1 + a[2] * y2, "ay")
        bx = self.let(b[0] * x0 + b[1] * x1 + b[2] * x2, "bx")
        al = self.let((ay - c * bx) * two.inv, "al")
        be = self.let((bx - c * ay) * two.inv, "be")
        xx = self.let(x0 * x0 + x1 * x1 + x2 * x2, "xx")
        g2 = (xx - al * al - be * be - 2.0 * al * be * c) * two.inv_n2
        if g2.value is not None:
            g2v = g2.value
            if g2v < 0.0:
                g = None if g2v < -_SLACK * (1.0 + abs(al.value) + abs(be.value)) else 0.0
            else:
                g = math.sqrt(g2v)
            if g is None:
                raise ValueError("a constant subproblem without a solution")
            g = _E(value=g)
            gname = None
        else:
            g2 = self.let(g2, "g2")
            self.add(f"if {g2} < 0.0:")
            self.add(f"    if {g2} < -{_lit(_SLACK)} * (1.0 + abs({al}) + abs({be})):")
            self.add(f"        {self.fail}")
            self.add(f"    {g2} = 0.0")
            gname = self._fresh("g")
            self.add(f"{gname} = _sqrt({g2})")
        nx = n[0] * x0 + n[1] * x1 + n[2] * x2
        nbx = (
            n[0] * (b[1] * x2 - b[2] * x1)
            + n[1] * (b[2] * x0 - b[0] * x2)
            + n[2] * (b[0] * x1 - b[1] * x0)
        )
        side = self.let(_E(text=f"_cos({sb})") * nx + _E(text=f"_sin({sb})") * nbx, "side")
        if gname is None:
            gname = self._fresh("g")
            self.add(f"{gname} = {g}")
        self.add(f"if {side} < 0.0:")
        self.add(f"    {gname} = -{gname}")
        g = _E(text=gname)
        z = self.vec(
            (
                al * a[0] + be * b[0] + g * n[0],
                al * a[1] + be * b[1] + g * n[1],
                al * a[2] + be * b[2] + g * n[2],
            ),
            "z",
        )
        ta = self.let(self.angle(two.a, z, y), "ta")
        tb = self.let(self.angle(two.b, x, z), "tb")
        return ta, tb

    def _fresh(self, stem: str) -> str:
        self._n += 1
        return f"{stem}_{self._n}"


def _try_solve_source(ik: ShoulderWristIK, lower, upper, far: float) -> str:
    """The source of RedundantSolver.try_solve for the closed form `ik`, the joint limits
    and the reach test `far` [m] (see the section's comment)."""
    L = _lit
    src = _Source()
    add, let = src.add, src.let
    X = _E.of
    Rt = [[X(f"R{i}{j}") for j in range(3)] for i in range(3)]
    p = [X("p0"), X("p1"), X("p2")]
    # pose (ShoulderWristIK.pose)
    S, r7, m = (
        ik.S,
        ik.r[6],
        _consts(ik._RMinv[:3]) + _consts(ik._RMinv[3:6]) + _consts(ik._RMinv[6:]),
    )
    e = src.vec([S[i] - p[i] for i in range(3)], "e")
    g = src.vec([Rt[0][i] * e[0] + Rt[1][i] * e[1] + Rt[2][i] * e[2] for i in range(3)], "g")
    b, u1, u2 = _consts(ik._b7), _consts(ik._u1), _consts(ik._u2)
    a = src.vec([b[i] - g[i] for i in range(3)], "a")
    P = let(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + ik._up7_2, "P")
    Q = let(2.0 * (a[0] * u1[0] + a[1] * u1[1] + a[2] * u1[2]), "Q")
    R = let(-2.0 * (a[0] * u2[0] + a[1] * u2[1] + a[2] * u2[2]), "R")
    M_ = ik._RM
    f = src.vec(
        [
            M_[3 * i] * g[0] + M_[3 * i + 1] * g[1] + M_[3 * i + 2] * g[2] + ik._pM[i] - r7[i]
            for i in range(3)
        ],
        "f",
    )
    RG = src.vec(
        [
            Rt[i][0] * m[j] + Rt[i][1] * m[3 + j] + Rt[i][2] * m[6 + j]
            for i in range(3)
            for j in range(3)
        ],
        "rg",
    )
    # near (ShoulderWristIK.near), q7 the seed's clipped into its limits
    add(f"q7 = min(max(s6, {L(lower[6])}), {L(upper[6])})")
    add("c7 = _cos(q7)")
    add("s7 = _sin(q7)")
    c7, s7 = X("c7"), X("s7")
    src.fail = (
        f"return _decide(T, seed_array, seed, ({P}, {Q}, {R}, ({', '.join(map(str, f))}),"
        f" ({', '.join(map(str, RG))})), q7, None, _INF, None)"
    )
    add(f"cos4 = {(ik._C0 - 0.5 * (P + Q * c7 + R * s7)) / ik._rho}")
    add("if cos4 > 1.0 or cos4 < -1.0:")
    add(f"    if abs(cos4) > {L(1.0 + _SLACK)}:")
    add(f"        {src.fail}")
    add("    cos4 = 1.0 if cos4 > 0.0 else -1.0")
    add("a4 = _acos(cos4)")
    phi, pi, tau = L(ik._phi), L(_PI), L(_TWO_PI)
    add(f"q4 = {phi} + a4 if (s3 - {phi} + {pi}) % {tau} >= {pi} else {phi} - a4")
    add(f"q4 = (q4 + {pi}) % {tau} - {pi}")
    w = ik.w
    ev = src.rot(w[6], c7, s7, f)
    x = src.vec([ev[i] + ik._x_offset[i] for i in range(3)], "x")
    add("c4 = _cos(q4)")
    add("s4n = -_sin(q4)")
    c4, s4n = X("c4"), X("s4n")
    yv = src.rot(w[3], c4, s4n, _consts(ik._v4))
    y = src.vec([yv[i] + ik._y_offset[i] for i in range(3)], "y")
    q5, q6 = src.toward(ik._wrist, x, y, "s5")
    add(f"c5 = _cos({q5})")
    add(f"s5n = -_sin({q5})")
    add(f"c6 = _cos({q6})")
    add(f"s6n = -_sin({q6})")
    c5, s5n, c6, s6n = X("c5"), X("s5n"), X("c6"), X("s6n")
    axis3, across = ik._pair

    def down(v):
        v = src.rot(w[3], c4, s4n, _consts(v))
        v = src.rot(w[4], c5, s5n, v)
        v = src.rot(w[5], c6, s6n, v)
        return src.mat(RG, src.rot(w[6], c7, -s7, v))

    y3 = down(axis3)
    ya = down(across)
    q1, q2 = src.toward(ik._shoulder, _consts(axis3), y3, "s1")
    add(f"c1 = _cos({q1})")
    add(f"s1n = -_sin({q1})")
    add(f"c2 = _cos({q2})")
    add(f"s2n = -_sin({q2})")
    v = src.rot(w[0], X("c1"), X("s1n"), ya)
    v = src.rot(w[1], X("c2"), X("s2n"), v)
    q3 = let(src.angle(ik._axis3, _consts(across), v), "q3")
    # RedundantSolver._in_limits
    add("step = abs(q7 - s6)")
    for i, val in enumerate((q1, q2, q3, "q4", q5, q6)):
        lo, hi, s = L(lower[i]), L(upper[i]), f"s{i}"
        add(f"v = {val}")
        add(f"if v - {s} > {pi} or {s} - v > {pi}:")
        add(f"    v += {tau} * round(({s} - v) / {tau})")
        add(f"if v > {hi}:")
        add(f"    v -= {tau}")
        add(f"elif v < {lo}:")
        add(f"    v += {tau}")
        add(f"if v < {L(lower[i] - 1e-9)} or v > {L(upper[i] + 1e-9)}:")
        add(f"    {src.fail}")
        add(f"v{i} = {lo} if v < {lo} else {hi} if v > {hi} else v")
        add(f"d = v{i} - {s} if v{i} > {s} else {s} - v{i}")
        add("if d > step:")
        add("    step = d")
    pose = f"({P}, {Q}, {R}, ({', '.join(map(str, f))}), ({', '.join(map(str, RG))}))"
    head = string.Template(_TRY_HEAD).substitute(FAR=L(far))
    tail = string.Template(_TRY_TAIL).substitute(POSE=pose)
    return head + "\n".join(src.lines) + "\n" + tail


# the tail: the seed's pose error where the step is beyond STEP_SLACK, the answer verified
# by one Pinocchio FK; the other cases (a nearby seed whose answer is farther than
# STEP_SLACK + STEP_GAIN e, a miss) go on to RedundantSolver._decide with what is known
_TRY_TAIL = """\
    data = _CHAIN.data
    e = None
    if step > _STEP_SLACK:
        _forward_kinematics(_MODEL, data, seed_array)
        h = _frame_placement(_MODEL, data, _FRAME_ID).homogeneous
        e = _dist(h.ravel().tolist(), flat)
        if e < _NEAR and step > _STEP_SLACK + _STEP_GAIN * e:
            row = [v0, v1, v2, v3, v4, v5, q7]
            return _decide(T, seed_array, seed, $POSE, q7, row, step, e)
    q = _np_array([v0, v1, v2, v3, v4, v5, q7])
    _forward_kinematics(_MODEL, data, q)
    h = _frame_placement(_MODEL, data, _FRAME_ID).homogeneous
    if _dist(h.ravel().tolist(), flat) <= _POSITION_TOLERANCE:
        return q
    return _decide(T, seed_array, seed, $POSE, q7, [v0, v1, v2, v3, v4, v5, q7], step, e)
"""
