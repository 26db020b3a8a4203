"""The chapter's worked example (figure 3.6): the planar RR arm (l1 = l2 = 1 m) moves its TCP
at constant speed along A(2, 0) -> B(eps, 0) -> C(0, eps) -> D(0, 2), starting and ending a
little inside the stretched pose. Its joint rates (eq. 3.15, figure 3.7) grow without bound
near A and D (stretched, theta2 = 0) and near B and C (folded, theta2 = pi).

``python -m pendant.textbook fig37.png`` draws figure 3.7.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from .kinematics import Robot
from .motion import MotionOptions, Trajectory, plan_lin

__all__ = ["abcd_points", "abcd_trajectory", "rr_joint_rates_eq_3_15"]


def abcd_points(eps: float = 0.01, inside: float = 0.0002) -> np.ndarray:
    """A, B, C, D [m]: A = (2 - inside, 0), B = (eps, 0), C = (0, eps), D = (0, 2 - inside)."""
    return np.array(
        [[2 - inside, 0.0, 0.0], [eps, 0.0, 0.0], [0.0, eps, 0.0], [0.0, 2 - inside, 0.0]]
    )


def rr_joint_rates_eq_3_15(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Joint rates of the RR arm (l1 = l2 = 1) for TCP velocity v = (vx, vy), from the
    inverse of eq. 3.13 derived afresh (the chapter's eq. 3.15 without its sign error in
    theta2_dot)."""
    t1, t2 = q[..., 0], q[..., 1]
    s2 = np.sin(t2)
    vx, vy = v[..., 0], v[..., 1]
    t1d = (np.cos(t1 + t2) * vx + np.sin(t1 + t2) * vy) / s2
    t2d = -((np.cos(t1) + np.cos(t1 + t2)) * vx + (np.sin(t1) + np.sin(t1 + t2)) * vy) / s2
    return np.stack([t1d, t2d], axis=-1)


def abcd_trajectory(
    robot: Robot | None = None,
    *,
    speed: float = 0.1,
    acceleration: float = 2.0,
    eps: float = 0.01,
    inside: float = 0.0002,
    options: MotionOptions | None = None,
) -> Trajectory:
    """The A -> B -> C -> D motion as three LIN segments at constant `speed` [m/s]
    (trapezoidal with a short ramp of `acceleration` [m/s^2] at each corner)."""
    robot = robot or Robot.load("rr_planar")
    opt = options or MotionOptions()
    pts = abcd_points(eps, inside)
    # start at A, elbow bent positively (theta2 > 0)
    T = np.eye(4)
    T[:3, 3] = pts[0]
    cos2 = (pts[0] @ pts[0] - 2.0) / 2.0
    q = robot.ik(T, [0.0, math.acos(cos2)])
    parts = []
    for k, p in enumerate(pts[1:], start=1):
        T = np.eye(4)
        T[:3, 3] = p
        seg = plan_lin(robot, q, T, speed=speed, acceleration=acceleration, options=opt)
        parts.append(seg.with_line(k))
        q = seg.q[-1]
    return Trajectory.concatenate(parts)


def main(argv: list[str] | None = None) -> int:
    from .plots import plot_trajectory

    argv = sys.argv[1:] if argv is None else argv
    out = argv[0] if argv else "fig37.png"
    robot = Robot.load("rr_planar")
    traj = abcd_trajectory(robot)
    plot_trajectory(
        robot,
        traj,
        out,
        title="Figure 3.7: joint rates along A-B-C-D "
        "(rr_planar, 0.1 m/s); shaded: near a singularity",
    )
    for f in traj.findings:
        print(
            f"t={f.time if f.time is not None else 0:.3f}s line {f.line}: {f.severity}: "
            f"{f.code}: {f.message}"
        )
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
