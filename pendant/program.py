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
file, each with its line and column, never raised one by one.
"""

from __future__ import annotations

import math
import os
import re
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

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
    "parse_program",
    "load_program",
    "format_point_line",
    "save_text_atomic",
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

_TOKEN = re.compile(
    r"""
    (?P<ws>[ \t]+)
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
    kind: str  # 'number', 'word', 'punct', 'comment'
    text: str
    col: int  # 1-based
    unit: str = ""


@dataclass(frozen=True)
class Position:
    """A position as written: ``J(...)`` joint values [deg or mm] or ``X(...)`` a pose
    (x y z [mm], A B C [deg])."""

    kind: str
    """'J' or 'X'."""
    values: tuple[float, ...]
    line: int
    col: int
    frame: str | None = None
    """User frame an X position is given in (``IN name``), or None for the base."""


@dataclass(frozen=True)
class PointDef:
    name: str
    position: Position
    line: int
    col: int


@dataclass(frozen=True)
class FrameDef:
    """``BASE name = X(...)``: a user frame, as a pose in the robot base frame."""

    name: str
    position: Position
    line: int
    col: int


@dataclass(frozen=True)
class Param:
    name: str
    value: float
    """In SI (fractions for %)."""
    unit: str
    col: int


@dataclass(frozen=True)
class Target:
    """A motion target: a point name or an inline position."""

    name: str | None
    position: Position | None
    col: int


@dataclass(frozen=True)
class Motion:
    kind: str
    """'PTP', 'LIN' or 'CIRC'."""
    targets: tuple[Target, ...]
    params: dict[str, Param]
    line: int
    col: int

    def param(self, name: str) -> float:
        """Parameter value in SI, or the default."""
        p = self.params.get(name)
        return p.value if p is not None else DEFAULTS[self.kind].get(name, math.nan)


@dataclass(frozen=True)
class Wait:
    seconds: float
    line: int
    col: int


@dataclass(frozen=True)
class Program:
    """A parsed program. ``text`` is exactly the file's content."""

    path: Path | None
    text: str
    robot: tuple[str, int, int] | None = None
    """(spec, line, col) of the ROBOT statement, or None."""
    tool: tuple[str, Position | None, int, int] | None = None
    """(frame, offset, line, col) of the TOOL statement, or None."""
    points: dict[str, PointDef] = field(default_factory=dict)
    frames: dict[str, FrameDef] = field(default_factory=dict)
    statements: tuple[Motion | Wait, ...] = ()
    """Executable statements in order."""
    errors: tuple[Finding, ...] = ()
    """Syntax and structure errors (with line and column)."""

    @property
    def name(self) -> str:
        return self.path.name if self.path else "<program>"

    @property
    def lines(self) -> list[str]:
        """The text split into lines, line endings kept."""
        return self.text.splitlines(keepends=True)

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
        the last one (or after the header) when the name is new."""
        if not _NAME.fullmatch(name) or name.upper() in KEYWORDS:
            raise ValueError(f"invalid point name {name!r}: letters, digits and _ only")
        lines = self.lines
        new = format_point_line(name, joint_values_deg_mm)
        if name in self.points:
            i = self.points[name].line - 1
            old = lines[i]
            body, ending = _split_ending(old)
            indent = body[: len(body) - len(body.lstrip())]
            code = _code_part(body)
            comment = body[len(code.rstrip()):] if len(code) < len(body) else ""
            lines[i] = indent + new + comment + ending
        else:
            after = max([p.line for p in self.points.values()], default=0)
            if after == 0:
                after = self._header_end()
            ending = _dominant_ending(lines)
            if after > 0 and not lines[after - 1].endswith(("\n", "\r")):
                lines[after - 1] += ending
            lines.insert(after, new + ending)
        return "".join(lines)

    def without_point(self, name: str) -> str:
        """The program text with the POINT line of `name` removed."""
        lines = self.lines
        del lines[self.points[name].line - 1]
        return "".join(lines)

    def with_point_renamed(self, old: str, new: str) -> str:
        """The program text with point `old` renamed to `new` everywhere it is used."""
        if not _NAME.fullmatch(new) or new.upper() in KEYWORDS:
            raise ValueError(f"invalid point name {new!r}: letters, digits and _ only")
        out = []
        pattern = re.compile(rf"(?<![A-Za-z0-9_.]){re.escape(old)}(?![A-Za-z0-9_.(])")
        for line in self.lines:
            code = _code_part(line)
            out.append(pattern.sub(new, code) + line[len(code):])
        return "".join(out)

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


def _split_ending(line: str) -> tuple[str, str]:
    for e in ("\r\n", "\n", "\r"):
        if line.endswith(e):
            return line[: -len(e)], e
    return line, ""


def _dominant_ending(lines: list[str]) -> str:
    crlf = sum(1 for line in lines if line.endswith("\r\n"))
    return "\r\n" if crlf > len(lines) / 2 else "\n"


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
                raise _ParseError(_err("syntax", f"expected a number in {kind}(...), found {got}",
                                       cur.line, col))
            if v.unit:
                raise _ParseError(_err(
                    "unit", f"{kind}(...) values take no unit ({'deg/mm' if kind == 'J' else 'mm and deg'} "
                    f"are implied), found {v.text + v.unit!r}", cur.line, v.col))
            values.append(float(v.text))
            sep = cur.next()
            if sep is not None and sep.kind == "punct" and sep.text == ")":
                break
            if sep is None or sep.kind != "punct" or sep.text != ",":
                col = sep.col if sep else cur.end_col
                raise _ParseError(_err("syntax", f"expected ',' or ')' in {kind}(...)", cur.line, col))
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
        raise _ParseError(_err(
            "syntax", f"{kind} has no parameter {name_tok.text!r}; it takes "
            f"{', '.join(p + '=' for p in allowed)}", cur.line, name_tok.col))
    want = allowed[pname]
    if not v.unit:
        raise _ParseError(_err("unit", f"{pname}={v.text} needs a unit: {_QUANTITY_NAMES[want]}",
                               cur.line, v.col))
    unit = _UNITS.get(v.unit) or _UNITS.get(v.unit.lower())
    if unit is None or unit[0] != want:
        raise _ParseError(_err(
            "unit", f"{pname}={v.text}{v.unit}: expected {_QUANTITY_NAMES[want]}",
            cur.line, v.col))
    value = float(v.text) * unit[1]
    if want in ("fraction",) and not (0 < value <= 1):
        raise _ParseError(_err("unit", f"{pname}={v.text}{v.unit} must be in (0, 100]%",
                               cur.line, v.col))
    if want in ("speed", "accel") and not value > 0:
        raise _ParseError(_err("unit", f"{pname}={v.text}{v.unit} must be positive",
                               cur.line, v.col))
    return Param(pname, value, v.unit, v.col)


def _parse_line(body: str, line: int, prog: dict, errors: list[Finding]) -> None:
    toks = _tokens(body, line, errors)
    if not toks:
        return
    cur = _Line(toks, line, len(body.rstrip()) + 1)
    kw = cur.next()
    if kw.kind != "word" or kw.text.upper() not in KEYWORDS:
        errors.append(_err("syntax", f"unknown statement {kw.text!r}; expected one of "
                           f"{', '.join(KEYWORDS)}", line, kw.col))
        return
    k = kw.text.upper()
    try:
        if k == "ROBOT":
            t = cur.next()
            if t is None or t.kind != "word":
                raise _ParseError(_err("wrong-arity", "ROBOT needs a robot name or URDF path",
                                       line, cur.end_col if t is None else t.col))
            prog["robot"] = (t.text, line, t.col)
        elif k == "TOOL":
            t = _name(cur, "a frame name after TOOL")
            offset = None
            if _is_position_start(cur):
                offset = _position(cur)
                if offset.kind != "X" or len(offset.values) != 6:
                    raise _ParseError(_err("wrong-arity", "the TOOL offset is X(x, y, z, A, B, C): "
                                           "six values [mm, deg]", line, offset.col))
            prog["tool"] = (t.text, offset, line, kw.col)
        elif k in ("POINT", "BASE"):
            n = _name(cur, "a name")
            if n.text.upper() in KEYWORDS or n.text.upper() in ("J", "X", "IN"):
                raise _ParseError(_err("syntax", f"{n.text!r} is a keyword, not a name", line, n.col))
            _expect_punct(cur, "=", f"after {k} {n.text}")
            if not _is_position_start(cur):
                raise _ParseError(_err("syntax", "expected J(...) or X(...)", line, cur.col()))
            pos = _position(cur)
            table = prog["points"] if k == "POINT" else prog["frames"]
            if k == "BASE" and (pos.kind != "X" or len(pos.values) != 6):
                raise _ParseError(_err("wrong-arity", "a BASE frame is X(x, y, z, A, B, C): six "
                                       "values [mm, deg]", line, pos.col))
            if n.text in table:
                errors.append(_err("duplicate-point", f"{k} {n.text} is already defined on line "
                                   f"{table[n.text].line}", line, n.col))
            else:
                cls = PointDef if k == "POINT" else FrameDef
                table[n.text] = cls(n.text, pos, line, n.col)
        elif k in ("PTP", "LIN", "CIRC"):
            targets, params = [], {}
            while not cur.at_end():
                t = cur.peek()
                if _is_position_start(cur):
                    pos = _position(cur)
                    targets.append(Target(None, pos, pos.col))
                elif t.kind == "word" and cur.i + 1 < len(cur.toks) and \
                        cur.toks[cur.i + 1].text == "=":
                    p = _param(cur, k)
                    params[p.name] = p
                elif t.kind == "word" and _NAME.fullmatch(t.text):
                    if params:
                        raise _ParseError(_err("syntax", "targets come before parameters",
                                               line, t.col))
                    cur.next()
                    targets.append(Target(t.text, None, t.col))
                else:
                    raise _ParseError(_err("syntax", f"unexpected {t.text!r} in {k}", line, t.col))
            need = 2 if k == "CIRC" else 1
            if len(targets) != need:
                what = "an auxiliary point and a target" if k == "CIRC" else "one target"
                col = targets[need].col if len(targets) > need else cur.end_col
                raise _ParseError(_err("wrong-arity", f"{k} takes {what}, found "
                                       f"{len(targets)}", line, col))
            prog["statements"].append(Motion(k, tuple(targets), params, line, kw.col))
        elif k == "WAIT":
            t = cur.next()
            if t is None or t.kind != "number":
                raise _ParseError(_err("wrong-arity", "WAIT needs a duration, e.g. WAIT 0.5s",
                                       line, cur.end_col if t is None else t.col))
            unit = _UNITS.get(t.unit.lower()) if t.unit else None
            if unit is None or unit[0] != "time":
                raise _ParseError(_err("unit", f"WAIT {t.text}{t.unit}: expected "
                                       f"{_QUANTITY_NAMES['time']}", line, t.col))
            seconds = float(t.text) * unit[1]
            if not seconds >= 0:
                raise _ParseError(_err("unit", "WAIT duration must not be negative", line, t.col))
            prog["statements"].append(Wait(seconds, line, kw.col))
        if not cur.at_end():
            t = cur.peek()
            raise _ParseError(_err("wrong-arity" if k != "POINT" else "syntax",
                                   f"unexpected {t.text!r} after the {k} statement", line, t.col))
    except _ParseError as exc:
        errors.append(exc.finding)


def parse_program(text: str, path: str | os.PathLike | None = None) -> Program:
    """Parse program text. Never raises for bad content: errors are in ``Program.errors``.

    References are checked here too: every point a motion names must be defined (anywhere in
    the file), every ``IN frame`` must name a BASE frame.
    """
    errors: list[Finding] = []
    prog = {"robot": None, "tool": None, "points": {}, "frames": {}, "statements": []}
    for n, raw in enumerate(text.splitlines(), start=1):
        _parse_line(raw, n, prog, errors)
    for s in prog["statements"]:
        if isinstance(s, Motion):
            for t in s.targets:
                if t.name is not None and t.name not in prog["points"]:
                    known = ", ".join(sorted(prog["points"])) or "none defined"
                    errors.append(_err("unknown-point", f"point {t.name!r} is not defined "
                                       f"(points: {known})", s.line, t.col))
                if t.position is not None and t.position.frame not in (None, *prog["frames"]):
                    errors.append(_err("unknown-frame", f"frame {t.position.frame!r} is not "
                                       "defined by a BASE statement", s.line, t.col))
    for p in prog["points"].values():
        if p.position.frame is not None and p.position.frame not in prog["frames"]:
            errors.append(_err("unknown-frame", f"frame {p.position.frame!r} is not defined by "
                               "a BASE statement", p.line, p.position.col))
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


# ---------------------------------------------------------------- saving
def save_text_atomic(path: str | os.PathLike, text: str, *, backup: bool = True) -> None:
    """Write `text` to `path` so that a crash at any moment leaves either the old or the new
    file, complete: write a temporary file in the same folder, fsync it, then rename it over
    the target (atomic on POSIX), and fsync the folder. The previous version is kept as
    ``path + '.bak'`` (itself replaced atomically)."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    data = text.encode("utf-8")

    def write_replace(target: Path, payload: bytes) -> None:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(payload)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, target)
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise

    if backup and p.exists():
        old = p.read_bytes()
        if old == data:
            return  # unchanged: nothing to do, backup stays as it is
        write_replace(p.with_name(p.name + ".bak"), old)
    write_replace(p, data)
    try:
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass  # some filesystems do not allow fsync on a directory
