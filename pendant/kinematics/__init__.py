"""Kinematics of fixed-base serial robots on Pinocchio: the immutable robot model, the tool
as a value, inverse kinematics (closed forms and numeric), loading robots by name or URDF.

Layers inside, each importing only those below it: ``checks``, ``tool``, ``joints`` (values)
< ``catalog``, ``urdf`` (files) < ``chain`` (the Pinocchio model of one TCP), ``serial``
(the same without Pinocchio, for closed-form arms) < ``singularity``, ``differential`` <
``ik`` < ``loading`` < ``model``. Importing this package does not import Pinocchio: a
closed-form arm is loaded without it, and its Pinocchio model is built on first use of
what needs it (Newton, collision geometry); every other robot is loaded on Pinocchio.
"""

from __future__ import annotations

from .catalog import available_robots, resolve_robot
from .checks import check_transform
from .ik import IK_TOLERANCE, IkPathResult, IkSolver
from .joints import Joints
from .model import Robot
from .singularity import Singularity
from .tool import Tool

__all__ = [
    "IK_TOLERANCE",
    "IkPathResult",
    "IkSolver",
    "Joints",
    "Robot",
    "Singularity",
    "Tool",
    "available_robots",
    "check_transform",
    "resolve_robot",
]
