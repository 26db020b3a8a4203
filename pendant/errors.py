"""The exception hierarchy: every error pendant raises on purpose is a :class:`PendantError`.

Subclasses carry structured fields so that callers (the CLI, the web pendant, tests) can
report them without parsing messages, and every message says what would have been valid.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = [
    "PendantError",
    "RobotLoadError",
    "InvalidInputError",
    "UnknownFrameError",
    "UnreachableError",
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
        available: The frame names the model has.
    """

    def __init__(self, frame: str, available: Iterable[str]):
        self.frame = frame
        self.available = tuple(available)
        super().__init__(frame)

    def __str__(self) -> str:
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
        super().__init__(
            f"{message} (residual {self.position_error * 1e3:.3f} mm, "
            f"{self.orientation_error * 180 / 3.141592653589793:.3f} deg)"
        )
