"""Every POINT is checked where it is written, used or not: its number of values, a J(...)
point's joint limits, an X(...) point's reach; an error once, at the J or X of the POINT
line, however many motions use it; a point no motion uses is an 'unused-point' warning."""

from __future__ import annotations

from pendant import cli
from pendant.check import check_program

HOME = "J(0, -90, 90, -90, -90, 0)"


def check(tmp_path, text: str):
    path = tmp_path / "p.pnd"
    path.write_text(text)
    report = check_program(path)
    return report, [(f.line, f.col, f.severity, f.code) for f in report.findings]


def test_a_bad_point_is_reported_at_its_definition_once(tmp_path, capsys):
    text = f"ROBOT ur5\nPOINT p = J(0, -90, 90)\nPOINT h = {HOME}\nPTP h\nPTP p\nLIN p\n"
    report, found = check(tmp_path, text)
    assert found == [(2, 11, "error", "wrong-arity")]
    assert report.findings[0].message.startswith("point p: J(...) has 3 values")
    path = tmp_path / "p.pnd"
    assert cli.main(["check", str(path)]) == 1
    assert f"{path}:2:11: error: wrong-arity: point p: " in capsys.readouterr().out
    # execution stops before the first motion to it, with that error, shown once
    assert cli.main(["run", str(path), "--headless"]) == 1
    err = capsys.readouterr().err
    assert err.count("wrong-arity") == 1 and "stopped before line 5" in err


def test_an_unused_point_is_checked_and_warned_about(tmp_path):
    # the case: three joint values on a six-axis robot, and no motion uses it
    report, found = check(tmp_path, f"ROBOT ur5\nPOINT p = J(0, -90, 90)\nPTP {HOME}\n")
    assert found == [(2, 7, "warning", "unused-point"), (2, 11, "error", "wrong-arity")]
    assert not report.ok
    # out of the joint limits, out of reach
    _, found = check(
        tmp_path,
        f"ROBOT ur5\nPOINT bent = J(0, -90, 200, -90, -90, 0)\n"
        f"POINT far = X(1200, 0, 300, 0, 0, 180)\nPTP {HOME}\n",
    )
    assert found == [
        (2, 7, "warning", "unused-point"),
        (2, 14, "error", "joint-limit"),
        (3, 7, "warning", "unused-point"),
        (3, 13, "error", "unreachable"),
    ]


def test_a_good_unused_point_is_only_a_warning(tmp_path):
    report, found = check(tmp_path, f"ROBOT ur5\nPOINT spare = {HOME}\nPTP {HOME}\n")
    assert report.ok and found == [(2, 7, "warning", "unused-point")]
    report, found = check(tmp_path, "ROBOT ur5\nPOINT a = X(400, 0, 300, 0, 0, 180)\nPTP a\n")
    assert report.ok and found == []


def test_an_x_point_out_of_reach_used_twice_is_one_error(tmp_path):
    text = f"ROBOT ur5\nPOINT far = X(1200, 0, 300, 0, 0, 180)\nPTP {HOME}\nPTP far\nLIN far\n"
    _, found = check(tmp_path, text)
    assert found == [(2, 13, "error", "unreachable")]


def test_an_inline_position_is_still_reported_where_it_is_written(tmp_path):
    _, found = check(tmp_path, "ROBOT ur5\nPTP J(0, -90, 90)\n")
    assert found == [(2, 5, "error", "wrong-arity")]
