"""The parser: program text to a :class:`~pendant.language.syntax.Program`, with every error a
finding at its line and column, all of a file at once (it never raises for bad content).

Each statement has one parser function, found by its keyword in :data:`STATEMENT_PARSERS`;
a new statement is a new row there, a function here and its keyword in
:data:`~pendant.language.names.KEYWORDS`. A statement parser reads the rest of its line from
a :class:`Cursor` and records what it parsed in a :class:`ProgramBuilder`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..arm_configuration import ConfigurationTextError, parse_configuration, parse_turns
from ..findings import Finding
from .lexer import QUANTITY_NAMES, Quantity, Token, tokenize, unit
from .names import KEYWORDS, NAME_PATTERN, is_reserved
from .syntax import (
    LIMITS,
    CellStatement,
    Contact,
    FrameDef,
    Motion,
    Param,
    PointDef,
    Position,
    Program,
    RobotStatement,
    Target,
    ToolStatement,
    Wait,
)
from .text import split_ending, split_lines

__all__ = [
    "parse_program",
    "load_program",
    "STATEMENT_PARSERS",
    "StatementParser",
    "Cursor",
    "ProgramBuilder",
]

PARAMS: dict[str, dict[str, Quantity]] = {
    "PTP": {"v": "fraction", "a": "fraction"},
    "LIN": {"v": "speed", "a": "accel"},
    "CIRC": {"v": "speed", "a": "accel", "angle": "angle"},
}
"""The parameters each motion takes, with the quantity each accepts (and ``zone=``, which
every motion takes: :func:`_zone`)."""


class Cursor:
    """Reads the tokens of one line, left to right."""

    def __init__(self, tokens: list[Token], line: int, end_col: int):
        self.tokens = tokens
        """The line's tokens."""
        self.i = 0
        """Index of the next token."""
        self.line = line
        """1-based line."""
        self.end_col = end_col
        """1-based column just after the last character of the line (where a missing token
        is reported)."""

    def peek(self, ahead: int = 0) -> Token | None:
        """The next token (or the one `ahead` after it) without taking it, or None at the
        end of the line."""
        i = self.i + ahead
        return self.tokens[i] if i < len(self.tokens) else None

    def next(self) -> Token | None:
        """Take the next token, or None at the end of the line."""
        i = self.i
        self.i = i + 1
        return self.tokens[i] if i < len(self.tokens) else None

    def col(self) -> int:
        """The column of the next token, or the end of the line."""
        t = self.peek()
        return t.col if t else self.end_col

    def at_end(self) -> bool:
        """Whether every token has been taken."""
        return self.i >= len(self.tokens)


@dataclass
class ProgramBuilder:
    """What the statement parsers have found so far in a file."""

    robot: RobotStatement | None = None
    """The ROBOT statement (the last one), or None."""
    tool: ToolStatement | None = None
    """The TOOL statement (the last one), or None."""
    cell: CellStatement | None = None
    """The CELL statement (the first one: a second is a syntax error), or None."""
    points: dict[str, PointDef] = field(default_factory=dict)
    """Points by name, the first definition of each."""
    frames: dict[str, FrameDef] = field(default_factory=dict)
    """User frames (BASE) by name, the first definition of each."""
    statements: list[Motion | Wait] = field(default_factory=list)
    """Executable statements in order."""
    broken: set[tuple[str, str]] = field(default_factory=set)
    """(keyword, name) of POINT and BASE statements with an error: their uses are not
    reported as unknown as well."""
    errors: list[Finding] = field(default_factory=list)
    """Findings so far, in the order found."""

    def build(self, text: str, path: str | os.PathLike | None) -> Program:
        """The program, its errors sorted by line and column."""
        return Program(
            path=Path(path) if path is not None else None,
            text=text,
            robot=self.robot,
            tool=self.tool,
            cell=self.cell,
            points=self.points,
            frames=self.frames,
            statements=tuple(self.statements),
            errors=tuple(sorted(self.errors, key=lambda f: (f.line or 0, f.col or 0))),
        )


StatementParser = Callable[[Cursor, Token, ProgramBuilder], None]
"""Parses the rest of a line after its keyword (the token given) into the builder."""


class _StatementError(Exception):
    """The statement being parsed is wrong; parsing goes on at the next line."""

    def __init__(self, finding: Finding):
        self.finding = finding


def _error(code: str, message: str, line: int, col: int) -> _StatementError:
    return _StatementError(Finding(code, "error", message, line=line, col=col))


# ---------------------------------------------------------------- parts of statements
def _expect_punct(cur: Cursor, ch: str, what: str) -> Token:
    t = cur.next()
    if t is None or t.kind != "punct" or t.text != ch:
        col = t.col if t else cur.end_col
        got = f"{t.text!r}" if t else "end of line"
        raise _error("syntax", f"expected {ch!r} {what}, found {got}", cur.line, col)
    return t


def _end_of_statement(cur: Cursor, keyword: str, *, code: str = "wrong-arity") -> None:
    t = cur.peek()
    if t is not None:
        raise _error(code, f"unexpected {t.text!r} after the {keyword} statement", cur.line, t.col)


def _is_position_start(cur: Cursor) -> bool:
    t = cur.peek()
    if t is None or t.kind != "word" or t.text.upper() not in ("J", "X"):
        return False
    nxt = cur.peek(1)
    return nxt is not None and nxt.kind == "punct" and nxt.text == "("


def _position(cur: Cursor) -> Position:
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
                message = f"expected a number in {kind}(...), found {got}"
                raise _error("syntax", message, cur.line, col)
            if v.unit:
                implied = "deg/mm" if kind == "J" else "mm and deg"
                raise _error(
                    "unit",
                    f"{kind}(...) values take no unit ({implied} are implied), "
                    f"found {v.text + v.unit!r}",
                    cur.line,
                    v.col,
                )
            values.append(float(v.text))
            sep = cur.next()
            if sep is not None and sep.kind == "punct" and sep.text == ")":
                break
            if sep is None or sep.kind != "punct" or sep.text != ",":
                col = sep.col if sep else cur.end_col
                raise _error("syntax", f"expected ',' or ')' in {kind}(...)", cur.line, col)
    else:
        cur.next()
    frame = None
    nxt = cur.peek()
    if kind == "X" and nxt is not None and nxt.kind == "word" and nxt.text.upper() == "IN":
        cur.next()
        f = cur.next()
        if f is None or f.kind != "word":
            raise _error("syntax", "expected a frame name after IN", cur.line, cur.col())
        frame = f.text
    if not all(math.isfinite(v) for v in values):
        raise _error("syntax", f"{kind}(...) values must be finite", cur.line, t.col)
    written: dict[str, Token] = {}
    while (w := cur.peek()) is not None and _is_configuration_word(cur):
        key = w.text.lower()
        if kind == "J":
            raise _error(
                "syntax",
                f"{key}= is for X(...) poses only: a J point's configuration is its joints",
                cur.line,
                w.col,
            )
        if key in written:
            raise _error(
                "syntax",
                f"{key}= is given twice (first at column {written[key].col})",
                cur.line,
                w.col,
            )
        cur.next()
        cur.next()  # '='
        v = cur.next()
        if v is None or v.kind != "word":
            col = v.col if v else cur.end_col
            example = "config=front-up-noflip" if key == "config" else "turn=j4+j6-"
            raise _error("syntax", f"expected a value for {key}= ({example})", cur.line, col)
        try:
            if key == "config":
                parse_configuration(v.text)
            else:
                parse_turns(v.text)
        except ConfigurationTextError as exc:
            raise _error("syntax", str(exc), cur.line, v.col) from None
        written[key] = w
        written[key + "_value"] = v
    config, turn = written.get("config_value"), written.get("turn_value")
    return Position(
        kind,
        tuple(values),
        cur.line,
        t.col,
        frame,
        configuration=config.text if config else None,
        configuration_col=config.col if config else None,
        turn=turn.text if turn else None,
        turn_col=turn.col if turn else None,
    )


def _no_configuration(pos: Position, what: str, line: int) -> None:
    """A 'syntax' error at a ``config=`` or ``turn=`` value of a frame's position."""
    col = pos.configuration_col or pos.turn_col
    if col is not None:
        raise _error(
            "syntax",
            f"{what} has no arm configuration: config= and turn= are for the X(...) of a "
            "POINT or a motion target",
            line,
            col,
        )


CONFIGURATION_WORDS = ("config", "turn")
"""The words of an X position's configuration (``config=front-up-noflip turn=j6-``)."""


def _is_configuration_word(cur: Cursor) -> bool:
    """Whether the next tokens are ``config =`` or ``turn =`` (in any letter case)."""
    t, eq = cur.peek(), cur.peek(1)
    return (
        t is not None
        and t.kind == "word"
        and t.text.lower() in CONFIGURATION_WORDS
        and eq is not None
        and eq.text == "="
    )


def _name(cur: Cursor, what: str) -> Token:
    t = cur.next()
    if t is None or t.kind != "word" or not NAME_PATTERN.fullmatch(t.text):
        col = t.col if t else cur.end_col
        got = f"{t.text!r}" if t else "end of line"
        raise _error("syntax", f"expected {what}, found {got}", cur.line, col)
    return t


def _param(cur: Cursor, kind: str) -> Param:
    name_tok = cur.next()
    _expect_punct(cur, "=", f"after parameter {name_tok.text!r}")
    v = cur.next()
    if v is None or v.kind != "number":
        col = v.col if v else cur.end_col
        raise _error("syntax", f"expected a value for {name_tok.text}=", cur.line, col)
    pname = name_tok.text.lower()
    allowed = PARAMS[kind]
    if pname not in allowed:
        raise _error(
            "syntax",
            f"{kind} has no parameter {name_tok.text!r}; it takes "
            f"{', '.join(p + '=' for p in (*allowed, 'zone'))}",
            cur.line,
            name_tok.col,
        )
    want = allowed[pname]
    if not v.unit:
        message = f"{pname}={v.text} needs a unit: {QUANTITY_NAMES[want]}"
        raise _error("unit", message, cur.line, v.col)
    u = unit(v.unit)
    if u is None or u.quantity != want:
        message = f"{pname}={v.text}{v.unit}: expected {QUANTITY_NAMES[want]}"
        raise _error("unit", message, cur.line, v.col)
    value = float(v.text) * u.factor
    if not math.isfinite(value):
        raise _error("unit", f"{pname}={v.text}{v.unit} is not a finite number", cur.line, v.col)
    if want == "fraction" and not (0 < value <= 1):
        raise _error("unit", f"{pname}={v.text}{v.unit} must be in (0, 100]%", cur.line, v.col)
    if want in ("speed", "accel") and not value > 0:
        raise _error("unit", f"{pname}={v.text}{v.unit} must be positive", cur.line, v.col)
    limit = LIMITS[kind].get(pname)
    if limit is not None and not (limit.low <= value <= limit.high):
        raise _error(
            "unit",
            f"{pname}={v.text}{v.unit} is out of range: {kind} {pname} is {limit.text}",
            cur.line,
            v.col,
        )
    return Param(pname, value, v.unit, v.col)


FINE = "FINE"
"""The word for an exact stop: ``zone=fine`` (in any letter case)."""


def _zone(cur: Cursor, kind: str) -> tuple[float | None, int]:
    """``zone=20mm`` (mm or m, in :data:`~.syntax.ZONE_LIMIT`) or ``zone=fine``: the zone [m],
    None for fine, and the column of its value."""
    name_tok = cur.next()
    _expect_punct(cur, "=", f"after parameter {name_tok.text!r}")
    v = cur.next()
    what = "a distance in mm or m (zone=20mm), or fine for an exact stop"
    if v is None or v.kind == "punct":
        col = v.col if v else cur.end_col
        raise _error("syntax", f"expected a value for zone=: {what}", cur.line, col)
    if v.kind == "word":
        if v.text.upper() == FINE:
            return None, v.col
        raise _error("syntax", f"zone={v.text}: expected {what}", cur.line, v.col)
    if not v.unit:
        message = f"zone={v.text} needs a unit: {QUANTITY_NAMES['length']} (zone=20mm)"
        raise _error("unit", message, cur.line, v.col)
    u = unit(v.unit)
    if u is None or u.quantity != "length":
        message = f"zone={v.text}{v.unit}: expected {what}"
        raise _error("unit", message, cur.line, v.col)
    value = float(v.text) * u.factor
    limit = LIMITS[kind]["zone"]
    if not (math.isfinite(value) and limit.low <= value <= limit.high):
        raise _error(
            "unit",
            f"zone={v.text}{v.unit} is out of range: a zone is {limit.text}",
            cur.line,
            v.col,
        )
    return value, v.col


def _defined_name(cur: Cursor, keyword: str, what: str) -> Token:
    """The name a POINT or BASE statement defines."""
    n = _name(cur, f"a {what} name after {keyword}")
    if is_reserved(n.text):
        raise _error(
            "syntax",
            f"{n.text!r} is a reserved word and cannot name a {what}; choose another name",
            cur.line,
            n.col,
        )
    return n


def _defined_position(
    cur: Cursor, keyword: str, name: Token, out: ProgramBuilder, *, pose_only: bool = False
) -> Position:
    """The ``= J(...)`` or ``= X(...)`` of a POINT or BASE statement; `pose_only`: X with six
    values. On an error, the definition is marked broken (its uses are not unknown)."""
    try:
        _expect_punct(cur, "=", f"after {keyword} {name.text}")
        if not _is_position_start(cur):
            got = repr(cur.peek().text) if cur.peek() else "end of line"
            raise _error(
                "syntax",
                f"expected J(...) joint values or X(...) a "
                f"pose after {keyword} {name.text} =, found {got}",
                cur.line,
                cur.col(),
            )
        pos = _position(cur)
        if not cur.at_end() and cur.peek().text.upper() == "IN":
            raise _error(
                "syntax",
                "IN frame comes right after X(...), before config= and turn="
                if pos.kind == "X"
                else "IN frame applies to X(...) poses only: J(...) joint values need no frame",
                cur.line,
                cur.peek().col,
            )
        if pose_only:
            _no_configuration(pos, f"a {keyword} frame", cur.line)
        if pose_only and (pos.kind != "X" or len(pos.values) != 6):
            raise _error(
                "wrong-arity",
                f"a {keyword} frame is X(x, y, z, A, B, C): six values [mm, deg], "
                f"found {pos.kind}(...) with {len(pos.values)}",
                cur.line,
                pos.col,
            )
    except _StatementError:
        out.broken.add((keyword, name.text))
        raise
    return pos


def _define(
    table: dict[str, PointDef] | dict[str, FrameDef],
    definition: PointDef | FrameDef,
    keyword: str,
    out: ProgramBuilder,
) -> None:
    """Add a point or frame to `table`, or a 'duplicate-point' error if it has the name."""
    first = table.get(definition.name)
    if first is not None:
        out.errors.append(
            Finding(
                "duplicate-point",
                "error",
                f"{keyword} {definition.name} is already defined on line {first.line}: give "
                "this one another name or delete one of them",
                line=definition.line,
                col=definition.col,
            )
        )
    else:
        table[definition.name] = definition


# ---------------------------------------------------------------- the statements
def _robot(cur: Cursor, keyword: Token, out: ProgramBuilder) -> None:
    """``ROBOT name`` or ``ROBOT path``."""
    t = cur.next()
    if t is None or t.kind != "word":
        col = cur.end_col if t is None else t.col
        raise _error("wrong-arity", "ROBOT needs a robot name or URDF path", cur.line, col)
    out.robot = RobotStatement(_joined_path(cur, t), cur.line, t.col)
    _end_of_statement(cur, "ROBOT")


def _joined_path(cur: Cursor, first: Token) -> str:
    """A path without blanks that starts with word `first`: its parts, as the lexer splits
    them (at ``/``), joined again where nothing separates them (``robots/arm/arm.urdf``)."""
    path, end = first.text, first.col + len(first.text)
    while (n := cur.peek()) is not None and n.kind == "word" and n.col == end:
        cur.next()
        path, end = path + n.text, n.col + len(n.text)
    return path


def _tool(cur: Cursor, keyword: Token, out: ProgramBuilder) -> None:
    """``TOOL frame [X(x, y, z, A, B, C)]``."""
    t = _name(cur, "a frame name after TOOL")
    offset = None
    if _is_position_start(cur):
        offset = _position(cur)
        _no_configuration(offset, "the TOOL offset", cur.line)
        if offset.kind != "X" or len(offset.values) != 6:
            raise _error(
                "wrong-arity",
                "the TOOL offset is X(x, y, z, A, B, C): six values [mm, deg]",
                cur.line,
                offset.col,
            )
    out.tool = ToolStatement(t.text, offset, cur.line, t.col)
    _end_of_statement(cur, "TOOL")


def _cell(cur: Cursor, keyword: Token, out: ProgramBuilder) -> None:
    """``CELL path``: a path without blanks (:func:`_joined_path`)."""
    t = cur.next()
    if t is None or t.kind != "word":
        col = cur.end_col if t is None else t.col
        raise _error("wrong-arity", "CELL needs the path of a cell file (.toml)", cur.line, col)
    path = _joined_path(cur, t)
    if out.cell is not None:
        raise _error(
            "syntax",
            f"only one CELL per program: the cell is already given on line {out.cell.line}",
            cur.line,
            keyword.col,
        )
    out.cell = CellStatement(path, cur.line, t.col)
    _end_of_statement(cur, "CELL")


def _base(cur: Cursor, keyword: Token, out: ProgramBuilder) -> None:
    """``BASE name = X(x, y, z, A, B, C)``."""
    name = _defined_name(cur, "BASE", "frame")
    pos = _defined_position(cur, "BASE", name, out, pose_only=True)
    _define(out.frames, FrameDef(name.text, pos, cur.line, name.col), "BASE", out)
    _end_of_statement(cur, "BASE")


def _point(cur: Cursor, keyword: Token, out: ProgramBuilder) -> None:
    """``POINT name = J(...)`` or ``POINT name = X(...) [IN frame]``."""
    name = _defined_name(cur, "POINT", "point")
    pos = _defined_position(cur, "POINT", name, out)
    _define(out.points, PointDef(name.text, pos, cur.line, name.col), "POINT", out)
    _end_of_statement(cur, "POINT", code="syntax")


def _motion(cur: Cursor, keyword: Token, out: ProgramBuilder) -> None:
    """``PTP target [params]``, ``LIN target [params]``, ``CIRC aux target [params]``; the
    parameters may include ``zone=`` (:func:`_zone`)."""
    kind = keyword.text.upper()
    targets: list[Target] = []
    params: dict[str, Param] = {}
    first_param_col = None
    contact = None
    zone, zone_col = None, None
    while not cur.at_end():
        t = cur.peek()
        if t.kind == "word" and t.text.upper() in CONTACT_WORDS:
            contact = _contact(cur, kind)
            if (rest := cur.peek()) is not None:
                raise _error(
                    "syntax",
                    f"unexpected {rest.text!r} after {contact.kind}: the contact clause comes "
                    f"last (LIN target v=... {contact.kind})",
                    cur.line,
                    rest.col,
                )
            break
        if _is_position_start(cur):
            pos = _position(cur)
            targets.append(Target(None, pos, pos.col))
        elif _is_configuration_word(cur):
            raise _error(
                "syntax",
                f"{t.text.lower()}= comes right after an X(...) position (and its IN frame), "
                "before the motion's parameters; a named point states it in its POINT line",
                cur.line,
                t.col,
            )
        elif t.kind == "word" and (eq := cur.peek(1)) is not None and eq.text == "=":
            first_param_col = first_param_col or t.col
            if t.text.lower() == "zone":
                if zone_col is not None:
                    raise _error(
                        "syntax",
                        f"parameter zone= is given twice (first at column {zone_col})",
                        cur.line,
                        t.col,
                    )
                zone, zone_col = _zone(cur, kind)
                continue
            p = _param(cur, kind)
            if p.name in params:
                raise _error(
                    "syntax",
                    f"parameter {p.name}= is given twice (first at column {params[p.name].col})",
                    cur.line,
                    t.col,
                )
            params[p.name] = p
        elif t.kind == "word" and NAME_PATTERN.fullmatch(t.text):
            if params or zone_col is not None:
                raise _error(
                    "syntax",
                    f"target {t.text!r} after a parameter: targets come first ({kind} p1 v=...)",
                    cur.line,
                    t.col,
                )
            cur.next()
            targets.append(Target(t.text, None, t.col))
        else:
            raise _error("syntax", f"unexpected {t.text!r} in {kind}", cur.line, t.col)
    need = 2 if kind == "CIRC" else 1
    if len(targets) != need:
        what = (
            "an auxiliary point and a target (CIRC aux target)"
            if kind == "CIRC"
            else f"one target ({kind} p1)"
        )
        # at the first extra target, or where the missing one should be
        col = targets[need].col if len(targets) > need else (first_param_col or cur.end_col)
        raise _error("wrong-arity", f"{kind} takes {what}, found {len(targets)}", cur.line, col)
    out.statements.append(
        Motion(
            kind,
            tuple(targets),
            params,
            cur.line,
            keyword.col,
            contact=contact,
            zone=zone,
            zone_col=zone_col,
        )
    )


CONTACT_WORDS = ("UNTIL", "COMPLIANT")
"""The words that start a motion's contact clause (:class:`~.syntax.Contact`)."""


def _contact(cur: Cursor, kind: str) -> Contact:
    """``UNTIL CONTACT`` or ``COMPLIANT force=20N``, after a LIN's target and parameters."""
    t = cur.next()
    word = t.text.upper()
    if kind != "LIN":
        what = "UNTIL CONTACT" if word == "UNTIL" else "COMPLIANT"
        raise _error(
            "syntax",
            f"{what} is for LIN only (a motion in contact moves the TCP on a line): write "
            f"LIN target v=... {what if word == 'UNTIL' else 'COMPLIANT force=20N'}, not {kind}",
            cur.line,
            t.col,
        )
    if word == "UNTIL":
        c = cur.next()
        if c is None or c.kind != "word" or c.text.upper() != "CONTACT":
            got = repr(c.text) if c else "end of line"
            raise _error(
                "syntax",
                f"expected CONTACT after UNTIL (LIN target v=... UNTIL CONTACT), found {got}",
                cur.line,
                c.col if c else cur.end_col,
            )
        return Contact("UNTIL CONTACT", t.col)
    name = cur.next()
    eq = cur.next()
    if name is None or name.text.lower() != "force" or eq is None or eq.text != "=":
        col = name.col if name else cur.end_col
        raise _error(
            "syntax",
            "COMPLIANT needs the contact force: COMPLIANT force=20N (0.1 to 10000 N)",
            cur.line,
            col,
        )
    v = cur.next()
    if v is None or v.kind != "number":
        col = v.col if v else cur.end_col
        raise _error("syntax", "expected a value for force=, e.g. force=20N", cur.line, col)
    u = unit(v.unit) if v.unit else None
    if u is None or u.quantity != "force":
        written = v.text + v.unit
        need = "needs a unit" if not v.unit else "has the wrong unit"
        raise _error(
            "unit",
            f"force={written} {need}: expected {QUANTITY_NAMES['force']} (force=20N)",
            cur.line,
            v.col,
        )
    value = float(v.text) * u.factor
    limit = LIMITS["COMPLIANT"]["force"]
    if not (math.isfinite(value) and limit.low <= value <= limit.high):
        raise _error(
            "unit",
            f"force={v.text}{v.unit} is out of range: a COMPLIANT force is {limit.text}",
            cur.line,
            v.col,
        )
    return Contact("COMPLIANT", t.col, force=value, force_col=v.col)


def _wait(cur: Cursor, keyword: Token, out: ProgramBuilder) -> None:
    """``WAIT duration`` (s or ms)."""
    t = cur.next()
    if t is None or t.kind != "number":
        col = cur.end_col if t is None else t.col
        raise _error("wrong-arity", "WAIT needs a duration, e.g. WAIT 0.5s", cur.line, col)
    u = unit(t.unit) if t.unit else None
    if u is None or u.quantity != "time":
        message = f"WAIT {t.text}{t.unit}: expected {QUANTITY_NAMES['time']}"
        raise _error("unit", message, cur.line, t.col)
    seconds = float(t.text) * u.factor
    if not (0 <= seconds < math.inf):
        message = f"WAIT {t.text}{t.unit}: the duration must be a finite time >= 0"
        raise _error("unit", message, cur.line, t.col)
    limit = LIMITS["WAIT"]["time"]
    if seconds > limit.high:
        message = f"WAIT {t.text}{t.unit} is out of range: a WAIT is {limit.text}"
        raise _error("unit", message, cur.line, t.col)
    out.statements.append(Wait(seconds, cur.line, keyword.col))
    _end_of_statement(cur, "WAIT")


STATEMENT_PARSERS: dict[str, StatementParser] = {
    "ROBOT": _robot,
    "TOOL": _tool,
    "CELL": _cell,
    "BASE": _base,
    "POINT": _point,
    "PTP": _motion,
    "LIN": _motion,
    "CIRC": _motion,
    "WAIT": _wait,
}
"""The parser of each statement, by its keyword (upper case), in the order of
:data:`~pendant.language.names.KEYWORDS`."""


# ---------------------------------------------------------------- a file
def _parse_line(body: str, line: int, out: ProgramBuilder) -> None:
    toks, error = tokenize(body, line)
    if error is not None:
        out.errors.append(error)
    if not toks:
        return
    cur = Cursor(toks, line, len(body.rstrip()) + 1)
    kw = cur.next()
    parse = STATEMENT_PARSERS.get(kw.text.upper()) if kw.kind == "word" else None
    if parse is None:
        out.errors.append(
            Finding(
                "syntax",
                "error",
                f"unknown statement {kw.text!r}; expected one of {', '.join(KEYWORDS)}",
                line=line,
                col=kw.col,
            )
        )
        return
    try:
        parse(cur, kw, out)
    except _StatementError as exc:
        out.errors.append(exc.finding)


def _check_references(out: ProgramBuilder) -> None:
    """Every point a motion names must be defined (anywhere in the file), every ``IN frame``
    must name a BASE frame; uses of a broken definition are not reported again."""

    def check_frame(pos: Position, line: int) -> None:
        if pos.frame is None or pos.frame in out.frames or ("BASE", pos.frame) in out.broken:
            return
        known = ", ".join(sorted(out.frames)) or "none defined"
        out.errors.append(
            Finding(
                "unknown-frame",
                "error",
                f"frame {pos.frame!r} is not defined by a BASE statement (frames: {known})",
                line=line,
                col=pos.col,
            )
        )

    for s in out.statements:
        if not isinstance(s, Motion):
            continue
        for t in s.targets:
            unknown = t.name is not None and t.name not in out.points
            if unknown and ("POINT", t.name) not in out.broken:
                known = ", ".join(sorted(out.points)) or "none defined"
                out.errors.append(
                    Finding(
                        "unknown-point",
                        "error",
                        f"point {t.name!r} is not defined (points: {known})",
                        line=s.line,
                        col=t.col,
                    )
                )
            if t.position is not None:
                check_frame(t.position, s.line)
    for p in out.points.values():
        check_frame(p.position, p.line)


def parse_program(text: str, path: str | os.PathLike | None = None) -> Program:
    """Parse program text. Never raises for bad content: errors are in ``Program.errors``.

    References are checked here too: every point a motion names must be defined (anywhere in
    the file), every ``IN frame`` must name a BASE frame.
    """
    out = ProgramBuilder()
    for n, raw in enumerate(split_lines(text), start=1):
        _parse_line(split_ending(raw)[0], n, out)
    _check_references(out)
    return out.build(text, path)


def load_program(path: str | os.PathLike) -> Program:
    """Read and parse a program file.

    Raises:
        OSError: the file cannot be read.
        UnicodeDecodeError: the file is not UTF-8.
    """
    p = Path(path)
    with open(p, encoding="utf-8", newline="") as f:
        return parse_program(f.read(), p)
