"""The .pnd parser: every statement form, keywords in any case, values in SI, and every error
at its exact line and column, all of a file at once."""

from __future__ import annotations

import math

import pytest

from pendant.findings import CODES
from pendant.language import DEFAULTS, Motion, RobotStatement, Wait, parse_program

FULL = """\
# a comment on its own line
ROBOT ur5                                   # the robot
TOOL tool0 X(0, 0, 150, 0, 0, 0)
BASE table = X(500, 0, 200, 0, 0, 90)
POINT home = J(0, -90, 90, -90, -90, 0)
POINT p1   = X(400, 100, 300, 180, 0, 90)
POINT p2   = X(100, 0, 50, 180, 0, 0) IN table

   PTP home v=50% a=100%                    # indented
LIN p1 v=250mm/s a=1000mm/s2
CIRC p2 p1 v=100mm/s
CIRC p2 p1 v=0.1m/s a=2m/s^2 angle=360deg
WAIT 0.5s
WAIT 250ms
PTP J(0, -90, 90, -90, -90, 0)
LIN X(10, 20, 30, 180, 0, 0) IN table v=1.5m/s
"""


def only(program):
    assert program.errors == (), program.errors
    return program


def test_every_statement_form():
    prog = only(parse_program(FULL, "full.pnd"))
    assert prog.robot == RobotStatement("ur5", 2, 7)
    tool = prog.tool
    assert (tool.frame, tool.line, tool.col) == ("tool0", 3, 6)
    assert tool.offset.kind == "X" and tool.offset.values == (0, 0, 150, 0, 0, 0)
    assert prog.frames["table"].position.values == (500, 0, 200, 0, 0, 90)
    home, p1, p2 = prog.points["home"], prog.points["p1"], prog.points["p2"]
    assert home.position.kind == "J" and home.position.values == (0, -90, 90, -90, -90, 0)
    assert (home.line, home.col) == (5, 7)
    assert p1.position.kind == "X" and p1.position.frame is None
    assert p2.position.frame == "table" and p2.position.values == (100, 0, 50, 180, 0, 0)

    kinds = [s.kind if isinstance(s, Motion) else "WAIT" for s in prog.statements]
    assert kinds == ["PTP", "LIN", "CIRC", "CIRC", "WAIT", "WAIT", "PTP", "LIN"]
    ptp, lin, circ, circ360, wait, wait_ms, ptp_inline, lin_inline = prog.statements
    assert (ptp.line, ptp.col) == (9, 4)
    assert ptp.param("v") == pytest.approx(0.5) and ptp.param("a") == pytest.approx(1.0)
    assert lin.param("v") == pytest.approx(0.25) and lin.param("a") == pytest.approx(1.0)
    assert [t.name for t in circ.targets] == ["p2", "p1"]
    assert circ.param("v") == pytest.approx(0.1)
    assert circ360.param("angle") == pytest.approx(2 * math.pi)
    assert circ360.param("a") == pytest.approx(2.0)
    assert isinstance(wait, Wait) and wait.seconds == pytest.approx(0.5)
    assert wait_ms.seconds == pytest.approx(0.25)
    assert ptp_inline.targets[0].name is None
    assert ptp_inline.targets[0].position.values == (0, -90, 90, -90, -90, 0)
    assert lin_inline.targets[0].position.frame == "table"
    assert lin_inline.param("v") == pytest.approx(1.5)
    assert prog.statement_at(13) is wait and prog.statement_at(1) is None


def test_omitted_parameters_take_the_documented_defaults():
    prog = only(parse_program("POINT p = J(0, 0)\nPTP p\nLIN p\nCIRC p p\n"))
    ptp, lin, circ = prog.statements
    for motion in (ptp, lin, circ):
        for name, value in DEFAULTS[motion.kind].items():
            assert motion.param(name) == value
    assert DEFAULTS["PTP"] == {"v": 1.0, "a": 1.0}  # the README documents these numbers
    assert DEFAULTS["LIN"] == DEFAULTS["CIRC"] == {"v": 0.25, "a": 1.0}


def test_keywords_parameters_and_units_are_case_insensitive():
    text = (
        "robot UR5\nTool tool0\nbase Table = x(1, 2, 3, 0, 0, 0)\n"
        "point Home = j(0, 0)\nPoint P = X(1, 2, 3, 0, 0, 0) in Table\n"
        "ptp Home V=50% A=20%\nLin P v=250MM/S a=1M/S2\ncIrC P Home angle=90DEG\n"
        "wait 2S\nWAIT 20MS\n"
    )
    prog = only(parse_program(text))
    assert prog.robot.spec == "UR5"  # names keep their case (robot names are looked up as is)
    assert set(prog.points) == {"Home", "P"} and prog.points["P"].position.frame == "Table"
    ptp, lin, circ, wait, wait_ms = prog.statements
    assert (ptp.kind, ptp.param("v"), ptp.param("a")) == ("PTP", 0.5, 0.2)
    assert lin.param("v") == pytest.approx(0.25) and lin.param("a") == pytest.approx(1.0)
    assert circ.kind == "CIRC" and circ.param("angle") == pytest.approx(math.pi / 2)
    assert wait.seconds == 2.0 and wait_ms.seconds == pytest.approx(0.02)


def test_point_names_are_case_sensitive():
    prog = parse_program("POINT Home = J(0, 0)\nPTP home\n")
    assert [(f.code, f.line, f.col) for f in prog.errors] == [("unknown-point", 2, 5)]


@pytest.mark.parametrize(
    "text, value",
    [
        ("v=250mm/s", 0.25),
        ("v=0.5m/s", 0.5),
        ("a=1000mm/s2", 1.0),
        ("a=1000mm/s^2", 1.0),
        ("a=3m/s2", 3.0),
        ("a=3m/s^2", 3.0),
        ("v=+1.5e2mm/s", 0.15),
        ("v=.25m/s", 0.25),
    ],
)
def test_speeds_and_accelerations_are_converted_to_si(text, value):
    prog = only(parse_program(f"LIN J(0, 0) {text}\n"))
    (motion,) = prog.statements
    assert next(iter(motion.params.values())).value == pytest.approx(value)


def test_comments_blank_lines_and_line_endings():
    text = "# only a comment\n\n   \n\tPTP J(0, 0)   # trailing\r\nWAIT 1s\rWAIT 2s"
    prog = only(parse_program(text))
    assert [s.line for s in prog.statements] == [4, 5, 6]
    assert prog.statements[0].col == 2


def test_a_byte_order_mark_is_ignored():
    prog = only(parse_program("\ufeffROBOT ur5\nPTP J(0, 0)\n"))
    assert prog.robot.spec == "ur5"


def test_only_lf_crlf_and_cr_end_a_line():
    # a form feed is not a line break for the parser (editors show it inline)
    prog = parse_program("PTP J(0, 0)\n\x0cWAIT 1s\n")
    assert [(f.code, f.line) for f in prog.errors] == [("syntax", 2)]


# ---------------------------------------------------------------- errors
# (text, code, line, col, words the message must contain)
ERRORS = [
    ("MOVEJ home\n", "syntax", 1, 1, ["unknown statement 'MOVEJ'", "PTP, LIN, CIRC"]),
    ("PTP J(0, 0) $\n", "syntax", 1, 13, ["unexpected character '$'"]),
    ("POINT p = J(0, 0\n", "syntax", 1, 17, ["expected ',' or ')'"]),
    ("POINT p = J(0, a)\n", "syntax", 1, 16, ["expected a number", "'a'"]),
    ("POINT p J(0, 0)\n", "syntax", 1, 9, ["expected '='"]),
    ("POINT p = (0, 0)\n", "syntax", 1, 11, ["expected J(...) joint values or X(...)"]),
    ("POINT 1p = J(0, 0)\n", "syntax", 1, 7, ["expected a point name"]),
    ("POINT lin = J(0, 0)\n", "syntax", 1, 7, ["reserved word"]),
    ("POINT x = J(0, 0)\n", "syntax", 1, 7, ["reserved word"]),
    ("BASE in = X(0, 0, 0, 0, 0, 0)\n", "syntax", 1, 6, ["reserved word", "frame"]),
    ("POINT p = J(0, 0) IN t\n", "syntax", 1, 19, ["IN frame applies to X(...)"]),
    ("POINT p = J(0, 0) extra\n", "syntax", 1, 19, ["unexpected 'extra'"]),
    ("POINT p = X(0, 0, 0) IN\n", "syntax", 1, 24, ["expected a frame name after IN"]),
    ("POINT p = J(1e999, 0)\n", "syntax", 1, 11, ["finite"]),
    ("PTP J(0, 0) speed=50%\n", "syntax", 1, 13, ["no parameter 'speed'", "v=, a="]),
    ("CIRC J(0, 0) J(1, 1) angle=9deg v=1m/s v=2m/s\n", "syntax", 1, 40, ["given twice"]),
    ("LIN v=1m/s p1\n", "syntax", 1, 12, ["targets come first"]),
    ("PTP v=\n", "syntax", 1, 7, ["expected a value for v="]),
    ("PTP J(0, 0) v=50%\nLIN J(0, 0) =\n", "syntax", 2, 13, ["unexpected '='"]),
    ("PTP p1 p2\n", "wrong-arity", 1, 8, ["PTP takes one target", "found 2"]),
    ("LIN\n", "wrong-arity", 1, 4, ["LIN takes one target"]),
    ("CIRC J(0, 0) v=1m/s\n", "wrong-arity", 1, 14, ["an auxiliary point and a target"]),
    ("ROBOT\n", "wrong-arity", 1, 6, ["ROBOT needs a robot name"]),
    ("ROBOT ur5 ur10\n", "wrong-arity", 1, 11, ["unexpected 'ur10'"]),
    ("WAIT\n", "wrong-arity", 1, 5, ["WAIT needs a duration"]),
    ("TOOL tool0 X(0, 0, 150)\n", "wrong-arity", 1, 12, ["six values"]),
    ("BASE t = J(0, 0, 0, 0, 0, 0)\n", "wrong-arity", 1, 10, ["X(x, y, z, A, B, C)"]),
    ("LIN J(0, 0) v=250\n", "unit", 1, 15, ["needs a unit", "mm/s or m/s"]),
    ("PTP J(0, 0) v=250mm/s\n", "unit", 1, 15, ["expected a percentage"]),
    ("LIN J(0, 0) v=50%\n", "unit", 1, 15, ["expected a speed"]),
    ("LIN J(0, 0) a=2m/s\n", "unit", 1, 15, ["expected an acceleration in mm/s2 or m/s2"]),
    ("CIRC J(0, 0) J(1, 1) angle=1s\n", "unit", 1, 28, ["expected an angle in deg or rad"]),
    ("PTP J(0, 0) v=150%\n", "unit", 1, 15, ["(0, 100]%"]),
    ("PTP J(0, 0) v=0%\n", "unit", 1, 15, ["(0, 100]%"]),
    ("LIN J(0, 0) v=-1m/s\n", "unit", 1, 15, ["positive"]),
    ("LIN J(0, 0) v=1e999m/s\n", "unit", 1, 15, ["finite"]),
    ("WAIT 2\n", "unit", 1, 6, ["expected a time in s or ms"]),
    ("WAIT 2deg\n", "unit", 1, 6, ["expected a time in s or ms"]),
    ("WAIT -1s\n", "unit", 1, 6, ["finite time >= 0"]),
    ("PTP J(10deg, 0)\n", "unit", 1, 7, ["take no unit", "'10deg'"]),
    (
        "POINT a = J(0, 0)\nPOINT a = J(1, 1)\n",
        "duplicate-point",
        2,
        7,
        ["already defined on line 1", "another name"],
    ),
    (
        "BASE t = X(0, 0, 0, 0, 0, 0)\nBASE t = X(0, 0, 0, 0, 0, 0)\n",
        "duplicate-point",
        2,
        6,
        ["BASE t is already defined"],
    ),
    (
        "POINT home = J(0, 0)\nPTP hom\n",
        "unknown-point",
        2,
        5,
        ["'hom' is not defined", "points: home"],
    ),
    ("PTP p\n", "unknown-point", 1, 5, ["none defined"]),
    ("POINT p = X(0, 0, 0) IN t\n", "unknown-frame", 1, 11, ["'t' is not defined", "BASE"]),
    (
        "BASE t = X(0, 0, 0, 0, 0, 0)\nLIN X(0, 0, 0) IN u\n",
        "unknown-frame",
        2,
        5,
        ["'u' is not defined", "frames: t"],
    ),
]


@pytest.mark.parametrize(
    "text, code, line, col, words", ERRORS, ids=[f"{e[1]}-{i}" for i, e in enumerate(ERRORS)]
)
def test_each_error_at_its_line_and_column(text, code, line, col, words):
    prog = parse_program(text, "bad.pnd")
    assert len(prog.errors) == 1, prog.errors
    (f,) = prog.errors
    assert (f.code, f.severity, f.line, f.col) == (code, "error", line, col), f
    for w in words:
        assert w in f.message, (w, f.message)
    assert not prog.ok


def test_the_error_table_covers_every_code_the_parser_produces():
    parser_codes = {
        "syntax",
        "wrong-arity",
        "unit",
        "duplicate-point",
        "unknown-point",
        "unknown-frame",
    }
    assert parser_codes <= set(CODES)
    assert {e[1] for e in ERRORS} == parser_codes


def test_all_errors_of_a_file_are_reported_at_once_in_order():
    text = (
        "ROBOT ur5\n"
        "POINT a = J(0, 0, 0, 0, 0, 0)\n"
        "POINT a = J(1, 0, 0, 0, 0, 0)\n"  # 3: duplicate
        "PTP b\n"  # 4: unknown point
        "LIN a v=250\n"  # 5: unit
        "FROB a\n"  # 6: syntax
        "CIRC a\n"  # 7: arity
        "WAIT 1s\n"
    )
    prog = parse_program(text)
    assert [(f.line, f.col, f.code) for f in prog.errors] == [
        (3, 7, "duplicate-point"),
        (4, 5, "unknown-point"),
        (5, 9, "unit"),
        (6, 1, "syntax"),
        (7, 7, "wrong-arity"),
    ]
    # the good statements are all there
    assert [s.line for s in prog.statements] == [4, 8]


def test_uses_of_a_point_whose_definition_is_broken_are_not_unknown_as_well():
    prog = parse_program(
        "POINT p = J(0, 0\nPTP p\nLIN p\nLIN X(0, 0, 0) IN t\nBASE t = X(0, 0, 0)\n"
    )
    assert [(f.line, f.code) for f in prog.errors] == [(1, "syntax"), (5, "wrong-arity")]


def test_bad_text_never_raises_and_is_kept():
    text = "\x00PTP (((\n=== \u2603 ,,,\nJ(\nX(1,\n"
    prog = parse_program(text)
    assert prog.text == text
    assert all(f.code == "syntax" for f in prog.errors) and len(prog.errors) == 4


def test_a_robot_path_without_a_leading_dot_is_one_path():
    for path in ("robots/arm/arm.urdf", "./robots/arm.urdf", "../x/y.urdf", "/abs/arm.urdf"):
        prog = parse_program(f"ROBOT {path}\nWAIT 1s\n")
        assert not prog.errors, (path, prog.errors)
        assert prog.robot.spec == path
    # a blank still separates: two words are a wrong-arity error at the second
    prog = parse_program("ROBOT robots/arm.urdf extra\n")
    assert [(e.code, e.col) for e in prog.errors] == [("wrong-arity", 23)]
