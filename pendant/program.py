"""Robot programs: the ``.pnd`` text language, parsed with exact positions, and saved so that
an unchanged program is reproduced byte for byte and teaching a point touches only its line.

The language (one statement a line, keywords case-insensitive, ``#`` starts a comment)::

    ROBOT ur5                                  # optional; --robot overrides it
    TOOL tool0                                 # TCP frame, optionally with an offset:
    TOOL tool0 X(0, 0, 150, 0, 0, 0)           #   x y z [mm] A B C [deg] from that frame
    BASE table = X(500, 0, 200, 0, 0, 0)       # a user (workpiece) frame in the base frame
    POINT home = J(0, -90, 90, -90, -90, 0)    # joint values: deg (revolute), mm (prismatic)
    POINT p1   = X(400, 100, 300, 180, 0, 90)  # TCP pose x y z [mm] A B C [deg] in the base
    POINT p2   = X(100, 0, 50, 180, 0, 0) IN table   # ... or in a user frame
    PTP home v=50% a=100%                      # synchronized PTP, % of the axis limits
    LIN p1 v=250mm/s a=1000mm/s2               # straight line, TCP speed and acceleration
    CIRC p2 p3 v=100mm/s                       # arc through p2 (auxiliary) to p3 (target)
    CIRC p2 p3 v=100mm/s angle=360deg          # or a given swept angle (KUKA's CA)
    WAIT 0.5s                                  # dwell (s or ms)

Defaults for omitted parameters are in :data:`DEFAULTS`. Errors are collected for the whole
file, each with its line and column, never raised one by one. Lines end in LF, CRLF or CR
(kept as they are when a program is saved); a UTF-8 byte-order mark is ignored.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from .errors import ProgramEditError
from .findings import Finding

__all__ = [
    "DEFAULTS",
    "Position",
    "PointDef",
    "FrameDef",
    "Param",
    "Motion",
    "Wait",
    "Program",
    "ProgramEditError",
    "RESERVED_WORDS",
    "parse_program",
    "load_program",
    "format_point_line",
]

DEFAULTS = {
    "PTP": {"v": 1.0, "a": 1.0},  # fractions of the axis limits (100 %)
    "LIN": {"v": 0.25, "a": 1.0},  # 250 mm/s, 1000 mm/s^2
    "CIRC": {"v": 0.25, "a": 1.0},
}
"""Parameter values used when a motion omits them, in SI (fractions for PTP)."""

_UNITS = {
    # unit -> (quantity, factor to SI)
    "%": ("fraction", 0.01),
    "mm/s": ("speed", 1e-3),
    "m/s": ("speed", 1.0),
    "mm/s2": ("accel", 1e-3),
    "mm/s^2": ("accel", 1e-3),
    "m/s2": ("accel", 1.0),
    "m/s^2": ("accel", 1.0),
    "s": ("time", 1.0),
    "ms": ("time", 1e-3),
    "deg": ("angle", math.pi / 180),
    "rad": ("angle", 1.0),
}
_PARAMS = {
    # motion -> parameter -> accepted quantity
    "PTP": {"v": "fraction", "a": "fraction"},
    "LIN": {"v": "speed", "a": "accel"},
    "CIRC": {"v": "speed", "a": "accel", "angle": "angle"},
}
_QUANTITY_NAMES = {
    "fraction": "a percentage (e.g. 50%)",
    "speed": "a speed in mm/s or m/s",
    "accel": "an acceleration in mm/s2 or m/s2",
    "time": "a time in s or ms",
    "angle": "an angle in deg or rad",
}
KEYWORDS = ("ROBOT", "TOOL", "BASE", "POINT", "PTP", "LIN", "CIRC", "WAIT")
RESERVED_WORDS = (*KEYWORDS, "J", "X", "IN")
"""Words that cannot name a point or a frame (in any letter case)."""

_TOKEN = re.compile(
    r"""
    (?P<ws>[ \t\ufeff]+)
  | (?P<comment>\#.*)
  | (?P<number>[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)(?P<unit>[A-Za-z%/^0-9]*)
  | (?P<word>[A-Za-z_][A-Za-z0-9_.\-]*|[./~][^\s#()=,]*)
  | (?P<punct>[()=,])
  | (?P<bad>.)
    """,
    re.VERBOSE,
)


@dataclass(frozen=True)
class Token:
    """One token of a line (lexer output)."""

    kind: str
    """'number', 'word' or 'punct'."""
    text: str
    """As written (a number without its unit)."""
    col: int
    """1-based column of its first character."""
    unit: str = ""
    """Unit written right after a number (``250mm/s`` -> 'mm/s'), or ''."""


@dataclass(frozen=True)
class Position:
    """A position as written: ``J(...)`` joint values [deg or mm] or ``X(...)`` a pose
    (x y z [mm], A B C [deg])."""

    kind: str
    """'J' or 'X'."""
    values: tuple[float, ...]
    """The numbers as written: J [deg (revolute) or mm (prismatic)], X [mm, mm, mm, deg, deg,
    deg] (or x y z only)."""
    line: int
    """1-based line."""
    col: int
    """1-based column of the J or X."""
    frame: str | None = None
    """User frame an X position is given in (``IN name``), or None for the base."""


@dataclass(frozen=True)
class PointDef:
    """``POINT name = J(...)`` or ``POINT name = X(...) [IN frame]``."""

    name: str
    position: Position
    line: int
    """1-based line of the POINT statement."""
    col: int
    """1-based column of the name."""


@dataclass(frozen=True)
class FrameDef:
    """``BASE name = X(...)``: a user frame, as a pose in the robot base frame."""

    name: str
    position: Position
    """Always X with six values [mm, deg]."""
    line: int
    """1-based line of the BASE statement."""
    col: int
    """1-based column of the name."""


@dataclass(frozen=True)
class Param:
    """A motion parameter: ``v=250mm/s``."""

    name: str
    """'v', 'a' or 'angle' (lower case)."""
    value: float
    """In SI: [m/s], [m/s^2], [rad]; PTP v and a as fractions of the axis limits (50% -> 0.5)."""
    unit: str
    """The unit as written."""
    col: int
    """1-based column of the value."""


@dataclass(frozen=True)
class Target:
    """A motion target: a point name or an inline position."""

    name: str | None
    """The point named, or None for an inline position."""
    position: Position | None
    """The inline position, or None for a named point."""
    col: int
    """1-based column of the target."""


@dataclass(frozen=True)
class Motion:
    """``PTP``, ``LIN`` or ``CIRC`` with its targets and parameters."""

    kind: str
    """'PTP', 'LIN' or 'CIRC'."""
    targets: tuple[Target, ...]
    """One target; for CIRC the auxiliary point, then the target."""
    params: dict[str, Param]
    """Parameters given, by name; omitted ones take :data:`DEFAULTS`."""
    line: int
    """1-based line."""
    col: int
    """1-based column of the keyword."""

    def param(self, name: str) -> float:
        """Parameter value in SI, or the default."""
        p = self.params.get(name)
        return p.value if p is not None else DEFAULTS[self.kind].get(name, math.nan)


@dataclass(frozen=True)
class Wait:
    """``WAIT 0.5s``."""

    seconds: float
    """Duration [s], >= 0."""
    line: int
    """1-based line."""
    col: int
    """1-based column of the keyword."""


@dataclass(frozen=True)
class Program:
    """A parsed program. ``text`` is exactly the file's content."""

    path: Path | None
    text: str
    robot: tuple[str, int, int] | None = None
    """(spec, line, col) of the ROBOT statement, or None."""
    tool: tuple[str, Position | None, int, int] | None = None
    """(frame, offset, line, col) of the TOOL statement (col of the frame name), or None."""
    points: dict[str, PointDef] = field(default_factory=dict)
    """Points by name, in the order of the file."""
    frames: dict[str, FrameDef] = field(default_factory=dict)
    """User frames (BASE) by name."""
    statements: tuple[Motion | Wait, ...] = ()
    """Executable statements in order."""
    errors: tuple[Finding, ...] = ()
    """Parse errors (syntax, unit, wrong-arity, duplicate-point, unknown-point, unknown-frame),
    each with its line and column, sorted."""

    @property
    def name(self) -> str:
        return self.path.name if self.path else "<program>"

    @property
    def lines(self) -> list[str]:
        """The text split into lines at LF, CRLF or CR, line endings kept (so that
        ``"".join(program.lines) == program.text``)."""
        return _split_lines(self.text)

    @property
    def ok(self) -> bool:
        return not any(f.severity == "error" for f in self.errors)

    def statement_at(self, line: int) -> Motion | Wait | None:
        """The executable statement on `line` (1-based), or None."""
        for s in self.statements:
            if s.line == line:
                return s
        return None

    def with_point(self, name: str, joint_values_deg_mm: Iterable[float]) -> str:
        """The program text with point `name` set to the joint values (deg/mm): its POINT line
        rewritten in place (indentation and trailing comment kept), or a new POINT line after
        the last one (or after the header) when the name is new. Every other line is kept
        byte for byte, line endings included.

        Raises:
            ProgramEditError: `name` is not a valid point name.
        """
        _check_name(name)
        lines = self.lines
        new = format_point_line(name, joint_values_deg_mm)
        if name in self.points:
            i = self.points[name].line - 1
            body, ending = _split_ending(lines[i])
            indent = body[: len(body) - len(body.lstrip())]
            code = _code_part(body)
            comment = body[len(code.rstrip()) :] if len(code) < len(body) else ""
            lines[i] = indent + new + comment + ending
            return "".join(lines)
        after = max([p.line for p in self.points.values()], default=0)
        if after == 0:
            after = self._header_end()
        ending = _dominant_ending(lines)
        if after == len(lines) and lines and not _split_ending(lines[-1])[1]:
            # appending after a last line without a line ending: the new line takes over the
            # missing ending, so the file still ends the way it did
            lines[-1] += ending
            lines.append(new)
        else:
            lines.insert(after, new + ending)
        return "".join(lines)

    def without_point(self, name: str) -> str:
        """The program text with the POINT line of `name` removed (motions that still name it
        then fail the check with 'unknown-point').

        Raises:
            ProgramEditError: there is no point `name`.
        """
        self._check_defined(name)
        lines = self.lines
        i = self.points[name].line - 1
        if i == len(lines) - 1 and i > 0 and not _split_ending(lines[i])[1]:
            # the last line goes: the one before becomes last, without its ending as well
            lines[i - 1] = _split_ending(lines[i - 1])[0]
        del lines[i]
        return "".join(lines)

    def with_point_renamed(self, old: str, new: str) -> str:
        """The program text with point `old` renamed to `new` in its POINT line and in every
        motion that names it (nothing else: comments, frames and parameters are kept).

        Raises:
            ProgramEditError: there is no point `old`, `new` is not a valid name, or a point
                `new` already exists.
        """
        self._check_defined(old)
        _check_name(new)
        if new != old and new in self.points:
            raise ProgramEditError(
                f"a point named {new!r} already exists (line "
                f"{self.points[new].line}); choose another name"
            )
        places = [(self.points[old].line, self.points[old].col)]
        for st in self.statements:
            if isinstance(st, Motion):
                places += [(st.line, t.col) for t in st.targets if t.name == old]
        lines = self.lines
        for line, col in sorted(places, reverse=True):  # right to left keeps columns valid
            text = lines[line - 1]
            assert text[col - 1 : col - 1 + len(old)] == old
            lines[line - 1] = text[: col - 1] + new + text[col - 1 + len(old) :]
        return "".join(lines)

    def _check_defined(self, name: str) -> None:
        if name not in self.points:
            known = ", ".join(sorted(self.points)) or "none defined"
            raise ProgramEditError(f"there is no point {name!r} (points: {known})")

    def _header_end(self) -> int:
        """Number of leading lines that are comments, blank, ROBOT, TOOL or BASE."""
        n = 0
        for i, line in enumerate(self.lines, start=1):
            words = _code_part(line).split()
            if not words or words[0].upper() in ("ROBOT", "TOOL", "BASE"):
                n = i
                continue
            break
        return n


_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


_LINE_BREAK = re.compile(r"\r\n|\n|\r")


def _split_lines(text: str) -> list[str]:
    """Lines with their endings; only LF, CRLF and CR end a line (unlike str.splitlines,
    which also breaks at form feeds and Unicode separators that editors show inline)."""
    out, start = [], 0
    for m in _LINE_BREAK.finditer(text):
        out.append(text[start : m.end()])
        start = m.end()
    if start < len(text):
        out.append(text[start:])
    return out


def _check_name(name: str) -> None:
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise ProgramEditError(
            f"invalid point name {name!r}: a letter or _ followed by "
            "letters, digits and _ (e.g. pick_1)"
        )
    if name.upper() in RESERVED_WORDS:
        raise ProgramEditError(
            f"{name!r} is a reserved word ({', '.join(RESERVED_WORDS)}, in "
            "any letter case) and cannot name a point"
        )


def _split_ending(line: str) -> tuple[str, str]:
    for e in ("\r\n", "\n", "\r"):
        if line.endswith(e):
            return line[: -len(e)], e
    return line, ""


def _dominant_ending(lines: list[str]) -> str:
    """The most common line ending of the file (LF when there is none)."""
    counts = {"\n": 0, "\r\n": 0, "\r": 0}
    for line in lines:
        ending = _split_ending(line)[1]
        if ending:
            counts[ending] += 1
    return max(counts, key=lambda e: (counts[e], e == "\n"))


def _code_part(line: str) -> str:
    i = line.find("#")
    return line if i < 0 else line[:i]


def _fmt(v: float) -> str:
    s = f"{v:.3f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def format_point_line(name: str, joint_values_deg_mm: Iterable[float]) -> str:
    """``POINT name = J(...)`` with values to 0.001 deg/mm, trailing zeros dropped."""
    return f"POINT {name} = J({', '.join(_fmt(v) for v in joint_values_deg_mm)})"


# ---------------------------------------------------------------- parsing
def _tokens(body: str, line: int, errors: list[Finding]) -> list[Token]:
    out = []
    for m in _TOKEN.finditer(body):
        col = m.start() + 1
        kind = m.lastgroup
        if kind in ("ws",):
            continue
        if kind == "comment":
            break
        if m.group("number") is not None:
            out.append(Token("number", m.group("number"), col, m.group("unit")))
        elif kind == "word":
            out.append(Token("word", m.group("word"), col))
        elif kind == "punct":
            out.append(Token("punct", m.group("punct"), col))
        else:
            errors.append(_err("syntax", f"unexpected character {m.group('bad')!r}", line, col))
            return []
    return out


def _err(code: str, message: str, line: int, col: int) -> Finding:
    return Finding(code, "error", message, line=line, col=col)


class _Line:
    """Cursor over the tokens of one line."""

    def __init__(self, toks: list[Token], line: int, end_col: int):
        self.toks, self.i, self.line, self.end_col = toks, 0, line, end_col

    def peek(self) -> Token | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def next(self) -> Token | None:
        t = self.peek()
        self.i += 1
        return t

    def col(self) -> int:
        t = self.peek()
        return t.col if t else self.end_col

    def at_end(self) -> bool:
        return self.i >= len(self.toks)


class _ParseError(Exception):
    def __init__(self, finding: Finding):
        self.finding = finding


def _expect_punct(cur: _Line, ch: str, what: str) -> Token:
    t = cur.next()
    if t is None or t.kind != "punct" or t.text != ch:
        col = t.col if t else cur.end_col
        got = f"{t.text!r}" if t else "end of line"
        raise _ParseError(_err("syntax", f"expected {ch!r} {what}, found {got}", cur.line, col))
    return t


def _position(cur: _Line) -> Position:
    t = cur.next()
    kind = t.text.upper()
    _expect_punct(cur, "(", f"after {t.text}")
    values = []
    if not (cur.peek() and cur.peek().kind == "punct" and cur.peek().text == ")"):
        while True:
            v = cur.next()
            if v is None or v.kind != "number":
                col = v.col if v else cur.end_col
                got = f"{v.text!r}" if v else "end of line"
                raise _ParseError(
                    _err("syntax", f"expected a number in {kind}(...), found {got}", cur.line, col)
                )
            if v.unit:
                raise _ParseError(
                    _err(
                        "unit",
                        f"{kind}(...) values take no unit "
                        f"({'deg/mm' if kind == 'J' else 'mm and deg'} are implied), "
                        f"found {v.text + v.unit!r}",
                        cur.line,
                        v.col,
                    )
                )
            values.append(float(v.text))
            sep = cur.next()
            if sep is not None and sep.kind == "punct" and sep.text == ")":
                break
            if sep is None or sep.kind != "punct" or sep.text != ",":
                col = sep.col if sep else cur.end_col
                raise _ParseError(
                    _err("syntax", f"expected ',' or ')' in {kind}(...)", cur.line, col)
                )
    else:
        cur.next()
    frame = None
    nxt = cur.peek()
    if kind == "X" and nxt is not None and nxt.kind == "word" and nxt.text.upper() == "IN":
        cur.next()
        f = cur.next()
        if f is None or f.kind != "word":
            raise _ParseError(_err("syntax", "expected a frame name after IN", cur.line, cur.col()))
        frame = f.text
    if not all(math.isfinite(v) for v in values):
        raise _ParseError(_err("syntax", f"{kind}(...) values must be finite", cur.line, t.col))
    return Position(kind, tuple(values), cur.line, t.col, frame)


def _is_position_start(cur: _Line) -> bool:
    t = cur.peek()
    if t is None or t.kind != "word" or t.text.upper() not in ("J", "X"):
        return False
    nxt = cur.toks[cur.i + 1] if cur.i + 1 < len(cur.toks) else None
    return nxt is not None and nxt.kind == "punct" and nxt.text == "("


def _name(cur: _Line, what: str) -> Token:
    t = cur.next()
    if t is None or t.kind != "word" or not _NAME.fullmatch(t.text):
        col = t.col if t else cur.end_col
        got = f"{t.text!r}" if t else "end of line"
        raise _ParseError(_err("syntax", f"expected {what}, found {got}", cur.line, col))
    return t


def _param(cur: _Line, kind: str) -> Param:
    name_tok = cur.next()
    _expect_punct(cur, "=", f"after parameter {name_tok.text!r}")
    v = cur.next()
    if v is None or v.kind != "number":
        col = v.col if v else cur.end_col
        raise _ParseError(_err("syntax", f"expected a value for {name_tok.text}=", cur.line, col))
    pname = name_tok.text.lower()
    allowed = _PARAMS[kind]
    if pname not in allowed:
        raise _ParseError(
            _err(
                "syntax",
                f"{kind} has no parameter {name_tok.text!r}; it takes "
                f"{', '.join(p + '=' for p in allowed)}",
                cur.line,
                name_tok.col,
            )
        )
    want = allowed[pname]
    if not v.unit:
        raise _ParseError(
            _err("unit", f"{pname}={v.text} needs a unit: {_QUANTITY_NAMES[want]}", cur.line, v.col)
        )
    unit = _UNITS.get(v.unit) or _UNITS.get(v.unit.lower())
    if unit is None or unit[0] != want:
        raise _ParseError(
            _err(
                "unit",
                f"{pname}={v.text}{v.unit}: expected {_QUANTITY_NAMES[want]}",
                cur.line,
                v.col,
            )
        )
    value = float(v.text) * unit[1]
    if not math.isfinite(value):
        raise _ParseError(
            _err("unit", f"{pname}={v.text}{v.unit} is not a finite number", cur.line, v.col)
        )
    if want in ("fraction",) and not (0 < value <= 1):
        raise _ParseError(
            _err("unit", f"{pname}={v.text}{v.unit} must be in (0, 100]%", cur.line, v.col)
        )
    if want in ("speed", "accel") and not value > 0:
        raise _ParseError(
            _err("unit", f"{pname}={v.text}{v.unit} must be positive", cur.line, v.col)
        )
    return Param(pname, value, v.unit, v.col)


def _parse_line(body: str, line: int, prog: dict, errors: list[Finding]) -> None:
    toks = _tokens(body, line, errors)
    if not toks:
        return
    cur = _Line(toks, line, len(body.rstrip()) + 1)
    kw = cur.next()
    if kw.kind != "word" or kw.text.upper() not in KEYWORDS:
        errors.append(
            _err(
                "syntax",
                f"unknown statement {kw.text!r}; expected one of {', '.join(KEYWORDS)}",
                line,
                kw.col,
            )
        )
        return
    k = kw.text.upper()
    try:
        if k == "ROBOT":
            t = cur.next()
            if t is None or t.kind != "word":
                raise _ParseError(
                    _err(
                        "wrong-arity",
                        "ROBOT needs a robot name or URDF path",
                        line,
                        cur.end_col if t is None else t.col,
                    )
                )
            prog["robot"] = (t.text, line, t.col)
        elif k == "TOOL":
            t = _name(cur, "a frame name after TOOL")
            offset = None
            if _is_position_start(cur):
                offset = _position(cur)
                if offset.kind != "X" or len(offset.values) != 6:
                    raise _ParseError(
                        _err(
                            "wrong-arity",
                            "the TOOL offset is X(x, y, z, A, B, C): six values [mm, deg]",
                            line,
                            offset.col,
                        )
                    )
            prog["tool"] = (t.text, offset, line, t.col)
        elif k in ("POINT", "BASE"):
            what = "point" if k == "POINT" else "frame"
            n = _name(cur, f"a {what} name after {k}")
            if n.text.upper() in RESERVED_WORDS:
                raise _ParseError(
                    _err(
                        "syntax",
                        f"{n.text!r} is a reserved word and cannot name "
                        f"a {what}; choose another name",
                        line,
                        n.col,
                    )
                )
            try:
                _expect_punct(cur, "=", f"after {k} {n.text}")
                if not _is_position_start(cur):
                    got = repr(cur.peek().text) if cur.peek() else "end of line"
                    raise _ParseError(
                        _err(
                            "syntax",
                            f"expected J(...) joint values or X(...) a "
                            f"pose after {k} {n.text} =, found {got}",
                            line,
                            cur.col(),
                        )
                    )
                pos = _position(cur)
                if not cur.at_end() and cur.peek().text.upper() == "IN":
                    raise _ParseError(
                        _err(
                            "syntax",
                            "IN frame applies to X(...) poses only: "
                            "J(...) joint values need no frame",
                            line,
                            cur.peek().col,
                        )
                    )
                if k == "BASE" and (pos.kind != "X" or len(pos.values) != 6):
                    raise _ParseError(
                        _err(
                            "wrong-arity",
                            "a BASE frame is X(x, y, z, A, B, C): "
                            f"six values [mm, deg], found {pos.kind}(...) with "
                            f"{len(pos.values)}",
                            line,
                            pos.col,
                        )
                    )
            except _ParseError:
                prog["broken"].add((k, n.text))  # its uses are not 'unknown' as well
                raise
            table = prog["points"] if k == "POINT" else prog["frames"]
            if n.text in table:
                errors.append(
                    _err(
                        "duplicate-point",
                        f"{k} {n.text} is already defined on line "
                        f"{table[n.text].line}: give this one another name or delete "
                        "one of them",
                        line,
                        n.col,
                    )
                )
            else:
                cls = PointDef if k == "POINT" else FrameDef
                table[n.text] = cls(n.text, pos, line, n.col)
        elif k in ("PTP", "LIN", "CIRC"):
            targets, params = [], {}
            first_param_col = None
            while not cur.at_end():
                t = cur.peek()
                if _is_position_start(cur):
                    pos = _position(cur)
                    targets.append(Target(None, pos, pos.col))
                elif (
                    t.kind == "word"
                    and cur.i + 1 < len(cur.toks)
                    and cur.toks[cur.i + 1].text == "="
                ):
                    first_param_col = first_param_col or t.col
                    p = _param(cur, k)
                    if p.name in params:
                        raise _ParseError(
                            _err(
                                "syntax",
                                f"parameter {p.name}= is given twice "
                                f"(first at column {params[p.name].col})",
                                line,
                                t.col,
                            )
                        )
                    params[p.name] = p
                elif t.kind == "word" and _NAME.fullmatch(t.text):
                    if params:
                        raise _ParseError(
                            _err(
                                "syntax",
                                f"target {t.text!r} after a parameter: "
                                f"targets come first ({k} p1 v=...)",
                                line,
                                t.col,
                            )
                        )
                    cur.next()
                    targets.append(Target(t.text, None, t.col))
                else:
                    raise _ParseError(_err("syntax", f"unexpected {t.text!r} in {k}", line, t.col))
            need = 2 if k == "CIRC" else 1
            if len(targets) != need:
                what = (
                    "an auxiliary point and a target (CIRC aux target)"
                    if k == "CIRC"
                    else f"one target ({k} p1)"
                )
                # at the first extra target, or where the missing one should be
                col = targets[need].col if len(targets) > need else (first_param_col or cur.end_col)
                raise _ParseError(
                    _err("wrong-arity", f"{k} takes {what}, found {len(targets)}", line, col)
                )
            prog["statements"].append(Motion(k, tuple(targets), params, line, kw.col))
        elif k == "WAIT":
            t = cur.next()
            if t is None or t.kind != "number":
                raise _ParseError(
                    _err(
                        "wrong-arity",
                        "WAIT needs a duration, e.g. WAIT 0.5s",
                        line,
                        cur.end_col if t is None else t.col,
                    )
                )
            unit = _UNITS.get(t.unit.lower()) if t.unit else None
            if unit is None or unit[0] != "time":
                raise _ParseError(
                    _err(
                        "unit",
                        f"WAIT {t.text}{t.unit}: expected {_QUANTITY_NAMES['time']}",
                        line,
                        t.col,
                    )
                )
            seconds = float(t.text) * unit[1]
            if not (0 <= seconds < math.inf):
                raise _ParseError(
                    _err(
                        "unit",
                        f"WAIT {t.text}{t.unit}: the duration must be a finite time >= 0",
                        line,
                        t.col,
                    )
                )
            prog["statements"].append(Wait(seconds, line, kw.col))
        if not cur.at_end():
            t = cur.peek()
            raise _ParseError(
                _err(
                    "wrong-arity" if k != "POINT" else "syntax",
                    f"unexpected {t.text!r} after the {k} statement",
                    line,
                    t.col,
                )
            )
    except _ParseError as exc:
        errors.append(exc.finding)


def parse_program(text: str, path: str | os.PathLike | None = None) -> Program:
    """Parse program text. Never raises for bad content: errors are in ``Program.errors``.

    References are checked here too: every point a motion names must be defined (anywhere in
    the file), every ``IN frame`` must name a BASE frame.
    """
    errors: list[Finding] = []
    prog = {
        "robot": None,
        "tool": None,
        "points": {},
        "frames": {},
        "statements": [],
        "broken": set(),
    }
    for n, raw in enumerate(_split_lines(text), start=1):
        _parse_line(_split_ending(raw)[0], n, prog, errors)
    points, frames, broken = prog["points"], prog["frames"], prog["broken"]

    def frame_error(pos: Position, line: int) -> None:
        if pos.frame is None or pos.frame in frames or ("BASE", pos.frame) in broken:
            return
        known = ", ".join(sorted(frames)) or "none defined"
        errors.append(
            _err(
                "unknown-frame",
                f"frame {pos.frame!r} is not defined by a BASE statement (frames: {known})",
                line,
                pos.col,
            )
        )

    for s in prog["statements"]:
        if isinstance(s, Motion):
            for t in s.targets:
                if t.name is not None and t.name not in points and ("POINT", t.name) not in broken:
                    known = ", ".join(sorted(points)) or "none defined"
                    errors.append(
                        _err(
                            "unknown-point",
                            f"point {t.name!r} is not defined (points: {known})",
                            s.line,
                            t.col,
                        )
                    )
                if t.position is not None:
                    frame_error(t.position, s.line)
    for p in points.values():
        frame_error(p.position, p.line)
    errors.sort(key=lambda f: (f.line or 0, f.col or 0))
    return Program(
        path=Path(path) if path is not None else None,
        text=text,
        robot=prog["robot"],
        tool=prog["tool"],
        points=prog["points"],
        frames=prog["frames"],
        statements=tuple(prog["statements"]),
        errors=tuple(errors),
    )


def load_program(path: str | os.PathLike) -> Program:
    """Read and parse a program file.

    Raises:
        OSError: the file cannot be read.
        UnicodeDecodeError: the file is not UTF-8.
    """
    p = Path(path)
    with open(p, encoding="utf-8", newline="") as f:
        return parse_program(f.read(), p)
