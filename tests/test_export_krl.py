"""``pendant export --to krl``, checked by reading the .src / .dat pair back with a small
parser of its own (regular expressions over the DECL lines and the statements; A, B, C
turned back into rotations by scipy), compared with the plan: every E6POS equals our FK of
the planned joints within 0.01 mm and 0.001 deg, every E6AXIS the planned joints within
0.001 deg, S and T the joints' by KUKA's rule (computed here again from the arm's geometry),
speeds, zones and times as programmed.

The KR 6 example's export is kept in ``tests/snapshots/export/``; after a deliberate change
regenerate it with ``PENDANT_UPDATE_SNAPSHOTS=1 python -m pytest tests/test_export_krl.py``
and read the diff."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pendant import __version__
from pendant.check import open_program
from pendant.execution import plan_program
from pendant.export.krl import controller_axes, export_krl
from pendant.kinematics import Robot
from pendant.language import parse_program
from tests.support.export import (
    ROOT,
    angle_between,
    assert_pose,
    assert_snapshot,
    export,
    read_krl,
)
from tests.support.export import krl_T as _T
from tests.support.export import split_krl as _split

MM, DEG = 1e-3, math.pi / 180
PHI_KR6 = math.degrees(math.atan2(35.0, 420.0))  # A3 on the A2-A3 line: the 35 mm offset

CIRC_PROGRAM = """robot kr6_r900
tool tool0 X(0, 0, 100, 0, 0, 0)
BASE plate = X(420, 0, 150, 90, 0, 0)
POINT start = J(0, -60, 110, 0, 40, 0)
ptp start
lin X(0, 0, 50, 0, 180, 0) IN plate v=100mm/s zone=5mm
circ X(50, 50, 50, 0, 180, 0) IN plate X(0, 100, 50, 0, 180, 0) IN plate v=50mm/s zone=3mm
circ X(-50, 50, 50, 0, 180, 0) IN plate X(0, 0, 50, 0, 180, 0) IN plate angle=270deg v=40mm/s
lin X(400, -100, 300, 0, 180, 0) v=0.2m/s a=2m/s2
ptp start v=50% a=40%
"""


def _status_turn(robot, q) -> tuple[int, int]:
    """KUKA's rule, again: S bit 0 wrist root point behind A1 (x < 0 in the A1 frame), bit 1
    A3 >= phi, bit 2 A5 <= 0; T bit i where A(i+1) < 0 (the KR 6's axes are the joints), of
    the axes as the file writes them (to 1e-6 deg: -1e-15 deg of solver noise is 0)."""
    a = np.round(np.degrees(q), 6)
    T1 = robot.frame_pose(q, "link_1")
    wrist = robot.frame_pose(q, "link_5")[:3, 3]
    x = (np.linalg.inv(T1) @ np.r_[wrist, 1.0])[0]
    s = int(x < 0) + 2 * int(a[2] >= PHI_KR6) + 4 * int(a[4] <= 0)
    return s, sum(2**i for i in range(6) if a[i] < 0)


def _check_against_plan(path: Path, krl: dict):
    program, robot, _ = open_program(path)
    checked = plan_program(program, robot)
    exact = plan_program(program, robot, zones=False)
    robot = exact.robot
    decl = krl["decl"]
    assert krl["end"]
    header = "\n".join(krl["header"])
    assert f"pendant {__version__}" in header and "robot: kr6_r900" in header
    assert "check: ok: 0 errors" in header
    tool = decl["TOOL_DATA_PND"]
    assert tool[0] == "FRAME"
    assert_pose(
        _T(tool[1]), _T(dict(zip("XYZABC", program.tool.offset.values, strict=True))), "tool"
    )
    zone = {b.line: b.zone for b in checked.blends}
    moves = iter(krl["moves"])
    for st, seg in zip(program.statements, exact.segments, strict=True):
        assert seg.line == st.line and seg.ok
        move = next(moves)
        assert move[1] == st.line
        if st.__class__.__name__ == "Wait":
            assert move[0] == "WAIT" and move[2] == pytest.approx(st.seconds)
            continue
        kind, _, names, approx, state = move
        assert kind == st.kind
        z = zone.get(st.line, 0.0) or 0.0
        base = state["$BASE"]
        T_base = np.eye(4) if base == "$NULLFRAME" else _T(decl[base][1])
        assert state["$TOOL"] == "TOOL_DATA_PND"
        if kind == "PTP":
            p, pa = round(100 * st.param("v")), round(100 * st.param("a"))
            for i in range(1, 7):
                assert int(state[f"$VEL_AXIS[{i}]"]) == p
                assert int(state[f"$ACC_AXIS[{i}]"]) == pa
            assert approx == (" C_PTP" if z > 0 else None)
            if z > 0:
                assert 1 <= int(state["$APO.CPTP"]) <= 100
        else:
            assert float(state["$VEL.CP"]) == pytest.approx(st.param("v"))
            assert float(state["$ACC.CP"]) == pytest.approx(st.param("a"))
            assert approx == (" C_DIS" if z > 0 else None)
            if z > 0:
                assert float(state["$APO.CDIS"]) == pytest.approx(z / MM, abs=1e-4)
        kind_d, values = decl[names[1] if kind == "CIRC" else names[0]]
        if kind_d == "E6AXIS":
            a = np.array([values[f"A{i}"] for i in range(1, 7)])
            assert np.max(np.abs(a - np.degrees(seg.q_end))) <= 0.001
            assert all(values[f"E{i}"] == 0 for i in range(1, 7))
            continue
        assert kind_d == "E6POS"
        T_fk = robot.fk(seg.q_end)
        T_read = T_base @ _T(values)
        assert (int(values["S"]), int(values["T"])) == _status_turn(robot, seg.q_end)
        if kind == "CIRC" and names[2] is not None:  # CA: the target fixes the circle
            assert angle_between(T_read[:3, :3], T_fk[:3, :3]) <= 0.001 * DEG
            start = robot.fk(exact.segments[exact.segments.index(seg) - 1].q_end)[:3, 3]
            aux = T_base @ _T(decl[names[0]][1])
            end = _sweep(start, aux[:3, 3], T_read[:3, 3], math.radians(names[2]))
            assert np.linalg.norm(end - T_fk[:3, 3]) <= 0.01 * MM, f"line {st.line}: CA end"
        else:
            assert_pose(T_read, T_fk, f"line {st.line}")
    assert next(moves, None) is None


def _sweep(a, b, c, angle):
    """Where KUKA's CA ends: from `a` on the circle through a, b, c by `angle` towards b."""
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    centre = a + (np.dot(ac, ac) * np.cross(n, ab) + np.dot(ab, ab) * np.cross(ac, n)) / (
        2 * np.dot(n, n)
    )
    n = n / np.linalg.norm(n)
    return centre + Rotation.from_rotvec(n * angle).apply(a - centre)


def test_every_number_of_the_kr6_example_is_the_plans():
    path = ROOT / "programs" / "pick_place_kr6.pnd"
    result = export(path, "--to", "krl")
    assert result.returncode == 0, result.stderr
    krl = read_krl(*_split(result.stdout))
    assert krl["def"] == "PICK_PLACE_KR6"
    _check_against_plan(path, krl)


def test_circ_ca_and_user_frames(tmp_path):
    path = tmp_path / "arc_kr6.pnd"
    path.write_text(CIRC_PROGRAM, encoding="utf-8")
    out = tmp_path / "arc_kr6.src"
    result = export(path, "--to", "krl", "-o", out)
    assert result.returncode == 0, result.stderr
    src, dat = out.read_text(encoding="utf-8"), out.with_suffix(".dat").read_text(encoding="utf-8")
    assert "CIRC XA8, XP8, CA 270" in src and "$BASE = BASE_PLATE" in src
    krl = read_krl(src, dat)
    assert [m[0] for m in krl["moves"]] == ["PTP", "LIN", "CIRC", "CIRC", "LIN", "PTP"]
    _check_against_plan(path, krl)


def test_status_and_turn_on_the_kr6():
    from pendant import Robot
    from pendant.export.krl import a3_phi, status_turn

    robot = Robot.load("kr6_r900")
    assert a3_phi(robot) == pytest.approx(PHI_KR6, abs=1e-9)
    # KUKA's home A1 0, A2 -90, A3 90, A5 30: basic area, A3 above phi, A5 > 0: S 2;
    # A2 < 0 only: T 2
    assert status_turn(robot, np.radians([0, -90, 90, 0, 30, 0])) == (2, 2)
    # A5 negative: S bit 2; A1, A2, A4, A5, A6 negative: T bits 0, 1, 3, 4, 5
    assert status_turn(robot, np.radians([-10, -90, 90, -20, -30, -40])) == (6, 1 + 2 + 8 + 16 + 32)
    # an axis taught as 0 that the solver returns as -1e-15 deg is written 0, and is 0 for T
    assert status_turn(robot, np.radians([10, -90, 90, -1e-15, 30, 1e-15])) == (2, 2)
    assert status_turn(robot, np.radians([10, -90, 90, -2e-6, 30, 0]))[1] == 2 + 8
    # A3 below phi (the forearm bent past the stretched line): bit 1 clear
    assert status_turn(robot, np.radians([0, -80, 0, 0, 30, 0]))[0] == 0
    # upper arm straight up, A3 0: the 35 mm A3-A4 offset puts the wrist 10 mm behind A1
    assert status_turn(robot, np.radians([0, -90, 0, 0, 30, 0]))[0] == 1
    # overhead: the upper arm tilted back, the wrist behind A1's axis: bit 0
    assert status_turn(robot, np.radians([0, -150, 90, 0, 30, 0]))[0] & 1 == 1
    rng = np.random.default_rng(3)
    lo, hi = robot.lower_limits, robot.upper_limits
    for _ in range(200):
        q = rng.uniform(lo, hi)
        assert status_turn(robot, q) == _status_turn(robot, q)


def test_the_kr6_example_exports_as_kept_in_the_snapshots(tmp_path):
    out = tmp_path / "pick_place_kr6.src"
    result = export(ROOT / "programs" / "pick_place_kr6.pnd", "--to", "krl", "-o", out)
    assert result.returncode == 0, result.stderr
    assert result.stdout == ""
    for suffix in (".src", ".dat"):
        text = out.with_suffix(suffix).read_text(encoding="utf-8")
        assert_snapshot(text, f"pick_place_kr6{suffix}")


def test_a_program_with_an_error_is_not_exported_unless_forced(tmp_path):
    bad = tmp_path / "bad.pnd"
    bad.write_text(
        "ROBOT kr6_r900\nPOINT a = J(0, -90, 90, 0, 30, 0)\nPTP a\nPTP J(0, -90, 400, 0, 0, 0)\n"
        "WAIT 1s\n",
        encoding="utf-8",
    )
    out = tmp_path / "bad.src"
    refused = export(bad, "--to", "krl", "-o", out)
    assert refused.returncode == 1
    assert re.search(r"bad\.pnd:4:\d+: error: ", refused.stderr)
    assert not out.exists() and not out.with_suffix(".dat").exists()
    forced = export(bad, "--to", "krl", "--force")
    assert forced.returncode == 0, forced.stderr
    src, dat = _split(forced.stdout)
    assert "check: NOT OK (exported with --force): 1 error" in src
    assert "; line 4: not exported" in src
    assert [m[:2] for m in read_krl(src, dat)["moves"]] == [("PTP", 3), ("WAIT", 5)]


def test_a_motion_in_contact_is_refused(tmp_path):
    prog = tmp_path / "touch.pnd"
    prog.write_text(
        "ROBOT kr6_r900\nPTP J(0, -90, 90, 0, 30, 0)\n"
        "LIN X(450, 0, 300, 0, 180, 0) UNTIL CONTACT\n",
        encoding="utf-8",
    )
    result = export(prog, "--to", "krl")
    assert result.returncode in (1, 2) and result.stdout == ""
    assert "Traceback" not in result.stderr


def test_the_controllers_axis_signs_and_offsets_are_applied(tmp_path):
    """A1..A6 come from the loaded robot's [controller] (Robot.controller): a robot.toml
    whose A1 turns the other way and whose A3 zero is 90 deg off gives those axis values."""
    kr6 = ROOT / "robots" / "kr6_r900"
    (tmp_path / "robot.toml").write_text(
        f'urdf = "{kr6 / "kr6_r900.urdf"}"\ntcp_frame = "tool0"\n'
        'home = [0.0, -90.0, 90.0, 0.0, 30.0, 0.0]\n[controller]\nkind = "kuka"\n'
        "axis_sign = [-1, 1, 1, 1, 1, 1]\naxis_offset_deg = [0, 0, 90, 0, 0, 0]\n",
        encoding="utf-8",
    )
    robot = Robot.load(tmp_path)
    assert robot.controller.axis_sign == (-1, 1, 1, 1, 1, 1)
    q = np.radians([10.0, -80.0, 70.0, 5.0, 30.0, -20.0])
    assert controller_axes(robot, q) == pytest.approx([-10.0, -80.0, 160.0, 5.0, 30.0, -20.0])
    assert controller_axes(Robot.load("kr6_r900"), q) == pytest.approx(np.degrees(q))


LONG_NAMES = """robot kr6_r900
tool tool0 X(0, 0, 100, 0, 0, 0)
BASE fixture_station_left_upper_a = X(420, 0, 150, 90, 0, 0)
BASE fixture_station_left_upper_b = X(400, 100, 150, 0, 0, 0)
BASE Plate = X(450, -100, 100, 0, 0, 0)
BASE plate = X(450, -50, 100, 0, 0, 0)
POINT start = J(0, -60, 110, 0, 40, 0)
ptp start
lin X(0, 0, 50, 0, 180, 0) IN fixture_station_left_upper_a v=100mm/s
lin X(0, 0, 50, 0, 180, 0) IN fixture_station_left_upper_b v=100mm/s
lin X(0, 0, 50, 0, 180, 0) IN Plate v=100mm/s
lin X(0, 0, 50, 0, 180, 0) IN plate v=100mm/s
"""


def test_names_over_24_characters_are_cut_and_kept_unique(tmp_path):
    """KRL's names have at most 24 characters and ignore letter case: two frames that are
    the same once cut (or in upper case) get distinct names, each target its own frame."""
    path = tmp_path / "a_program_with_a_very_long_name.pnd"
    path.write_text(LONG_NAMES, encoding="utf-8")
    result = export(path, "--to", "krl")
    assert result.returncode == 0, result.stderr
    src, dat = _split(result.stdout)
    krl = read_krl(src, dat)  # asserts: no name declared twice, none over 24 characters
    assert krl["def"] == "A_PROGRAM_WITH_A_VERY_LO"
    frames = [n for n, (kind, _) in krl["decl"].items() if n.startswith("BASE_")]
    assert frames == [
        "BASE_FIXTURE_STATION_LEF",
        "BASE_FIXTURE_STATION_L_2",
        "BASE_PLATE",
        "BASE_PLATE_2",
    ]
    assert [m[4]["$BASE"] for m in krl["moves"][1:]] == frames
    _check_against_plan(path, krl)


def test_an_output_file_that_cannot_be_the_defs_name_is_refused(tmp_path):
    """KUKA runs a .src only under its DEF's name: -o with a longer stem is refused."""
    path = tmp_path / "p.pnd"
    path.write_text(LONG_NAMES, encoding="utf-8")
    out = tmp_path / "a_program_with_a_very_long_name.src"
    result = export(path, "--to", "krl", "-o", out)
    assert result.returncode == 1 and not out.exists()
    assert "KRL needs the file named as its DEF" in result.stderr
    assert "a_program_with_a_very_lo.src" in result.stderr


def test_axis_speeds_are_written_where_they_change():
    """One FOR loop over the axes where a PTP's v= or a= differs from the previous PTP's,
    with only what changed; none between PTPs of the same speeds."""
    program_text = (
        "ROBOT kr6_r900\nPTP J(0, -90, 90, 0, 30, 0)\nPTP J(10, -90, 90, 0, 30, 0)\n"
        "LIN X(500, 0, 600, 0, 120, 0) v=0.1m/s\nPTP J(0, -90, 90, 0, 30, 0) v=50%\n"
        "PTP J(10, -90, 90, 0, 30, 0) v=50% a=40%\n"
    )
    program = parse_program(program_text)
    robot = Robot.load("kr6_r900")
    src, dat = export_krl(plan_program(program, robot), name="speeds")
    loops = [line for line in src.splitlines() if line.startswith(("FOR", "  $"))]
    assert loops == [
        "FOR I = 1 TO 6 ; line 2",
        "  $VEL_AXIS[I] = 100",
        "  $ACC_AXIS[I] = 100",
        "FOR I = 1 TO 6 ; line 5",
        "  $VEL_AXIS[I] = 50",
        "FOR I = 1 TO 6 ; line 6",
        "  $ACC_AXIS[I] = 40",
    ]
    assert src.count("DECL INT I") == 1
    moves = read_krl(src, dat)["moves"]
    assert [int(m[4]["$ACC_AXIS[3]"]) for m in moves if m[0] == "PTP"] == [100, 100, 100, 40]
