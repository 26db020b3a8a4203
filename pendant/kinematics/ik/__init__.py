"""Inverse kinematics: one solver interface (:class:`IkSolver`), the closed forms of the UR
and spherical-wrist families and of 7R arms with a spherical shoulder (the Panda), and a
numeric solver for every other arm.

Nothing here imports Pinocchio until a solver needs it: an arm loaded without it (a
:class:`~pendant.kinematics.serial.SerialChain`) gets its closed form recognised from its
screws and a numeric solver that builds the Pinocchio chain on first use."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..joints import Joints
from .analytic import ClosedFormSolver
from .base import IK_TOLERANCE, IkPathResult, IkSolver
from .closed_form import ClosedFormIK, recognise, recognise_screws
from .deferred import DeferredNumericSolver

if TYPE_CHECKING:
    from ..chain import Chain
    from ..serial import SerialChain
    from .numeric import NumericSolver
    from .redundant import RedundantSolver, ShoulderWristIK, recognise_redundant

__all__ = [
    "IK_TOLERANCE",
    "ClosedFormIK",
    "ClosedFormSolver",
    "DeferredNumericSolver",
    "IkPathResult",
    "IkSolver",
    "NumericSolver",
    "RedundantSolver",
    "ShoulderWristIK",
    "make_solver",
    "recognise",
    "recognise_redundant",
    "recognise_screws",
]


def __getattr__(name: str) -> Any:
    if name == "NumericSolver":  # imports Pinocchio: only when asked for
        from .numeric import NumericSolver

        return NumericSolver
    if name in ("RedundantSolver", "ShoulderWristIK", "recognise_redundant"):  # the same
        from . import redundant

        return getattr(redundant, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def make_solver(chain: Chain | SerialChain, joints: Joints, task_rows: tuple[int, ...]) -> IkSolver:
    """The best solver for the TCP of `chain`: a closed form when the arm's geometry is
    recognised (and verified against an independent forward kinematics: Pinocchio's, or
    without Pinocchio the URDF's chain of transforms): a 6R family, or a 7R arm with a
    spherical shoulder and axes 5, 6 meeting (joint 7 the free parameter); the numeric solver
    otherwise."""
    serial = getattr(chain, "serial", None)
    if serial is not None:
        numeric = DeferredNumericSolver(chain, joints, task_rows)
        closed_form = None
        if chain.dof == 6 and chain.tcp_joint == 6:
            closed_form = recognise_screws(
                serial.axes0, serial.points0, chain.M0, chain.reference, chain.frame_id
            )
        return numeric if closed_form is None else ClosedFormSolver(closed_form, joints, numeric)
    from .numeric import NumericSolver
    from .redundant import RedundantSolver, recognise_redundant  # imports Pinocchio

    numeric = NumericSolver(chain, joints, task_rows)
    closed_form = recognise(chain.model, chain.frame_id)
    if closed_form is not None:
        return ClosedFormSolver(closed_form, joints, numeric)
    redundant = recognise_redundant(chain.model, chain.frame_id)
    return numeric if redundant is None else RedundantSolver(redundant, joints, numeric)
