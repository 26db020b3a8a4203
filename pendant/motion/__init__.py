"""Motion commands as time-parameterised joint trajectories: synchronized PTP, LIN and CIRC,
checked along the path. Headless: nothing here imports viser."""

from .cartesian import ArcPath, CircleDegenerateError, LinePath, circle_through, plan_circ, plan_lin
from .profile import Trapezoid
from .ptp import plan_ptp, ptp_profile
from .trajectory import DEFAULT_DT, MotionOptions, Trajectory

__all__ = [
    "ArcPath",
    "CircleDegenerateError",
    "DEFAULT_DT",
    "LinePath",
    "MotionOptions",
    "Trajectory",
    "Trapezoid",
    "circle_through",
    "plan_circ",
    "plan_lin",
    "plan_ptp",
    "ptp_profile",
]
