"""The exception hierarchy: every error pendant raises on purpose is a :class:`PendantError`.

Subclasses carry structured fields so that callers (the CLI, the web pendant, tests) can
report them without parsing messages, and every message says what would have been valid.
This module is a leaf: it imports nothing of pendant but the finding type.

=========================  ==================================================================
class                      raised when
=========================  ==================================================================
``RobotLoadError``         a robot cannot be loaded (unknown name, missing or malformed URDF)
``InvalidInputError``      an argument has the wrong shape, is not finite, or out of domain
``UnknownFrameError``      a frame name the robot model does not have
``UnreachableError``       inverse kinematics found no solution within the joint limits
``CircleDegenerateError``  the three points of a CIRC do not define a circle
``ProgramEditError``       an edit of a program's text (teach, rename, delete) cannot be made
``ResolveError``           a position written in a program cannot be used (carries a finding)
``Refused``                a request to the pendant is not carried out (invalid value or
                           not allowed in the current state)
=========================  ==================================================================
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .findings import Finding

__all__ = [
    "PendantError",
    "RobotLoadError",
    "InvalidInputError",
    "UnknownFrameError",
    "UnreachableError",
    "CircleDegenerateError",
    "ProgramEditError",
    "ResolveError",
    "Refused",
]


class PendantError(Exception):
    """Root of every error raised by pendant on purpose."""


class RobotLoadError(PendantError):
    """A robot could not be loaded: unknown name, missing file or malformed URDF.

    Attributes:
        spec: What the caller asked for (a name or a path).
        available: Names that :meth:`pendant.Robot.load` would accept, when relevant.
    """

    def __init__(self, message: str, *, spec: str, available: Iterable[str] = ()):
        self.spec = spec
        self.available = tuple(available)
        if self.available:
            message = f"{message}. Available robot names: {', '.join(self.available)}"
        super().__init__(message)


class InvalidInputError(PendantError, ValueError):
    """An argument has the wrong shape, is not finite, or is out of its domain.

    Attributes:
        argument: Name of the offending argument.
    """

    def __init__(self, message: str, *, argument: str):
        self.argument = argument
        super().__init__(f"{argument}: {message}")


class UnknownFrameError(PendantError, KeyError):
    """A frame name that the robot model does not have.

    Attributes:
        frame: The name asked for.
        available: The frame names the model has (or those that would be valid).
        reason: Why the frame cannot be used when it exists (e.g. it is on another branch
            of a tree-shaped robot), or None: it does not exist.
    """

    def __init__(self, frame: str, available: Iterable[str], *, reason: str | None = None):
        self.frame = frame
        self.available = tuple(available)
        self.reason = reason
        super().__init__(frame)

    def __str__(self) -> str:
        if self.reason is not None:
            return self.reason
        return f"Frame {self.frame!r} does not exist. Available frames: {', '.join(self.available)}"


class UnreachableError(PendantError):
    """Inverse kinematics found no solution within the joint limits.

    Attributes:
        position_error: Residual TCP position error of the best attempt [m].
        orientation_error: Residual TCP orientation error of the best attempt [rad]
            (0 when orientation was not asked for).
        best_q: Joint values of the best attempt [rad or m], or None.
    """

    def __init__(
        self,
        message: str,
        *,
        position_error: float,
        orientation_error: float = 0.0,
        best_q=None,
    ):
        self.position_error = float(position_error)
        self.orientation_error = float(orientation_error)
        self.best_q = best_q
        # a target 1e200 m away is not worth 200 digits of millimetres
        dp = self.position_error
        shown = f"{dp * 1e3:.3f} mm" if dp < 1e3 else f"{dp:.4g} m"
        super().__init__(
            f"{message} (residual {shown}, {math.degrees(self.orientation_error):.3f} deg)"
        )


class CircleDegenerateError(PendantError):
    """The three points of a CIRC do not define a circle (collinear or coincident).

    Attributes:
        distance: The smallest distance between two of the points, or of the auxiliary point
            from the line through the other two [m].
    """

    code = "circle-degenerate"

    def __init__(self, message: str, *, distance: float):
        self.distance = float(distance)
        super().__init__(message)


class ProgramEditError(PendantError, ValueError):
    """An edit of a program's text (teach, rename, delete a point) that cannot be made; the
    message says what would be valid."""


class ResolveError(PendantError):
    """A position of a program cannot be used; ``finding`` says why and where.

    Attributes:
        finding: The finding to report (its code, line and column).
    """

    def __init__(self, finding: Finding):
        self.finding = finding
        super().__init__(finding.message)


class Refused(PendantError):
    """A request to the pendant that is not carried out: an invalid value, or an action
    that is not allowed in the current state. The message says why and what would be
    accepted; the web pendant shows it to the operator who asked.

    Attributes:
        field: The setting or action concerned, as the operator names it (``"Point name"``,
            ``"Run"``, ``"Jog speed"``).
        reason: Why it was refused.
    """

    def __init__(self, field: str, reason: str):
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}")
