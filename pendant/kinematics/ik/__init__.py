"""Inverse kinematics: one solver interface (:class:`IkSolver`), the closed forms of the UR
and spherical-wrist families, and a numeric solver for every other arm."""

from __future__ import annotations

from ..chain import Chain
from ..joints import Joints
from .analytic import ClosedFormSolver
from .base import IK_TOLERANCE, IkPathResult, IkSolver
from .closed_form import ClosedFormIK, recognise
from .numeric import NumericSolver

__all__ = [
    "IK_TOLERANCE",
    "ClosedFormIK",
    "ClosedFormSolver",
    "IkPathResult",
    "IkSolver",
    "NumericSolver",
    "make_solver",
    "recognise",
]


def make_solver(chain: Chain, joints: Joints, task_rows: tuple[int, ...]) -> IkSolver:
    """The best solver for the TCP of `chain`: a closed form when the arm's geometry is
    recognised (and verified against Pinocchio), the numeric solver otherwise."""
    numeric = NumericSolver(chain, joints, task_rows)
    closed_form = recognise(chain.model, chain.frame_id)
    return numeric if closed_form is None else ClosedFormSolver(closed_form, joints, numeric)
