"""Motion commands as time-parameterised joint trajectories: synchronized PTP, LIN and CIRC,
checked along the path. Typed against :class:`Kinematics`, the few things motion needs from
a robot model. Headless: nothing here imports viser."""

from ..errors import CircleDegenerateError
from .cartesian import ArcPath, LinePath, circle_through, plan_circ, plan_lin
from .profile import Trapezoid
from .protocol import Kinematics
from .ptp import plan_ptp, ptp_profile
from .trajectory import DEFAULT_DT, MotionOptions, Trajectory

__all__ = [
    "ArcPath",
    "CircleDegenerateError",
    "DEFAULT_DT",
    "Kinematics",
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
