"""Checks of every value a browser sends. viser enforces none of a widget's ``min``, ``max``,
``disabled`` or ``options`` on the server: a raw websocket client can send any value to any
handle, so each callback passes what it receives through these functions first.

Nothing here imports viser.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

from ..errors import ProgramEditError, Refused
from ..language.names import check_name

__all__ = [
    "finite",
    "clamp",
    "choice",
    "point_name",
    "program_file_name",
    "POINT_NAME_MAX_LENGTH",
    "PROGRAM_NAME_PATTERN",
]

POINT_NAME_MAX_LENGTH = 32
"""The longest point name the pendant accepts; the language itself
(:mod:`pendant.language.names`) sets no limit."""
PROGRAM_NAME_PATTERN = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_\-]{0,59}\.pnd")
"""A program file name: a plain basename ending in ``.pnd`` (no folders, no dot files)."""


def finite(value, field: str) -> float:
    """`value` as a finite float.

    Raises:
        Refused: not a number, NaN or infinite.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise Refused(field, f"expected a number, got {value!r}") from None
    if not math.isfinite(v):
        raise Refused(field, f"expected a finite number, got {value!r}")
    return v


def clamp(value: float, lower: float, upper: float) -> float:
    """`value` limited to [lower, upper]."""
    return lower if value < lower else upper if value > upper else value


def choice(value, options: Sequence[str], field: str) -> str:
    """`value` if it is one of `options`.

    Raises:
        Refused: anything else (a forged dropdown or button-group value).
    """
    if not isinstance(value, str) or value not in options:
        raise Refused(field, f"{value!r} is not one of {', '.join(options)}")
    return value


def point_name(value, field: str = "Point name") -> str:
    """A valid point name (surrounding blanks removed): the language's rule
    (:func:`pendant.language.names.check_name`), at most :data:`POINT_NAME_MAX_LENGTH`
    characters.

    Raises:
        Refused: empty, too long, a character other than letters, digits and _, or a
            reserved word of the program language.
    """
    if not isinstance(value, str):
        raise Refused(field, "expected text")
    try:
        return check_name(value.strip(), max_length=POINT_NAME_MAX_LENGTH)
    except ProgramEditError as exc:
        raise Refused(field, str(exc)) from None


def program_file_name(value, field: str = "Program") -> str:
    """A valid program file name: a basename ending in ``.pnd``.

    Raises:
        Refused: folders, ``..``, hidden files, other extensions, unusual characters.
    """
    if not isinstance(value, str):
        raise Refused(field, "expected a file name")
    name = value.strip()
    if not PROGRAM_NAME_PATTERN.fullmatch(name):
        raise Refused(
            field,
            f"{value!r} is not a valid program file name: use letters, digits, "
            "_ and - ending in .pnd (e.g. cell_1.pnd), without folders",
        )
    return name
