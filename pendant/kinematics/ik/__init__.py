"""Inverse kinematics: one solver interface (:class:`IkSolver`), the closed forms of the UR
and spherical-wrist families, and a numeric solver for every other arm."""

from __future__ import annotations

from ..chain import Chain
from ..joints import Joints
from .analytic import ClosedFormSolver
from .base import IK_TOLERANCE, IkPathResult, IkSolver
from .closed_form import ClosedFormIK, recognise
from .numeric import NumericSolver
from .redundant import RedundantSolver, ShoulderWristIK, recognise_redundant

__all__ = [
    "IK_TOLERANCE",
    "ClosedFormIK",
    "ClosedFormSolver",
    "IkPathResult",
    "IkSolver",
    "NumericSolver",
    "RedundantSolver",
    "ShoulderWristIK",
    "make_solver",
    "recognise",
    "recognise_redundant",
]


def make_solver(chain: Chain, joints: Joints, task_rows: tuple[int, ...]) -> IkSolver:
    """The best solver for the TCP of `chain`: a closed form when the arm's geometry is
    recognised (and verified against Pinocchio): a 6R family, or a 7R arm with a spherical
    shoulder and axes 5, 6 meeting (joint 7 the free parameter); the numeric solver
    otherwise."""
    numeric = NumericSolver(chain, joints, task_rows)
    closed_form = recognise(chain.model, chain.frame_id)
    if closed_form is not None:
        return ClosedFormSolver(closed_form, joints, numeric)
    redundant = recognise_redundant(chain.model, chain.frame_id)
    return numeric if redundant is None else RedundantSolver(redundant, joints, numeric)
