"""pendant: a teach pendant for industrial robots that runs in the browser.

The headless core (kinematics, motion, programs) never imports viser; ``pendant.web`` does.
"""

from .catalog import available_robots
from .checking import ProgramReport, check_program, check_programs
from .errors import (
    InvalidInputError,
    PendantError,
    RobotLoadError,
    UnknownFrameError,
    UnreachableError,
)
from .findings import CODES, Finding
from .interpreter import Event, Interpreter, ProgramPlan, plan_program
from .motion import (
    CircleDegenerateError,
    MotionOptions,
    Trajectory,
    plan_circ,
    plan_lin,
    plan_ptp,
)
from .program import Program, load_program, parse_program, save_text_atomic
from .robot import Robot, Singularity

__all__ = [
    "CODES",
    "CircleDegenerateError",
    "Event",
    "Finding",
    "Interpreter",
    "InvalidInputError",
    "MotionOptions",
    "PendantError",
    "Program",
    "ProgramPlan",
    "ProgramReport",
    "Robot",
    "RobotLoadError",
    "Singularity",
    "Trajectory",
    "UnknownFrameError",
    "UnreachableError",
    "available_robots",
    "check_program",
    "check_programs",
    "load_program",
    "parse_program",
    "plan_circ",
    "plan_lin",
    "plan_ptp",
    "plan_program",
    "save_text_atomic",
]

__version__ = "0.1.0"
