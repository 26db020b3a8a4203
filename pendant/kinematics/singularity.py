"""How close a configuration is to a singular one (det J = 0, the chapter's section 3.2),
and which classic singularity of a six-axis arm it is near."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Singularity", "measure_singularity", "six_axis_measures", "SIX_AXIS_KINDS"]

SIX_AXIS_KINDS = ("wrist", "elbow", "shoulder")
"""The classic singularities of an industrial six-axis arm, as :attr:`Singularity.kind`."""


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Singularity:
    """How close a configuration is to a singular one (det J = 0), over the task directions.

    The singular values are those of the task Jacobian (the rows of J the robot can control:
    all six for six or more axes, the position rows it moves for fewer), linear rows in [m/s]
    and angular rows in [rad/s] per unit joint rate.
    """

    sigma_min: float
    """Smallest singular value of the task Jacobian; 0 at a singularity."""
    manipulability: float
    """Yoshikawa's measure sqrt(det(J J^T)), the product of the singular values (|det J| when
    J is square)."""
    condition: float
    """sigma_max / sigma_min (inf at a singularity)."""
    kind: str
    """Six-axis arms: 'wrist', 'elbow' or 'shoulder' (the nearest of the three classic
    singularities). Other robots: the Cartesian direction that is lost, e.g.
    'along (+1.00, +0.00, +0.00)'."""
    lost_direction: np.ndarray
    """(6,) unit twist direction (vx vy vz wx wy wz) in the base frame in which the TCP can
    move least: the left singular vector of sigma_min, zero in uncontrolled rows."""
    singular_values: np.ndarray
    """(m,) all singular values, largest first."""
    measures: dict[str, float] = field(default_factory=dict)
    """Six-axis arms: the geometric distance to each classic singularity (0 = singular):
    'wrist' = sin of the angle between axes 4 and 6, 'elbow' = sin of the angle between the
    upper arm and the shoulder-to-wrist line, 'shoulder' = distance of the wrist point from the
    plane of axes 1 and 2 over the arm's reach."""


def measure_singularity(
    J6: np.ndarray, task_rows: tuple[int, ...], measures: dict[str, float]
) -> Singularity:
    """The :class:`Singularity` of a (6, n) Jacobian over its `task_rows`, named by the
    six-axis `measures` when there are any (else by the lost Cartesian direction)."""
    J = J6[list(task_rows)]
    U, s, _ = np.linalg.svd(J)
    m = len(task_rows)
    s_full = np.zeros(m)
    s_full[: len(s)] = s  # fewer joints than rows: the missing singular values are zero
    sigma_min = float(s_full[-1])
    lost = np.zeros(6)
    lost[list(task_rows)] = U[:, m - 1]
    # a sign convention so that the direction is stable between calls
    k = int(np.argmax(np.abs(lost)))
    if lost[k] < 0:
        lost = -lost
    if measures:
        kind = min(measures, key=measures.get)
    else:
        lin, ang = np.linalg.norm(lost[:3]), np.linalg.norm(lost[3:])
        vec = lost[:3] if lin >= ang else lost[3:]
        vec = vec / max(np.linalg.norm(vec), 1e-300)
        kind = ("along" if lin >= ang else "about") + " ({:+.2f}, {:+.2f}, {:+.2f})".format(*vec)
    return Singularity(
        sigma_min=sigma_min,
        manipulability=float(np.prod(s_full)),
        condition=float(s_full[0] / sigma_min) if sigma_min > 0 else math.inf,
        kind=kind,
        lost_direction=_readonly(lost),
        singular_values=_readonly(s_full),
        measures=measures,
    )


def six_axis_measures(axes: list[np.ndarray], points: list[np.ndarray]) -> dict[str, float]:
    """Distances to the wrist, elbow and shoulder singularities of a six-axis arm from its
    joint axes (base frame) and joint origins [m] (see :attr:`Singularity.measures`)."""
    z = [a / np.linalg.norm(a) for a in axes]
    wrist = float(np.linalg.norm(np.cross(z[3], z[5])))
    # wrist point W: where axis 4 (or, with axis 4 parallel to 2, its trace in the arm plane)
    # meets the wrist
    if np.linalg.norm(np.cross(z[3], z[1])) < 1e-6:
        w_elbow = points[3]
    else:
        w_elbow = _closest_point(points[3], z[3], points[4], z[4])
    n2 = z[1]

    def planar(v):
        return v - (v @ n2) * n2

    a, b = planar(points[2] - points[1]), planar(w_elbow - points[2])
    elbow = float(abs(np.cross(a, b) @ n2) / max(np.linalg.norm(a) * np.linalg.norm(b), 1e-12))
    p56 = _closest_point(points[4], z[4], points[5], z[5])
    n12 = np.cross(z[0], z[1])
    reach = np.linalg.norm(a) + np.linalg.norm(b) + 1e-9
    if np.linalg.norm(n12) < 1e-9:
        shoulder = 1.0
    else:
        shoulder = float(abs((p56 - points[0]) @ (n12 / np.linalg.norm(n12))) / reach)
    return {"wrist": wrist, "elbow": elbow, "shoulder": shoulder}


def _closest_point(p1, d1, p2, d2) -> np.ndarray:
    """Midpoint of the common perpendicular of two lines (p + t d); p1 when parallel."""
    n = np.cross(d1, d2)
    nn = float(n @ n)
    if nn < 1e-12:
        return p1
    r = p2 - p1
    t1 = float(np.cross(r, d2) @ n) / nn
    t2 = float(np.cross(r, d1) @ n) / nn
    return 0.5 * ((p1 + t1 * d1) + (p2 + t2 * d2))
