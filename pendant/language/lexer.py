"""Tokens of one line of a program, each with its column, and the units a number may carry.
It imports only :mod:`pendant.findings` and :mod:`pendant.units` (the factors to SI)."""

from __future__ import annotations

import re
from typing import Literal, NamedTuple

from ..findings import Finding
from ..units import DEG, MM, NEWTON

__all__ = ["Token", "TokenKind", "Quantity", "Unit", "UNITS", "QUANTITY_NAMES", "unit", "tokenize"]

TokenKind = Literal["number", "word", "punct"]
Quantity = Literal["fraction", "speed", "accel", "time", "angle", "force", "length"]


class Unit(NamedTuple):
    """A unit a number may carry in a program."""

    quantity: Quantity
    """What it measures."""
    factor: float
    """Its value in SI: [m/s], [m/s^2], [s], [rad], [N], [m]; a fraction for %."""


UNITS: dict[str, Unit] = {
    "%": Unit("fraction", 0.01),
    "mm/s": Unit("speed", MM),
    "m/s": Unit("speed", 1.0),
    "mm/s2": Unit("accel", MM),
    "mm/s^2": Unit("accel", MM),
    "m/s2": Unit("accel", 1.0),
    "m/s^2": Unit("accel", 1.0),
    "s": Unit("time", 1.0),
    "ms": Unit("time", 1e-3),
    "deg": Unit("angle", DEG),
    "rad": Unit("angle", 1.0),
    "n": Unit("force", NEWTON),
    "kn": Unit("force", 1000.0 * NEWTON),
    "mm": Unit("length", MM),
    "m": Unit("length", 1.0),
}
"""Units by their lower-case spelling (units are matched in any letter case)."""

QUANTITY_NAMES: dict[Quantity, str] = {
    "fraction": "a percentage (e.g. 50%)",
    "speed": "a speed in mm/s or m/s",
    "accel": "an acceleration in mm/s2 or m/s2",
    "time": "a time in s or ms",
    "angle": "an angle in deg or rad",
    "force": "a force in N or kN",
    "length": "a length in mm or m",
}
"""What a value of each quantity looks like, for messages."""

_TOKEN = re.compile(
    r"""
    [ \t\ufeff]*                 # blanks before a token are part of its match
    (?:
      (?P<comment>\#.*)
    | (?P<number>[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)(?P<unit>[A-Za-z%/^0-9]*)
    | (?P<word>[A-Za-z_][A-Za-z0-9_.\-+]*|[./~][^\s#()=,]*)
    | (?P<punct>[()=,])
    | (?P<bad>.)
    | $                           # blanks at the end of the line
    )
    """,
    re.VERBOSE,
)


class Token(NamedTuple):
    """One token of a line (a named tuple: a program has thousands, made in its parse)."""

    kind: TokenKind
    """'number', 'word' (a name, keyword or path) or 'punct' (one of ``( ) = ,``)."""
    text: str
    """As written (a number without its unit)."""
    col: int
    """1-based column of its first character."""
    unit: str = ""
    """Unit written right after a number (``250mm/s`` -> 'mm/s'), or ''."""


def unit(text: str) -> Unit | None:
    """The unit spelled `text` (in any letter case), or None."""
    return UNITS.get(text.lower())


def tokenize(code: str, line: int) -> tuple[list[Token], Finding | None]:
    """The tokens of one line of a program (without its line ending), up to its comment.

    Returns:
        (tokens, None), or ([], a 'syntax' finding) at the first character that starts no
        token.
    """
    out = []
    for m in _TOKEN.finditer(code):
        kind = m.lastgroup  # a number's is its unit's (which may be empty)
        if kind == "unit":
            out.append(Token("number", m["number"], m.start("number") + 1, m["unit"]))
        elif kind == "word" or kind == "punct":
            out.append(Token(kind, m[kind], m.start(kind) + 1))
        elif kind == "bad":
            message = f"unexpected character {m['bad']!r}"
            return [], Finding("syntax", "error", message, line=line, col=m.start(kind) + 1)
        else:  # a comment, or the end of the line
            break
    return out, None
