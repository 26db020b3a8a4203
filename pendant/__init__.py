"""pendant: a teach pendant for industrial robots that runs in the browser.

The headless core (kinematics, motion, programs) never imports viser; ``pendant.web`` does.
"""

from .errors import (
    InvalidInputError,
    PendantError,
    RobotLoadError,
    UnknownFrameError,
    UnreachableError,
)
from .catalog import available_robots
from .robot import Robot, Singularity

__all__ = [
    "InvalidInputError",
    "PendantError",
    "Robot",
    "RobotLoadError",
    "Singularity",
    "UnknownFrameError",
    "UnreachableError",
    "available_robots",
]

__version__ = "0.1.0"
