"""Arm configurations of six-axis arms: which of the (up to 8) inverse-kinematics branches
a joint vector is on, named as a program writes it (``config=front-up-noflip``,
``turn=j4+j6-``), and the controllers' own codes of it (KUKA's Status and Turn, ABB's
confdata).

The words are geometric, computed from the joints by :func:`configuration_of` for arms with
a closed-form solver (spherical-wrist arms such as ``irb120`` and ``kr6_r900``, and the
Universal Robots family); pendant names no configuration of other robots (Panda, SCARA,
...). Axis values are the controller's: ``axis_sign * q [deg] + axis_offset_deg`` of the
robot.toml ``[controller]`` (identity without one). With W the wrist point (the meeting
point of axes 4, 5 and 6; on a UR, of axes 5 and 6), A and B points on axes 2 and 3, f the
arm's forward direction (perpendicular to axes 1 and 2, towards where the wrist is at the
URDF's zero pose) and u the base's up direction along axis 1:

- shoulder ``back`` when W lies behind axis 1: ``f . (W - axis 1) < 0``; else ``front``
  (KUKA S bit 0, ABB cfx bit value 4). On a UR, whose shoulder is offset along axis 2, the
  same test on the meeting point of axes 5 and 6 separates its two solutions of axis 1.
- elbow ``down`` when W (UR: axis 4) lies on the elbow-down side of the line from A to B:
  ``((B - A) x (W - A)) . (f x u) > 0``, seen from the side with f to the right and u up;
  else ``up``. It depends on axis 3 alone: ``up`` is KUKA's A3 >= phi (S bit 1), ``down``
  ABB's cfx bit value 2.
- wrist ``flip`` when axis 5 is negative (``sin(axis 5) < 0``: the same within +-180 deg;
  on a UR, whose axis 5 turns +-360 deg, the sign of the axis itself is ``turn=j5``); else
  ``noflip`` (ABB cfx bit value 1; KUKA S bit 2 is A5 <= 0: the two differ at A5 = 0
  exactly, the wrist singularity).
- turn ``j<i>+`` when axis i >= 0, ``j<i>-`` when < 0 (KUKA T bit i-1, ABB cf1/cf4/cf6 < 0).
"""

from __future__ import annotations

import math

import numpy as np

from ..arm_configuration import (
    ELBOWS,
    SHOULDERS,
    WRISTS,
    Configuration,
    ConfigurationTextError,
    format_turns,
    parse_configuration,
    parse_turns,
)
from ..units import from_deg_mm, to_deg_mm

__all__ = [
    "SHOULDERS",
    "ELBOWS",
    "WRISTS",
    "Configuration",
    "ConfigurationTextError",
    "parse_configuration",
    "parse_turns",
    "format_turns",
    "names_configurations",
    "turning_joints",
    "controller_axes",
    "joints_from_controller",
    "configuration_of",
    "solutions_by_configuration",
    "solve_configuration",
    "configurations_reaching",
    "kuka_status_turn",
    "kuka_a3_phi",
    "abb_confdata",
    "configuration_from_kuka",
    "configuration_from_abb",
]

_TAU = 2.0 * math.pi
_FAMILIES = ("spherical-wrist", "ur")


def names_configurations(robot) -> bool:
    """True when pendant names the configurations of `robot`: a six-axis arm whose closed
    form it recognised (spherical wrist, or the UR family)."""
    return robot.dof == 6 and robot.closed_form_family in _FAMILIES


def turning_joints(robot) -> list[int]:
    """The joints (0-based) whose range exceeds 360 deg: where a turn sign (``turn=``)
    chooses between two values of one pose; the branch fixes the others."""
    span = np.asarray(robot.upper_limits) - np.asarray(robot.lower_limits)
    return [i for i in range(robot.dof) if robot.revolute[i] and span[i] > _TAU + 1e-9]


def controller_axes(robot, q) -> np.ndarray:
    """The controller's axis values [deg, or mm for a prismatic joint] of the URDF joints
    `q` [rad or m]: ``axis_sign * q + axis_offset_deg`` of the robot.toml's ``[controller]``
    (identity without one). The one place the exporters and importers convert axes."""
    values = to_deg_mm(np.asarray(q, dtype=float), robot.revolute)
    ctrl = robot.controller
    if ctrl is None:
        return values
    return np.asarray(ctrl.axis_sign, dtype=float) * values + np.asarray(ctrl.axis_offset_deg)


def joints_from_controller(robot, axes) -> np.ndarray:
    """The URDF joints [rad or m] of the controller's axis values `axes` [deg or mm]: the
    inverse of :func:`controller_axes`."""
    axes = np.asarray(axes, dtype=float)
    ctrl = robot.controller
    if ctrl is not None:
        axes = (axes - np.asarray(ctrl.axis_offset_deg)) * np.asarray(ctrl.axis_sign, dtype=float)
    return from_deg_mm(axes, robot.revolute)


def _closest_point(p1, d1, p2, d2) -> np.ndarray:
    """The point of line 1 nearest line 2 (their meeting point when they meet)."""
    w = p1 - p2
    b = float(d1 @ d2)
    den = 1.0 - b * b
    if den < 1e-12:
        return p1
    s = (b * float(d2 @ w) - float(d1 @ w)) / den
    return p1 + s * d1


class _Geometry:
    """Points and directions of one joint vector, in the base frame [m]."""

    def __init__(self, robot, q):
        axes, pts = robot.joint_axes(q)
        self.axes, self.points = axes, pts
        self.ur = robot.closed_form_family == "ur"
        if self.ur:
            self.wrist = _closest_point(pts[4], axes[4], pts[5], axes[5])
            self.elbow_target = pts[3]  # a point on axis 4
        else:
            self.wrist = _closest_point(pts[3], axes[3], pts[4], axes[4])
            self.elbow_target = self.wrist
        self.up = axes[0] if axes[0][2] >= 0 else -axes[0]
        f = np.cross(axes[1], axes[0])
        self.forward = f / max(float(np.linalg.norm(f)), 1e-300)

    def reach(self) -> float:
        """f . (W - axis 1) [m] (without the forward sign)."""
        return float(self.forward @ (self.wrist - self.points[0]))


def _forward_sign(robot) -> float:
    """+1 or -1: the sign making f point where the wrist is at the URDF's zero pose."""
    g = _Geometry(robot, np.zeros(robot.dof))
    return -1.0 if g.reach() < 0 else 1.0


def _shoulder_elbow(robot, q) -> tuple[float, float, _Geometry]:
    """(shoulder value: < 0 is back, elbow value: > 0 is down, geometry) of `q`."""
    g = _Geometry(robot, q)
    s = _forward_sign(robot)
    g.forward = s * g.forward
    shoulder = g.reach()
    A, B = g.points[1], g.points[2]
    n = np.cross(g.forward, g.up)
    elbow = float(np.cross(B - A, g.elbow_target - A) @ n)
    return shoulder, elbow, g


def configuration_of(robot, q) -> Configuration | None:
    """The configuration of the joints `q` [rad], every joint's turn stated; None for a
    robot whose configurations pendant does not name (:func:`names_configurations`)."""
    if not names_configurations(robot):
        return None
    q = robot.check_q(q)
    shoulder, elbow, _ = _shoulder_elbow(robot, q)
    a = controller_axes(robot, q)
    return Configuration(
        "back" if shoulder < 0 else "front",
        "down" if elbow > 0 else "up",
        "flip" if math.sin(math.radians(a[4])) < 0 else "noflip",
        tuple(-1 if v < 0 else 1 for v in a),
    )


_EDGE = 1e-9  # [m, -]: a joint vector this close to a boundary is on both of its sides


def _on_branch(robot, configuration: Configuration, q) -> bool:
    """Whether `q` is on `configuration`'s branch: as :meth:`Configuration.admits` of its
    configuration, but on a boundary (a singularity, where two branches meet and their
    joints coincide) either word fits."""
    c = configuration_of(robot, q)
    if configuration.admits(c):
        return True
    shoulder, elbow, _ = _shoulder_elbow(robot, q)
    s5 = math.sin(math.radians(controller_axes(robot, q)[4]))
    edges = (abs(shoulder) <= _EDGE, abs(elbow) <= _EDGE, abs(s5) <= _EDGE)
    words = [
        configuration.shoulder if edges[0] else c.shoulder,
        configuration.elbow if edges[1] else c.elbow,
        configuration.wrist if edges[2] else c.wrist,
    ]
    return configuration.admits(Configuration(*words, c.turns))


def _rows(robot, T) -> list[np.ndarray]:
    """The closed form's finite branches of the pose `T` (wrapped to (-pi, pi])."""
    rows = robot.solver.closed_form.solutions(np.asarray(T, dtype=float))
    return [r for r in rows if np.all(np.isfinite(r))]


def _shifted(robot, row, seed, turns) -> np.ndarray | None:
    """`row` with each joint moved by whole turns into its limits, nearest `seed`, with the
    axis signs `turns` where stated; None when some joint cannot be."""
    lo, hi = robot.lower_limits, robot.upper_limits
    ctrl = robot.controller
    sign = ctrl.axis_sign if ctrl else (1,) * len(row)
    off = ctrl.axis_offset_deg if ctrl else (0.0,) * len(row)
    out = np.empty(len(row))
    for i, v in enumerate(row):
        k_lo = math.ceil((lo[i] - 1e-9 - v) / _TAU)
        k_hi = math.floor((hi[i] + 1e-9 - v) / _TAU)
        want = turns[i] if i < len(turns) else None
        best = None
        for k in range(k_lo, k_hi + 1):
            x = min(max(v + _TAU * k, lo[i]), hi[i])
            if want is not None:
                a = sign[i] * math.degrees(x) + off[i]
                if (a < 0) != (want < 0):
                    continue
            if best is None or abs(x - seed[i]) < abs(best - seed[i]):
                best = x
        if best is None:
            return None
        out[i] = best
    return out


def _verified(robot, q, T) -> bool:
    return bool(robot.solver.numeric.verified(q, T))


def solutions_by_configuration(robot, T, seed=None) -> dict[str, np.ndarray]:
    """Every IK branch of the pose `T` (4x4 ``T_base_tcp`` [m]) within the joint limits,
    keyed by its configuration text (``front-up-noflip``): each branch's joints [rad],
    whole turns nearest `seed` (default the robot's home). Empty for a robot whose
    configurations pendant does not name, or a pose out of reach. Where two branches have
    the same words (at a singularity, where they meet) the one nearer `seed` is kept."""
    if not names_configurations(robot):
        return {}
    seed = robot.home if seed is None else np.asarray(seed, dtype=float)
    out: dict[str, np.ndarray] = {}
    for row in _rows(robot, T):
        q = _shifted(robot, row, seed, ())
        if q is None or not _verified(robot, q, T):
            continue
        key = configuration_of(robot, q).text
        if key not in out or _dist(q, seed) < _dist(out[key], seed):
            out[key] = q
    return dict(sorted(out.items()))


def _dist(q, seed) -> float:
    return float(np.sum((np.asarray(q) - seed) ** 2))


def solve_configuration(robot, T, configuration: Configuration, seed=None) -> np.ndarray | None:
    """The joints [rad] reaching the pose `T` on `configuration`'s branch with its stated
    turns, within the limits, other joints' turns nearest `seed` (default home); None when
    that configuration does not reach `T` (or pendant names no configurations of `robot`)."""
    if not names_configurations(robot):
        return None
    seed = robot.home if seed is None else np.asarray(seed, dtype=float)
    best = None
    for row in _rows(robot, T):
        q = _shifted(robot, row, seed, configuration.turns)
        if q is None or not _on_branch(robot, configuration, q):
            continue
        if not _verified(robot, q, T):
            continue
        if best is None or _dist(q, seed) < _dist(best, seed):
            best = q
    return best


def configurations_reaching(robot, T, configuration: Configuration | None = None) -> list[str]:
    """The configurations that reach `T` within the limits, as text (``front-up-noflip``,
    with `` turn=...`` where `configuration` states turns: each branch with those turns if
    it reaches with them, else without)."""
    out = []
    for text, q in solutions_by_configuration(robot, T).items():
        if configuration is not None and configuration.turns:
            wanted = parse_configuration(text).with_turns(configuration.turns)
            if solve_configuration(robot, T, wanted, q) is not None:
                out.append(str(wanted).removeprefix("config="))
                continue
        out.append(text)
    return out


# ------------------------------------------------------------------------ controllers
def kuka_a3_phi(robot) -> float:
    """phi [deg, controller A3]: the A3 at which the wrist point lies on the line through
    the A2 and A3 axes, the arm stretched (KUKA's Status bit 1 is A3 >= phi)."""
    q = np.array(robot.home, dtype=float)
    g = _Geometry(robot, q)
    axis = g.axes[2]
    p2, p3 = g.points[1], g.points[2]
    u, w = p3 - p2, g.elbow_target - p3
    u, w = u - (u @ axis) * axis, w - (w @ axis) * axis  # in the arm's plane
    delta = math.atan2(float(np.cross(u, w) @ axis), float(u @ w))
    phi_q = q[2] - delta
    return float(controller_axes(robot, np.r_[q[:2], phi_q, q[3:]])[2])


def kuka_status_turn(robot, q, phi: float | None = None) -> tuple[int, int]:
    """KUKA's (S, T) of the joints `q` [rad] (system software manual, "Status" / "Turn"):
    S bit 0 = the wrist point behind axis 1 (shoulder ``back``), bit 1 = A3 >= phi
    (:func:`kuka_a3_phi`; elbow ``up``), bit 2 = A5 <= 0 (wrist ``flip``, and A5 = 0);
    T bit i-1 = Ai < 0, of the axis values rounded to 1e-6 deg as E6POS/E6AXIS are written
    (a taught 0 deg that the solver returns as -1e-15 deg is 0, as the controller reads it).
    `phi` may be given to save computing it per call."""
    q = robot.check_q(q)
    a = np.round(controller_axes(robot, q), 6)
    phi = kuka_a3_phi(robot) if phi is None else phi
    shoulder, _, _ = _shoulder_elbow(robot, q)
    s = int(shoulder < 0) | (int(a[2] >= phi) << 1) | (int(a[4] <= 0) << 2)
    t = sum(1 << i for i in range(6) if a[i] < 0)
    return int(s), int(t)


def abb_confdata(robot, q) -> tuple[int, int, int, int]:
    """ABB's ``[cf1, cf4, cf6, cfx]`` of the joints `q` [rad]: cf1/cf4/cf6 = floor(axis /
    90 deg) of axes 1, 4, 6 (axis values rounded to 1e-6 deg as jointtargets are written:
    -1e-12 deg of solver noise is 0), cfx = 4 * back + 2 * down + flip (axis 5 < 0)."""
    q = robot.check_q(q)
    a = controller_axes(robot, q)
    deg = np.round(a, 6)
    cf1, cf4, cf6 = (math.floor(deg[i] / 90.0) for i in (0, 3, 5))
    shoulder, elbow, _ = _shoulder_elbow(robot, q)
    return cf1, cf4, cf6, 4 * int(shoulder < 0) + 2 * int(elbow > 0) + int(a[4] < 0)


def configuration_from_kuka(s: int, t: int, *, joints: tuple[int, ...] = (1, 2, 3, 4, 5, 6)):
    """The configuration of KUKA's Status `s` and Turn `t` (the inverse of
    :func:`kuka_status_turn`, for reading KRL): the branch from S, the turns of `joints`
    (1-based) from T.

    Raises:
        ValueError: S not in 0..7 or T not in 0..63.
    """
    if not (0 <= s <= 7 and 0 <= t <= 63):
        raise ValueError(f"KUKA S is 0..7 and T 0..63, got S {s}, T {t}")
    turns = [None] * max(joints, default=0)
    for j in joints:
        turns[j - 1] = -1 if t & (1 << (j - 1)) else 1
    return Configuration(
        "back" if s & 1 else "front",
        "up" if s & 2 else "down",
        "flip" if s & 4 else "noflip",
        tuple(turns),
    )


def configuration_from_abb(cf1: int, cf4: int, cf6: int, cfx: int) -> Configuration:
    """The configuration of ABB's confdata (the inverse of :func:`abb_confdata`, for reading
    RAPID): the branch from cfx, the turns of axes 1, 4 and 6 from the signs of cf1, cf4,
    cf6 (a quadrant < 0 is a negative axis).

    Raises:
        ValueError: cfx not in 0..7.
    """
    if not 0 <= cfx <= 7:
        raise ValueError(f"ABB cfx is 0..7, got {cfx}")
    sign = [-1 if c < 0 else 1 for c in (cf1, cf4, cf6)]
    return Configuration(
        "back" if cfx & 4 else "front",
        "down" if cfx & 2 else "up",
        "flip" if cfx & 1 else "noflip",
        (sign[0], None, None, sign[1], None, sign[2]),
    )
