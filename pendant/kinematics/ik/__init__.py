"""Inverse kinematics: one solver interface (:class:`IkSolver`), the closed forms of the UR
and spherical-wrist families, and a numeric solver for every other arm.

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

__all__ = [
    "IK_TOLERANCE",
    "ClosedFormIK",
    "ClosedFormSolver",
    "DeferredNumericSolver",
    "IkPathResult",
    "IkSolver",
    "NumericSolver",
    "make_solver",
    "recognise",
    "recognise_screws",
]


def __getattr__(name: str) -> Any:
    if name == "NumericSolver":  # imports Pinocchio: only when asked for
        from .numeric import NumericSolver

        return NumericSolver
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def make_solver(chain: Chain | SerialChain, joints: Joints, task_rows: tuple[int, ...]) -> IkSolver:
    """The best solver for the TCP of `chain`: a closed form when the arm's geometry is
    recognised (and verified against an independent forward kinematics: Pinocchio's, or
    without Pinocchio the URDF's chain of transforms), the numeric solver otherwise."""
    serial = getattr(chain, "serial", None)
    if serial is not None:
        numeric = DeferredNumericSolver(chain, joints, task_rows)
        closed_form = None
        if chain.dof == 6 and chain.tcp_joint == 6:
            closed_form = recognise_screws(
                serial.axes0, serial.points0, chain.M0, chain.reference, chain.frame_id
            )
    else:
        from .numeric import NumericSolver

        numeric = NumericSolver(chain, joints, task_rows)
        closed_form = recognise(chain.model, chain.frame_id)
    return numeric if closed_form is None else ClosedFormSolver(closed_form, joints, numeric)
